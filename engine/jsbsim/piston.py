"""JSBSim's piston engine at steady state: shaft power for given engine speeds, N points at once.

JSBSim-Team/jsbsim, src/models/propulsion/FGPiston.cpp (constructor, doMAP, doAirFlow,
doFuelFlow, doEnginePower) with the manifold-pressure lag settled and the engine running
(magnetos both, as ``propulsion/set-running`` leaves it):
    mean piston speed  s = RPM stroke / 360 (ft/s)
    manifold pressure  MAP = p_ram Ze / (Ze + Z_airbox + (1 - t)^2 Z_throttle),  Ze = s_peak / s
                       p_ram = p + (p_total - p) ram_air_factor,  t the throttle position
    air flow           m_air = V_d (RPM / 120) eta_v eta_ve(p / MAP) MAP / (R T)
    fuel flow          m_fuel = m_air phi / 14.7, phi = 1.3 mixture 101325 / p (Pa)
    power (hp)         HP = m_fuel[lb/h] / ISFC * eta_mix(m_fuel / m_air) - friction
                            + ((MAP - p) eta_v + FMEP) V_d RPM / (cycles 22371)
                       FMEP = -(fmep_dynamic s 0.3048 + fmep_static)
Mixture: best power (the lever giving the fuel/air ratio of most power, at most 1) unless the
model's FCS sets ``fcs/mixture-pos-norm``; JSBSim's own default lever is 1 (full rich), which
floods the engine above about 9,000 ft (fuel/air ratio past the table's 0.125).
Supercharged engines (``numboostspeeds``) are refused: their boost speed is a latch.
"""
from __future__ import annotations

import numpy as np

from .functions import Table
from .propeller import internal_table
from .steady import SpeedCurve
from .xml import Node

INHG = 3386.38              # Pa per inHg (FGJSBBase)
PSF = 47.88                 # Pa per psf (FGJSBBase)
IN3 = 1.638706e-5           # m^3 per in^3 (FGJSBBase)
STANDARD_PRESSURE = 101320.73
R_AIR = 287.3
# FGPiston's default mixture efficiency against fuel/air ratio
MIXTURE = ((0.05, 0.0), (0.05137, 0.00862), (0.05179, 0.21552), (0.05430, 0.48276), (0.05842, 0.70690),
           (0.06312, 0.83621), (0.06942, 0.93103), (0.07786, 1.0), (0.08845, 1.0), (0.09270, 0.98276),
           (0.10120, 0.93103), (0.11455, 0.72414), (0.12158, 0.45690), (0.12435, 0.23276), (0.12500, 0.0))


def _best_fuel_air(table) -> float:
    """The fuel/air ratio maximising FAR eta(FAR) on a piecewise-linear efficiency table."""
    x, y = table.bp[0], table.data
    best, far = -1.0, float(x[-1])
    for k in range(x.size - 1):
        cands = [x[k], x[k + 1]]
        slope = (y[k + 1] - y[k]) / (x[k + 1] - x[k]) if x[k + 1] > x[k] else 0.0
        if slope < 0:   # x (y_k + slope (x - x_k)) has its top at x = (slope x_k - y_k) / (2 slope)
            top = (slope * x[k] - y[k]) / (2.0 * slope)
            if x[k] < top < x[k + 1]:
                cands.append(top)
        for c in cands:
            v = c * float(table(np.array([c]))[0])
            if v > best:
                best, far = v, float(c)
    return far


