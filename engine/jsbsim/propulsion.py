"""Engines at steady state, thrusters with their location and direction, tanks.

Turbine (JSBSim-Team/jsbsim, src/models/propulsion/FGTurbine.cpp, Run and Calculate) with the
spool speeds settled (N2 normalised = throttle position t = min(throttle, 1)):
    T = Tmil [I + (1 - I) M t^2]               I, M: IdleThrust, MilThrust tables (Mach, density altitude)
    AugMethod 1: T = Tmax A above t = 0.99     A: AugThrust table
    T *= 1 - bleed demand (the dry thrust)
    AugMethod 2: T += (Tmax A - T) min(throttle - 1, 1) for throttle > 1
Pistons and turboprops drive propellers (piston.py, turboprop.py, propeller.py; their steady
state, power absorbed = power delivered, in steady.py).  Rockets: engine/jsbsim/rocket.py.  A ``direct`` thruster passes the engine thrust along its
direction (orient pitch, yaw: (cos p cos y, cos p sin y, -sin p), FGForce.cpp) at its location;
a ``nozzle`` (rockets) does the same with the ambient-pressure loss on its exit area.
"""
from __future__ import annotations

import math

import numpy as np

from .functions import compile_function
from .xml import Node, include


class Tank:
    def __init__(self, node: Node):
        self.node = node
        self.location = node.need("location").triplet("IN")
        cap = node.child_number("capacity", "LBS", default=0.0)
        c = node.child_number("contents", "LBS", default=0.0)
        self.contents = min(c, cap) if cap > 0 else c
        self.kind = node.attrs.get("type", "FUEL").upper()
        self.priority = int(node.child_number("priority", default=1.0))
        self.unusable = node.child_number("unusable", "LBS", default=0.0)


class Turbine:
    kind = "turbine"

    def __init__(self, node: Node):
        self.node = node
        self.mil = node.child_number("milthrust", "LBS")
        self.max = node.child_number("maxthrust", "LBS", default=0.0)
        self.augmented = int(node.child_number("augmented", default=0.0)) == 1
        self.method = int(node.child_number("augmethod", default=1.0))
        self.bleed = node.child_number("bleed", default=0.0)   # FGTurbine's BleedDemand
        self.spools = {k: node.child_number(k, default=d) for k, d in
                       (("idlen1", 30.0), ("idlen2", 60.0), ("maxn1", 100.0), ("maxn2", 100.0))}
        if int(node.child_number("injected", default=0.0)):
            pass  # water injection is a timed boost commanded by the pilot: off at equilibrium
        fns = {f.attrs.get("name"): f for f in node.all("function")}
        for need in ("IdleThrust", "MilThrust") + (("AugThrust",) if self.augmented else ()):
            if need not in fns:
                raise node.fail(f"turbine without <function name=\"{need}\"> (old-style tables are not supported)")
        self.idle_fn = compile_function(fns["IdleThrust"])
        self.mil_fn = compile_function(fns["MilThrust"])
        self.aug_fn = compile_function(fns["AugThrust"]) if self.augmented else None
        if self.augmented and self.method not in (1, 2):
            raise node.fail(f"augmethod {self.method} (augmentation by property) is not supported")
        self.refs = self.idle_fn.refs + self.mil_fn.refs + (self.aug_fn.refs if self.aug_fn else [])

    def spool(self, which: str, throttle):
        """N1 or N2 (percent) at steady state: idle + t (max - idle), t = min(throttle, 1)."""
        lo, hi = self.spools[f"idle{which}"], self.spools[f"max{which}"]
        return lo + np.minimum(throttle, 1.0) * (hi - lo)

    def thrust_lb(self, env, throttle):
        """JSBSim's steady thrust for throttle positions in [0, top] (top 2 with method-2
        augmentation, else 1); beyond, continued with the secant slope of the last 0.1, which no
        attainable point sees but keeps Newton's Jacobian regular on the way back."""
        top = 2.0 if (self.augmented and self.method == 2) else 1.0
        pos = np.asarray(throttle, dtype=float)
        inside = np.clip(pos, 0.0, top)
        T = self._steady(env, inside)
        if np.any(pos != inside):
            hi = (self._steady(env, top) - self._steady(env, top - 0.1)) / 0.1
            lo = (self._steady(env, 0.1) - self._steady(env, 0.0)) / 0.1
            T = T + np.where(pos > top, hi * (pos - top), np.where(pos < 0.0, lo * pos, 0.0))
        return T

    def _steady(self, env, throttle):
        t = np.minimum(throttle, 1.0)
        idle, mil = self.idle_fn(env), self.mil_fn(env)
        # bleed comes off the dry thrust, before the afterburner (FGTurbine::Run; measured on the
        # T38's J85, bleed 0.03, method 2: JSBSim's thrust is T_dry (1 - bleed) + (Tmax A - that) a)
        T = (self.mil * idle + self.mil * (1.0 - idle) * mil * t * t) * (1.0 - self.bleed)
        if self.augmented:
            tmax = self.max * self.aug_fn(env)
            if self.method == 1:
                T = np.where(t > 0.99, tmax, T)
            else:
                T = T + (tmax - T) * np.clip(throttle - 1.0, 0.0, 1.0)
        return T


