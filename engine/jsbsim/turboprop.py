"""JSBSim's turboprop engine at steady state: shaft power for given engine speeds, N points at once.

JSBSim-Team/jsbsim, src/models/propulsion/FGTurboProp.cpp (Calculate, Run) with N1 settled and
the engine running (not reversed, not feathered):
    N1 = idlen1 + t (maxn1 - idlen1),  t the throttle position
    HP = min(EnginePowerRPM_N1(RPM, N1) EnginePowerVC, maxpower)
EnginePowerVC is the engine's ``<function name="EnginePowerVC">`` (or the deprecated table of the
same name).  The IELU torque limiter (``ielumaxtorque``) is a time-marching throttle cut-back in
JSBSim; aeset does not model it: above that torque the engine is JSBSim's without the limiter.
"""
from __future__ import annotations

import numpy as np

from .functions import compile_function, compile_table
from .propeller import internal_table
from .steady import SpeedCurve
from .xml import Node


class TurboProp:
    kind = "turboprop"

    def __init__(self, node: Node):
        self.node = node
        self.idle_n1 = node.child_number("idlen1", default=30.0)
        self.max_n1 = node.child_number("maxn1", default=100.0)
        self.max_power = node.child_number("maxpower", "HP", default=0.0)
        self.ielu_torque = node.child_number("ielumaxtorque", default=-1.0)
        fns = {f.attrs.get("name"): f for f in node.all("function")}
        tables = {t.attrs.get("name"): t for t in node.all("table")}
        if "EnginePowerVC" in fns:
            self.vc = compile_function(fns["EnginePowerVC"])
        elif "EnginePowerVC" in tables:
            self.vc = compile_table(tables["EnginePowerVC"])
        else:
            raise node.fail("turboprop without EnginePowerVC")
        if "EnginePowerRPM_N1" not in tables:
            raise node.fail("turboprop without the EnginePowerRPM_N1 table")
        self.power_table = internal_table(tables["EnginePowerRPM_N1"])
        self.refs = list(self.vc.refs)

    def n1(self, throttle):
        return self.idle_n1 + throttle * (self.max_n1 - self.idle_n1)

    def power_hp(self, env, rpm, throttle):
        return self.curve(env, throttle)(rpm)

    def curve(self, env, throttle):
        """The shaft power (hp) against engine speed at these points' throttle and flight
        condition: ``curve(rpm, rows=None)``, EnginePowerVC and N1 evaluated once."""
        return _TurboPropCurve(self, self.vc(env), self.n1(throttle))

    def quantity(self, env, what, rpm, throttle):
        if what == "n1":
            return self.n1(throttle)
        return None


class _TurboPropCurve(SpeedCurve):
    def __init__(self, eng, vc, n1):
        self.eng = eng
        self.parts = {"vc": vc, "n1": n1}

    def __call__(self, rpm, rows=None):
        """Power (hp) at engine speeds ``rpm`` for the points ``rows`` (all, broadcast, if None)."""
        c = self.taken(rows)
        vc, n1 = c["vc"], c["n1"]
        hp = self.eng.power_table(rpm, n1) * vc
        return np.minimum(hp, self.eng.max_power) if self.eng.max_power > 0 else hp
