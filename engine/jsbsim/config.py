"""Configuration parameters of a JSBSim aircraft: flaps, speedbrake, spoilers, gear.

They are the pilot's levers, set as JSBSim's commands and carried through the model's own FCS
at steady state (each kinematic at its target), exactly as JSBSim positions the surfaces:

    flaps       fcs/flap-cmd-norm = flaps / (the flap angle at full command)   angle, radians
    flaps_norm  fcs/flap-cmd-norm (0..1), for models whose flaps are normalised only
    speedbrake  fcs/speedbrake-cmd-norm (0..1)
    spoilers    fcs/spoiler-cmd-norm (0..1)
    gear        gear/gear-cmd-norm (0 up, 1 down)

Default 0 (retracted, gear up).  A parameter is offered when the aerodynamics reads its command
through the FCS; ``flaps`` (an angle) needs the FCS to give the flap position in degrees or
radians (its full deflection is the steady fcs/flap-pos-deg at command 1).  An unpowered
aircraft whose throttle is its airbrake has no separate speedbrake (or spoilers) parameter, and
fixed gear has no gear parameter (it is always down).
In a section spec they ride with the fixed values (``--set flaps_deg=10``), so they are in the
cache key, the section file's stored spec, presets and atlas sweeps (``--over``).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import SpecError

COMMANDS = {"flaps": "fcs/flap-cmd-norm", "flaps_norm": "fcs/flap-cmd-norm",
            "speedbrake": "fcs/speedbrake-cmd-norm", "spoilers": "fcs/spoiler-cmd-norm",
            "gear": "gear/gear-cmd-norm"}
NAMES = tuple(COMMANDS)


def split(values: dict) -> tuple[dict, dict]:
    """(maneuver parameters, configuration parameters) of a {name: value} dict."""
    return ({k: v for k, v in values.items() if k not in COMMANDS},
            {k: v for k, v in values.items() if k in COMMANDS})


def _flap_full_deg(model) -> float | None:
    """The flap angle (deg) the FCS gives at full flap command, None when it has none."""
    from .state import state_inputs

    if not any(p in model.writers for p in ("fcs/flap-pos-deg", "fcs/flap-pos-rad")):
        return None
    one = np.ones(1)
    st = state_inputs(model, 0.0 * one, 0.0 * one, 0.0 * one, 0.0 * one, 0.0 * one, 60.0 * one, 1000.0)
    env = model.env(1, st, model.bindings.cuts({"elevator": 0 * one, "aileron": 0 * one, "rudder": 0 * one}, {})
                    | {"fcs/flap-cmd-norm": one})
    deg = float(np.ravel(env.get("fcs/flap-pos-deg"))[0])
    return deg if deg > 0 else None


def available(model) -> dict[str, tuple[float, float]]:
    """The configuration parameters of a JSBSimModel: name -> (min, max) in SI (flaps: rad)."""
    out = {}
    needed = set(model.needed)
    brake = model.bindings.brake or ""
    for name, cmd in COMMANDS.items():
        if cmd not in needed:
            continue
        if (name == "speedbrake" and "speedbrake" in brake) or (name == "spoilers" and "spoiler" in brake):
            continue
        if name == "gear" and getattr(model, "gear_down", False):   # fixed gear: always down
            continue
        if name == "flaps":
            full = _flap_full_deg(model)
            if full is None:
                continue
            out[name] = (0.0, math.radians(full))
        else:
            out[name] = (0.0, 1.0)
    return out


def commands(model, config: dict) -> dict[str, float]:
    """Validated configuration {name: SI value} -> {JSBSim command property: value}."""
    menu = available(model)
    out = {}
    for name, v in config.items():
        if name not in menu:
            offered = ", ".join(menu) or "none"
            why = ("its FCS gives the flap position normalised only: use flaps_norm (0..1)"
                   if name == "flaps" and "flaps_norm" in menu else
                   f"its aerodynamics does not read {COMMANDS.get(name, name)}")
            raise SpecError(f"jsbsim:{model.key} has no configuration parameter {name!r} ({why}); it has: {offered}")
        lo, hi = menu[name]
        if not (math.isfinite(v) and lo - 1e-12 <= v <= hi + 1e-12):
            shown = (f"{math.degrees(v):g} deg, range 0..{math.degrees(hi):g} deg" if name == "flaps"
                     else f"{v:g}, range 0..1")
            raise SpecError(f"configuration parameter {name} = {shown}")
        cmd = COMMANDS[name]
        if cmd in out:
            raise SpecError("give flaps (an angle) or flaps_norm, not both")
        out[cmd] = v / hi if name == "flaps" else v
    return out


def configure(aircraft, config: dict):
    """The aircraft with its configuration parameters set (a new Aircraft; ``config`` empty: itself)."""
    from .aircraft import JSBSimBuildup

    if not config:
        return aircraft
    if not isinstance(aircraft.model, JSBSimBuildup):
        raise SpecError(f"configuration parameters ({', '.join(config)}) are for JSBSim aircraft; "
                        f"{aircraft.name} has none")
    bu = aircraft.model
    cmds = commands(bu.m, config)
    return dataclasses.replace(aircraft, model=JSBSimBuildup(bu.m, cmds))


def describe(model) -> str:
    """'flaps 0..40 deg, speedbrake 0..1, gear 0..1' (``aeset aircraft``), or ''."""
    parts = []
    for name, (lo, hi) in available(model).items():
        parts.append(f"{name} 0..{math.degrees(hi):g} deg" if name == "flaps" else f"{name} 0..1")
    return ", ".join(parts)
