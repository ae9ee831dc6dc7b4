"""Liquid rocket engines at steady state, their nozzles and propellant starvation.

JSBSim-Team/jsbsim, src/models/propulsion/FGRocket.cpp (Calculate, CalcFuelNeed,
CalcOxidizerNeed) and FGNozzle.cpp (Calculate): a liquid rocket burns its propellant at
``PropFlowMax * throttle`` (fuel plus oxidizer, lb/s: ``slfuelflowmax + sloxiflowmax``, or
``propflowmax``); its vacuum thrust is ``Isp * flow``; the nozzle delivers
``max(0, vacuum thrust - p_ambient * exit area)`` along the thruster.  Below ``minthrottle``
combustion is not supported: no thrust.  JSBSim's flow is the previous step's, so its thrust
follows the throttle after one step; at steady state both are the same.
Steady state here means the propellant load of the file: the mass is the loaded mass, and the
tanks drain in flight (a rocket aircraft's equilibria are momentary, as its mass changes).
Starved (FGPropulsion::ConsumeFuel): no fed FUEL tank with contents above its unusable amount,
or fed OXIDIZER tanks and none of them above it; a starved rocket gives no thrust, so the
aircraft is unpowered (the X-15 file ships with its oxidizer tanks empty).
Solid motors (``<thrust_table>`` of propellant burned, ignited at throttle 1 and burning
regardless of it after) have no steady state: refused.
"""
from __future__ import annotations

import numpy as np

from .functions import compile_function, constant
from .xml import Node


class Rocket:
    kind = "rocket"

    def __init__(self, node: Node):
        self.node = node
        if node.first("thrust_table") is not None:
            raise node.first("thrust_table").fail(
                "solid rocket motor (thrust by propellant burned, burning regardless of the throttle once "
                "lit): no steady state")
        isp = node.first("isp")
        if isp is None:
            raise node.fail("rocket engine without <isp>")
        fn = isp.first("function")
        self.isp = compile_function(fn) if fn is not None else constant(isp.number())
        if node.first("slfuelflowmax") is not None:
            self.flow_max = (node.child_number("slfuelflowmax", "LBS/SEC")
                             + node.child_number("sloxiflowmax", "LBS/SEC", default=0.0))
        else:
            self.flow_max = node.child_number("propflowmax", "LBS/SEC")
        self.min_throttle = node.child_number("minthrottle", default=0.0)
        self.max_throttle = node.child_number("maxthrottle", default=1.0)
        self.nozzle_area = 0.0        # ft^2, from the thruster (set by the Engine)
        self.refs = list(self.isp.refs) + [("atmosphere/P-psf", node)]
        self.starved = False

    @property
    def throttle_range(self) -> tuple[float, float]:
        """Where the engine burns: (minthrottle, maxthrottle)."""
        return self.min_throttle, self.max_throttle

    def spool(self, which: str, throttle):
        raise KeyError(f"a rocket has no {which}")

    def _steady(self, env, throttle):
        vac = self.isp(env) * self.flow_max * throttle
        return np.maximum(0.0, vac - env.get("atmosphere/P-psf") * self.nozzle_area)

    def thrust_lb(self, env, throttle):
        """Steady nozzle thrust (lbf) for throttle positions in the burning range; below it
        and above it continued with the end slope (JSBSim: none below minthrottle; no point
        outside U is attainable, the continuation only keeps Newton's Jacobian regular)."""
        pos = np.asarray(throttle, dtype=float)
        if self.starved:
            return np.zeros(np.broadcast(pos, env.get("atmosphere/P-psf")).shape)
        lo, hi = self.throttle_range
        return self._steady(env, np.clip(pos, lo, hi)) + (self._steady(env, hi) - self._steady(env, lo)) / (
            hi - lo) * (pos - np.clip(pos, lo, hi))


def starved(engine_node: Node, tanks) -> bool:
    """True when the engine's fed tanks hold no burnable fuel (or oxidizer, if it has oxidizer
    tanks) in the file's load.  ``tanks``: the model's Tank list in file order."""
    feeds = [int(f.number()) for f in engine_node.all("feed")]
    fed = [tanks[i] for i in feeds if 0 <= i < len(tanks) and tanks[i].priority != 0]
    fuel = [t for t in fed if t.kind == "FUEL"]
    oxi = [t for t in fed if t.kind == "OXIDIZER"]
    if not any(t.contents > t.unusable for t in fuel):
        return True
    return bool(oxi) and not any(t.contents > t.unusable for t in oxi)
