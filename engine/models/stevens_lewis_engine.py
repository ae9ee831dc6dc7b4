"""The Stevens & Lewis F-16 engine in steady state (Aircraft Control and Simulation, App. A).

Throttle -> power command (tgear, two slopes), engine power = command in steady state, thrust
blended idle->mil below the mil power and mil->max above, from tables in (Mach, altitude ft).
Shared by the f16-sl and f16 models.
"""
from __future__ import annotations

import numpy as np

from ..units import FT, LBF


class StevensLewisEngine:
    """Steady-state Stevens & Lewis engine: throttle -> power (tgear) -> thrust blend of tables."""

    def __init__(self, d):
        self.tables = {k: d.lookup(f"thrust_{k}_lbf", ("mach", "altitude_ft")) for k in ("idle", "mil", "max")}
        self.c = {k: d.number(f"constants.{k}") for k in (
            "power_breakpoint_throttle", "power_slope_low", "power_slope_high", "power_offset_high",
            "power_mil_percent")}

    def power(self, throttle):
        c = self.c
        return np.where(throttle <= c["power_breakpoint_throttle"], c["power_slope_low"] * throttle,
                        c["power_slope_high"] * throttle + c["power_offset_high"])

    def thrust(self, altitude, mach, throttle):
        pw = self.power(throttle)
        pm = self.c["power_mil_percent"]
        h_ft = np.broadcast_to(np.asarray(altitude, dtype=float) / FT, np.shape(mach))
        t_idle = self.tables["idle"](mach, h_ft)
        t_mil = self.tables["mil"](mach, h_ft)
        t_max = self.tables["max"](mach, h_ft)
        t = np.where(pw < pm, t_idle + (t_mil - t_idle) * pw / pm,
                     t_mil + (t_max - t_mil) * (pw - pm) / (100.0 - pm))
        return t * LBF