class Thruster:
    def __init__(self, node: Node, folders):
        self.node = node
        self.body = body = include(node, folders)
        if body.tag not in ("direct", "nozzle", "propeller"):
            raise node.fail(f"thruster <{body.tag}> is not supported (direct thrusters, nozzles and propellers)")
        self.kind = body.tag
        self.area = body.child_number("area", "FT2") if body.tag == "nozzle" else 0.0
        loc = node.first("location")
        self.location = loc.triplet("IN") if loc is not None else (0.0, 0.0, 0.0)
        o = node.first("orient")
        roll, pitch, yaw = o.triplet("RAD", ("roll", "pitch", "yaw")) if o is not None else (0.0, 0.0, 0.0)
        self.direction = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
        self.pitch, self.yaw = pitch, yaw


class Engine:
    def __init__(self, node: Node, index: int, folders, tanks=()):
        self.node = node
        self.index = index
        body = include(node, folders)
        tn = node.first("thruster")
        if tn is None:
            raise node.fail("engine without <thruster>")
        self.thruster = Thruster(tn, folders)
        shaft = body.tag in SHAFT_ENGINES
        if shaft != (self.thruster.body.tag == "propeller"):
            raise tn.fail(f"engine <{body.tag}> with thruster <{self.thruster.body.tag}> is not supported")
        if body.tag == "turbine_engine":
            self.engine = Turbine(body)
        elif body.tag == "rocket_engine":
            from .rocket import Rocket, starved

            self.engine = Rocket(body)
            self.engine.starved = starved(node, list(tanks))
        elif shaft:
            from .propeller import Propeller
            from .steady import PropUnit

            self.engine = PropUnit(SHAFT_ENGINES[body.tag](body), Propeller(self.thruster.body, tn), index)
        else:
            raise node.fail(f"engine <{body.tag}> is not supported (turbines, rockets, pistons and turboprops)")
        if self.engine.kind == "rocket":
            self.engine.nozzle_area = self.thruster.area

    def quantity(self, env, what: str, throttle, cg_in):
        """A propulsion/engine[i]/... property at steady state."""
        if self.engine.kind not in SHAFT_KINDS:
            return self.engine.thrust_lb(env, throttle) if what == "thrust-lbs" else self.engine.spool(what, throttle)
        return self.engine.quantity(env, what, throttle, cg_in)

    def body_loads(self, env, throttle, cg_in):
        """Thrust force (lbf) and moment about the cg (lbf ft), each (3, N)."""
        if self.engine.kind in SHAFT_KINDS:
            return self.engine.body_loads(env, throttle, cg_in)
        from .mass import structural_to_body

        T = env.get("propulsion/engine" + (f"[{self.index}]" if self.index else "") + "/thrust-lbs")
        f = self.thruster.direction[:, None] * T
        r = structural_to_body(self.thruster.location, cg_in)
        return f, np.stack([r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]])


def _piston(body):
    from .piston import Piston

    return Piston(body)


def _turboprop(body):
    from .turboprop import TurboProp

    return TurboProp(body)


SHAFT_ENGINES = {"piston_engine": _piston, "turboprop_engine": _turboprop}
SHAFT_KINDS = ("piston", "turboprop")
# what a propeller-driven engine publishes (propulsion/engine[i]/NAME)
PROP_QUANTITIES = ("thrust-lbs", "engine-rpm", "propeller-rpm", "prop-induced-velocity_fps", "advance-ratio",
                   "blade-angle", "helical-tip-Mach", "power-hp", "propeller-power-ftlbps", "propeller-torque-ftlb",
                   "map-inhg", "n1", "thrust-coefficient")


def engine_property(engines, name: str):
    """(engine, quantity) for a propulsion/engine[i]/... property a modelled engine publishes
    (turbines and rockets: thrust-lbs, n1, n2; propeller engines: PROP_QUANTITIES), else None."""
    import re

    m = re.fullmatch(r"propulsion/engine(?:\[(\d+)\])?/([\w-]+)", name)
    if m is None or int(m.group(1) or 0) >= len(engines):
        return None
    e = engines[int(m.group(1) or 0)]
    ok = PROP_QUANTITIES if e.engine.kind in SHAFT_KINDS else ("thrust-lbs", "n1", "n2")
    if m.group(2) not in ok or (m.group(2) == "n1" and e.engine.kind == "piston"):
        return None
    return e, m.group(2)
