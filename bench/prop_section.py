"""Benchmark: a propeller aircraft's section (the jsbsim-c172p-vg preset, V x gamma at 5,000 ft,
full system) with the propeller's steady speed solved the old way and the new way, same process.

Old: engine/jsbsim/steady.py of a baseline commit (default b8e577b, before the paired secant
solver, the speed-independent engine parts computed once and the distinct-inputs solve),
loaded from git and put in place of each engine's PropUnit; new: the checkout's.  The piston and
propeller modules are the checkout's for both (same arithmetic as the baseline's).  Prints both
times (best of --repeat, alternating), the ratio, the calls each made to the propeller's power
and whether the sections agree (status and stability equal, largest |x|, |u| difference at the
attainable points); the load average before and after.  The last line is one JSON object.
    python bench/prop_section.py [--n 12] [--repeat 1] [--base b8e577b] [--preset jsbsim-c172p-vg]
"""
from __future__ import annotations

import argparse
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
from aeset.engine.jsbsim.propeller import Propeller
from aeset.engine.jsbsim.steady import PropUnit
from aeset.engine.presets import PRESETS

ROOT = Path(__file__).resolve().parents[1]


def old_steady(rev: str) -> types.ModuleType:
    src = subprocess.run(["git", "show", f"{rev}:engine/jsbsim/steady.py"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    mod = types.ModuleType("steady_" + rev)
    exec(compile(src, f"{rev}:engine/jsbsim/steady.py", "exec"), mod.__dict__)
    return mod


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
    old = old_steady(args.base)
    units["old"] = [old.PropUnit(u.engine, u.prop, u.index) for u in units["new"]]
    assert all(isinstance(u, PropUnit) for u in units["new"]), "not a propeller aircraft"
    calls = {"old": 0, "new": 0}
    which = ["new"]
    power, at = Propeller.power, Propeller.at

    def counted(fn):
        def wrapped(self, *a, **k):
            calls[which[0]] += 1
            return fn(self, *a, **k)
        return wrapped

    Propeller.power, Propeller.at = counted(power), counted(at)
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
    Propeller.power, Propeller.at = power, at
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
