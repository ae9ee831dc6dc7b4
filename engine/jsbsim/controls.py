"""The paper's controls bound to a JSBSim model's properties, and their limits.

Each control sets one property (a *cut*: its upstream FCS chain, pilot command, PID and all,
is not evaluated).  The cut then runs backwards through every single-input invertible
component that writes it (aerosurface_scale, pure_gain, kinematic, actuator, lag filter,
sensor), so FCS paths that branch off upstream of the surface (the f16's flaperon mix reads
the roll command that also drives the ailerons) see the value that holds the surface there.
Defaults: elevator -> fcs/elevator-pos-rad, aileron -> the roll surface the aerodynamics reads
(fcs/aileron-pos-rad if it does, else fcs/left-aileron-pos-rad), rudder -> fcs/rudder-pos-rad,
throttle -> fcs/throttle-cmd-norm of every engine (0..1; the throttle position itself where an
autothrottle drives it); an unpowered aircraft's throttle is its airbrake (speedbrake or spoiler
position, 0..1), its glide-path lever in steady descents.  Flaps, speedbrake, spoilers and gear
are configuration commands carried through the FCS (engine/jsbsim/config.py; 0 unless set).
Limits: the bounds of the component that writes the
property (clipto, aerosurface_scale range, kinematic detents), else the sidecar
``data/jsbsim/<model>.json`` (``{"limits": {"elevator_deg": [lo, hi], ...}}``), else refused.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .xml import JSBSimError

SIDECAR_DIR = Path(__file__).resolve().parent.parent.parent / "data" / "jsbsim"
CONTROLS = ("elevator", "aileron", "rudder", "throttle")


def sidecar(model_name: str) -> dict:
    p = SIDECAR_DIR / f"{model_name}.json"
    if not p.is_file():
        return {}
    try:
        return json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise JSBSimError(f"{p}: not valid JSON ({e.msg} at line {e.lineno})") from None


class Bindings:
    """Control and configuration cuts of one model."""

    def __init__(self, model, key: str):
        self.model = model
        side = sidecar(key)
        self.side = side
        needed = set(model.needed_raw)
        bind = dict(side.get("bind", {}))
        bind.setdefault("elevator", "fcs/elevator-pos-rad")
        bind.setdefault("aileron", "fcs/aileron-pos-rad" if "fcs/aileron-pos-rad" in needed else "fcs/left-aileron-pos-rad")
        bind.setdefault("rudder", "fcs/rudder-pos-rad")
        self.bind = bind
        self.throttles = [self._throttle(e.index) for e in model.engines]
        # an unpowered aircraft's glide-path lever is its airbrake: "throttle" sets it (0..1)
        self.brake = None
        if not model.engines:
            for prop in ("fcs/speedbrake-pos-norm", "fcs/spoiler-pos-norm"):
                if prop in needed:
                    self.brake = prop
                    break
        # static cut names: the bound properties, their linked forms and the back-propagated inputs
        self.names: set = set()
        for prop in bind.values():
            self.names |= self._closure(prop)
        self.names |= set(self.throttles)
        if self.brake:
            self.names |= self._closure(self.brake)

    def _throttle(self, i: int) -> str:
        """fcs/throttle-cmd-norm[i], unless the FCS drives the engine's throttle position from
        something else than a static map of the command (an autothrottle): then the position."""
        sfx = f"[{i}]" if i else ""
        pos, cmd = "fcs/throttle-pos-norm" + sfx, "fcs/throttle-cmd-norm" + sfx
        c = self.model.writers.get(pos)
        if c is None:
            return cmd
        refs = {r for r, _ in c.refs()}
        if c.error is None and c.kind in ("pure_gain", "summer", "actuator", "lag_filter", "kinematic") and refs <= {cmd}:
            return cmd
        return pos

    def _closure(self, prop: str) -> set:
        out = {prop}
        c = self.model.writers.get(prop)
        while c is not None and c.invertible():
            out |= set(c.outputs)
            src = c.inputs[0].refs[0][0] if c.inputs[0].refs else None
            if src is None:
                break
            out.add(src)
            c = self.model.writers.get(src)
        return out

    def cuts(self, u: dict, config: dict) -> dict:
        """Cut values: ``u`` control arrays (radians, throttle 0..1), ``config`` {JSBSim command
        property: value} (config.commands: the flap, speedbrake, spoiler and gear levers)."""
        out = dict(config)
        for name, prop in self.bind.items():
            self._set(out, prop, np.asarray(u[name], dtype=float))
        for t in self.throttles:
            out[t] = np.asarray(u.get("throttle", 0.0), dtype=float)
        if self.brake:
            self._set(out, self.brake, np.asarray(u.get("throttle", 0.0), dtype=float), replace=True)
        return out

    def _set(self, out: dict, prop: str, value, replace: bool = False):
        out[prop] = value
        put = (lambda k, v: out.__setitem__(k, v)) if replace else out.setdefault
        if prop.endswith("-pos-rad") and prop.startswith("fcs/"):
            put(prop[:-3] + "deg", value * (180.0 / math.pi))
        c = self.model.writers.get(prop)
        while c is not None and c.invertible():
            for o in c.outputs:
                put(o, value)
            src = c.inputs[0].refs[0][0] if c.inputs[0].refs else None
            if src is None:
                break
            value = c.invert(value)
            if c.inputs[0].refs[0][1].text.strip().startswith("-"):   # input "-name"
                value = -value
            put(src, value)
            c = self.model.writers.get(src)

    def _bounds(self, prop: str):
        """The fixed range of the component writing ``prop``; through unit maps at steady state
        (lag filter, sensor, actuator without bias), the range of the component feeding them."""
        c = self.model.writers.get(prop)
        while c is not None:
            b = c.bounds()
            if b is not None or not (c.kind in ("lag_filter", "sensor") or (c.kind == "actuator" and not c.bias)):
                return b
            if c.error or len(c.inputs) != 1 or len(c.inputs[0].refs) != 1 or c.inputs[0].refs[0][1].text.strip().startswith("-"):
                return None
            c = self.model.writers.get(c.inputs[0].refs[0][0])
        return None

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Control limits (radians; throttle 0..1) in CONTROLS order."""
        lo, hi = [], []
        side = self.side.get("limits", {})
        for name in CONTROLS[:3]:
            if self.bind[name] not in self.model.needed:
                raise JSBSimError(f"{self.model.path}: the aerodynamics reads no {name} ({self.bind[name]} or a "
                                  "sidecar's binding): aeset's trims need elevator, aileron and rudder")
            if f"{name}_deg" in side:
                a, b = side[f"{name}_deg"]
                lo.append(math.radians(a))
                hi.append(math.radians(b))
                continue
            b = self._bounds(self.bind[name])
            if b is None:
                raise JSBSimError(f"{self.model.path}: no limit for {name} ({self.bind[name]}) in the FCS; "
                                  f"give it in {SIDECAR_DIR.name}/{self.model.key}.json as limits.{name}_deg")
            lo.append(min(b))
            hi.append(max(b))
        # the throttle: 0..1, or where every engine burns (a rocket flames out below minthrottle)
        spans = [getattr(e.engine, "throttle_range", (0.0, 1.0)) for e in self.model.engines] or [(0.0, 1.0)]
        lo.append(max(s[0] for s in spans))
        hi.append(min(s[1] for s in spans))
        return np.array(lo), np.array(hi)