class Piston:
    kind = "piston"

    def __init__(self, node: Node):
        self.node = node
        if node.first("numboostspeeds") is not None and node.child_number("numboostspeeds") > 0:
            raise node.first("numboostspeeds").fail("supercharged piston engines (boost speeds) are not supported")
        g = node.child_number
        self.cycles = g("cycles", default=4.0)
        self.idle_rpm = g("idlerpm", default=600.0)
        self.max_rpm = g("maxrpm", default=2800.0)
        self.displacement = g("displacement", "IN3", default=360.0)
        self.max_hp = g("maxhp", "HP", default=200.0)
        self.friction_hp = g("static-friction", "HP", default=1.5)
        min_mp = g("minmp", "INHG", default=6.5)
        max_mp = g("maxmp", "INHG", default=28.5)
        self.ve = g("volumetric-efficiency", default=0.85)
        self.stroke = g("stroke", "IN", default=4.375)
        self.cr = g("compression-ratio", default=8.5)
        z_airbox = g("air-intake-impedance-factor", default=-999.0)
        self.ram = g("ram-air-factor", default=1.0)
        self.peak_speed = g("peak-piston-speed", default=100.0)
        self.fmep_dynamic = g("dynamic-fmep", "PA", default=18400.0)
        self.fmep_static = g("static-fmep", "PA", default=46500.0)
        self.v_d = self.displacement * IN3
        rated_speed = self.max_rpm * self.stroke / 360.0
        if node.first("bsfc") is not None:
            self.isfc = g("bsfc")
        else:   # FGPiston's ISFC matched to the rated power
            pmep = (29.92 - max_mp) * INHG * self.ve
            fmep = self.fmep_dynamic * rated_speed * 0.3048 + self.fmep_static
            loss = (pmep + fmep) * self.v_d * self.max_rpm / (self.cycles * 22371)
            self.isfc = (1.1 * self.displacement * self.max_rpm * self.ve * (max_mp / 29.92)
                         / (9411 * (self.max_hp + loss - self.friction_hp)))
        max_mp = min(max_mp, 29.9)
        if z_airbox < 0.0:
            ze = self.peak_speed / rated_speed
            z_airbox = STANDARD_PRESSURE * ze / (max_mp * INHG) - ze
        self.z_airbox = z_airbox
        self.z_throttle = ((self.peak_speed / (self.idle_rpm * self.stroke / 360.0))
                           * (STANDARD_PRESSURE / (min_mp * INHG) - 1.0) - z_airbox)
        tables = {t.attrs.get("name"): t for t in node.all("table")}
        self.mixture = (internal_table(tables["MIXTURE"]) if "MIXTURE" in tables
                        else Table([np.array([m[0] for m in MIXTURE])], np.array([m[1] for m in MIXTURE])))
        self.refs = []

        self.best_far = _best_fuel_air(self.mixture)

    def inputs(self, env, sfx: str) -> dict:
        """The mixture lever: the model's FCS value where it sets one, else best power."""
        v = np.asarray(env.get("fcs/mixture-pos-norm" + sfx), dtype=float)
        if np.all(np.isnan(v)):
            v = self.best_mixture(env.get("atmosphere/P-psf") * PSF)
        return {"mixture": v}

    def best_mixture(self, p_pa):
        """The lever (0..1) whose fuel/air ratio gives the most power at ambient pressure p:
        power grows with fuel flow times the mixture efficiency, so with FAR eta_mix(FAR)."""
        return np.minimum(1.0, self.best_far * 14.7 * p_pa / (1.3 * 101325.0))

    def air(self, env):
        """(p, p_ram) in Pa and T in K of the ambient air, as FGPiston::Calculate reads them."""
        p = env.get("atmosphere/P-psf") * PSF
        mach = env.get("velocities/mach")
        pt = p * (1.0 + 0.2 * mach * mach) ** 3.5   # FGAuxiliary's pitot total pressure (subsonic)
        return p, (pt - p) * self.ram + p, env.get("atmosphere/T-R") / 1.8

    def manifold_pa(self, env, rpm, throttle):
        return self._manifold(self.air(env)[1], rpm, (1.0 - throttle) ** 2 * self.z_throttle)

    def _manifold(self, p_ram, rpm, zt):
        speed = rpm * self.stroke / 360.0
        with np.errstate(divide="ignore"):
            ze = np.where(speed > 0, self.peak_speed / np.where(speed > 0, speed, 1.0), 999999.0)
        return p_ram * ze / (ze + self.z_airbox + zt)

    def power_hp(self, env, rpm, throttle, mixture):
        """Shaft power (hp) at engine speed ``rpm`` (arrays broadcast together)."""
        return self.curve(env, throttle, mixture)(rpm)

    def curve(self, env, throttle, mixture):
        """The shaft power (hp) against engine speed at these points' air, throttle and mixture:
        ``curve(rpm, rows=None)``, the parts that do not depend on the speed computed once."""
        return _PistonCurve(self, env, throttle, mixture)

    def quantity(self, env, what, rpm, throttle):
        if what == "map-inhg":
            return self.manifold_pa(env, rpm, throttle) / INHG
        return None


class _PistonCurve(SpeedCurve):
    def __init__(self, eng, env, throttle, mixture):
        p, p_ram, T = eng.air(env)
        phi = 1.3 * mixture * 101325.0 / p
        self.eng = eng
        self.parts = {"p": p, "p_ram": p_ram, "T": T, "phi": phi, "eta_mix": eng.mixture(phi / 14.7),
                      "zt": (1.0 - throttle) ** 2 * eng.z_throttle}

    def __call__(self, rpm, rows=None):
        """Power (hp) at engine speeds ``rpm`` for the points ``rows`` (all, broadcast, if None)."""
        e, c = self.eng, self.taken(rows)
        p, T, phi = c["p"], c["T"], c["phi"]
        MAP = e._manifold(c["p_ram"], rpm, c["zt"])
        gamma = 1.3
        with np.errstate(divide="ignore", invalid="ignore"):
            mratio = np.minimum(np.where(MAP < 1.0, e.cr, p / MAP), e.cr)
        eta = (gamma - 1.0) / gamma + (e.cr - mratio) / (gamma * (e.cr - 1.0))
        m_air = e.v_d * (rpm / 60.0) / 2.0 * e.ve * eta * MAP / (R_AIR * T)
        m_fuel = m_air * phi / 14.7
        pph = m_fuel * 2.2046 * 3600.0
        speed = rpm * e.stroke / 360.0
        fmep = -e.fmep_dynamic * speed * 0.3048 - e.fmep_static
        indicated = pph / e.isfc * c["eta_mix"] - e.friction_hp
        pumping = ((MAP - p) * e.ve + fmep) * e.v_d * rpm / (e.cycles * 22371.0)
        return indicated + pumping
