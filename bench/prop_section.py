"""Benchmark: a propeller aircraft's section (the jsbsim-c172p-vg preset, V x gamma at 5,000 ft,
full system) with the propeller's steady speed solved the old way and the new way, same process.

Old: engine/jsbsim/steady.py, propeller.py, piston.py and turboprop.py of a baseline commit
(default b8e577b, before the paired secant solver, the speed-independent engine parts computed
once and the distinct-inputs solve), loaded from git: each engine's PropUnit is the old one, over
copies of its engine and propeller with the old classes (their data are read the same way);
new: the checkout's.  Prints both
times (best of --repeat, alternating), the ratio, the calls each made to the propeller's power
and whether the sections agree (status and stability equal, largest |x|, |u| difference at the
attainable points); the load average before and after.  The last line is one JSON object.
    python bench/prop_section.py [--n 12] [--repeat 1] [--base b8e577b] [--preset jsbsim-c172p-vg]
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import os
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np

from aeset.engine.aircraft import load_aircraft
from aeset.engine.compute import compute
from aeset.engine.jsbsim.steady import PropUnit
from aeset.engine.presets import PRESETS

ROOT = Path(__file__).resolve().parents[1]


def old_module(rev: str, name: str) -> types.ModuleType:
    """engine/jsbsim/<name>.py of commit ``rev`` as a module of the installed package."""
    src = subprocess.run(["git", "show", f"{rev}:engine/jsbsim/{name}.py"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    mod = types.ModuleType(f"aeset.engine.jsbsim._{name}_{rev}")
    mod.__package__ = "aeset.engine.jsbsim"
    exec(compile(src, f"{rev}:engine/jsbsim/{name}.py", "exec"), mod.__dict__)
    return mod


def as_class(obj, cls):
    out = copy.copy(obj)
    out.__class__ = cls
    return out


def old_modules(rev: str) -> dict:
    """The baseline's propeller modules, loaded once for every engine of the aircraft."""
    return {k: old_module(rev, k) for k in ("steady", "propeller", "piston", "turboprop")}


def old_unit(mods: dict, unit):
    eng_cls = {"piston": mods["piston"].Piston, "turboprop": mods["turboprop"].TurboProp}[unit.kind]
    return mods["steady"].PropUnit(as_class(unit.engine, eng_cls), as_class(unit.prop, mods["propeller"].Propeller), unit.index)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=12, help="points per axis")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--base", default="b8e577b")
    ap.add_argument("--preset", default="jsbsim-c172p-vg")
    args = ap.parse_args()
    spec = PRESETS[args.preset].spec
    spec = dataclasses.replace(spec, axes=tuple(dataclasses.replace(a, count=args.n) for a in spec.axes))
    engines = load_aircraft(spec.aircraft).model.m.engines
    units = {"new": [e.engine for e in engines]}
    mods = old_modules(args.base)
    units["old"] = [old_unit(mods, u) for u in units["new"]]
    assert all(isinstance(u, PropUnit) for u in units["new"]), "not a propeller aircraft"
    calls = {"old": 0, "new": 0}
    which = ["new"]
    classes = {type(u.prop) for way in units.values() for u in way}
    methods = {(c, k): c.__dict__[k] for c in classes for k in ("at", "power") if k in c.__dict__}

    def counted(fn):
        def wrapped(self, *a, **k):
            calls[which[0]] += 1
            return fn(self, *a, **k)
        return wrapped

    for (c, k), fn in methods.items():
        setattr(c, k, counted(fn))
    load0 = os.getloadavg()[0]
    compute(spec, boundaries=False)   # warm-up: tables, imports
    times = {"old": [], "new": []}
    secs = {}
    for _ in range(args.repeat):
        for way in ("old", "new"):
            for e, u in zip(engines, units[way]):
                e.engine = u
            which[0] = way
            calls[way] = 0
            t = time.perf_counter()
            secs[way] = compute(spec, boundaries=False)
            times[way].append(time.perf_counter() - t)
    for e, u in zip(engines, units["new"]):
        e.engine = u
    for (c, k), fn in methods.items():
        setattr(c, k, fn)
    a, b = secs["old"], secs["new"]
    att = a.attainable & b.attainable
    out = {"preset": args.preset, "n": args.n, "base": args.base, "old_s": min(times["old"]), "new_s": min(times["new"]),
           "ratio": min(times["old"]) / min(times["new"]), "old_power_calls": calls["old"], "new_power_calls": calls["new"],
           "status_equal": bool(np.array_equal(a["status"], b["status"])),
           "stability_equal": bool(np.array_equal(a["stability"], b["stability"])),
           "max_dx": float(np.max(np.abs(a["x"][att] - b["x"][att]), initial=0.0)),
           "max_du": float(np.max(np.abs(a["u"][att] - b["u"][att]), initial=0.0)),
           "attainable": int(att.sum()), "load_before": load0, "load_after": os.getloadavg()[0]}
    print(f"{args.preset} {args.n} x {args.n}: old {out['old_s']:.2f} s, new {out['new_s']:.2f} s, "
          f"ratio {out['ratio']:.2f} (propeller power calls {calls['old']} -> {calls['new']})")
    print(f"status equal {out['status_equal']}, stability equal {out['stability_equal']}, "
          f"max |dx| {out['max_dx']:.2e}, max |du| {out['max_du']:.2e} over {out['attainable']} attainable points")
    print(f"load average {load0:.2f} before, {out['load_after']:.2f} after")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
