"""Benchmark: live sections.  A 20-step Mach sweep (0.40 -> 0.59) and a 20-step x_cg sweep
(0.30 -> 0.395 cbar) of the 40 x 40 reduced f16-sl section (alpha -10..45 deg, beta -20..20 deg,
Omega_V = 0, H 5 km), each step computed cold and warm-started from the previous step's warm
result, in one run (``warm``: the exact set, with the coarse multi-start; ``live``: a drag step
as the explorer computes it, warm-started from the previous live step: no multi-start, no point
analysis, the aircraft's data loaded once, the kept inverse Jacobians of ``engine/reuse.py``).
Prints per-step times, the cold/warm ratio and the label agreement (status and class identical)
of warm against cold per step and over the sweep, with the time and the load average (the aims
are wall-clock figures: measure on a quiet machine), and per live step its model calls and model
rows (``Dynamics.f_and_load``): counts that do not depend on the load, to judge a change by.  Boundary curves are left out of both (the
live explorer draws them only on release).  The last line is JSON.
    python bench/live.py
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import replace

import numpy as np

from aeset.engine import equations
from aeset.engine.aircraft import load_aircraft
from aeset.engine.compute import AxisSpec, SectionSpec, compute, resolve_aircraft
from aeset.engine.units import DEG

MODEL = [0, 0]  # model calls and rows since the last reset (counted around Dynamics.f_and_load)
_f_and_load = equations.Dynamics.f_and_load


def _counted(self, x, u, blocks=None):
    MODEL[0] += 1
    MODEL[1] += np.shape(x)[0]
    return _f_and_load(self, x, u, blocks)


def labels(sec):
    return np.stack([sec["status"], sec["stability"]], axis=-1)


def sweep(name, specs):
    compute(specs[0], boundaries=False)  # imports, tables
    prev = live_prev = compute(specs[0], boundaries=False)
    loaded = load_aircraft(specs[0].aircraft)
    cold_t, warm_t, live_t, live_cpu, agree, calls, rows = [], [], [], [], [], [], []
    same = total = live_same = 0
    print(f"{name}: step  cold_ms  warm_ms  live_ms  ratio  agree_%  live_agree_%  warm_branch  live_calls  live_rows")
    for k, spec in enumerate(specs[1:], 1):
        t = time.perf_counter()
        cold = compute(spec, boundaries=False)
        cold_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        warm = compute(spec, boundaries=False, warm_start=prev)
        warm_t.append(time.perf_counter() - t)
        equations.Dynamics.f_and_load = _counted
        MODEL[:] = [0, 0]
        t, c = time.perf_counter(), time.process_time()
        live = compute(spec, aircraft=resolve_aircraft(spec, loaded=loaded), boundaries=False,
                       warm_start=live_prev, multistart=False, point_analysis=False)
        live_t.append(time.perf_counter() - t)
        live_cpu.append(time.process_time() - c)
        equations.Dynamics.f_and_load = _f_and_load
        calls.append(MODEL[0])
        rows.append(MODEL[1])
        live_eq = np.all(labels(cold) == labels(live), axis=-1)
        live_same += int(live_eq.sum())
        eq = np.all(labels(cold) == labels(warm), axis=-1)
        same += int(eq.sum())
        total += eq.size
        agree.append(float(eq.mean()))
        print(f"{name}: {k:4d} {1e3 * cold_t[-1]:8.1f} {1e3 * warm_t[-1]:8.1f} {1e3 * live_t[-1]:8.1f}"
              f" {cold_t[-1] / warm_t[-1]:6.2f} {100 * agree[-1]:8.2f} {100 * live_eq.mean():8.2f}"
              f" {warm.attrs.get('warm_branch_points', 0):6d} {calls[-1]:11d} {rows[-1]:10d}")
        prev, live_prev = warm, live
    med_c, med_w, med_l = float(np.median(cold_t)), float(np.median(warm_t)), float(np.median(live_t))
    out = {"sweep": name, "steps": len(specs) - 1, "cold_median_s": round(med_c, 4), "warm_median_s": round(med_w, 4),
           "warm_max_s": round(max(warm_t), 4), "ratio_median": round(med_c / med_w, 2),
           "label_agreement": round(same / total, 5), "live_median_s": round(med_l, 4),
           "live_ratio_median": round(med_c / med_l, 2),
           "live_cpu_median_s": round(float(np.median(live_cpu)), 4), "live_label_agreement": round(live_same / total, 5),
           "live_model_calls_mean": round(float(np.mean(calls)), 2), "live_model_rows_mean": round(float(np.mean(rows)), 1)}
    print(f"{name}: median cold {1e3 * med_c:.1f} ms, warm {1e3 * med_w:.1f} ms, ratio {med_c / med_w:.2f}x, "
          f"labels {100 * same / total:.2f} % identical; live {1e3 * med_l:.1f} ms, ratio {med_c / med_l:.2f}x, "
          f"labels {100 * live_same / total:.2f} % (CPU {1e3 * np.median(live_cpu):.1f} ms; a step {np.mean(calls):.1f} model "
          f"calls, {np.mean(rows):.0f} rows)")
    return out


def main():
    print(time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "load average", "%.2f %.2f %.2f" % os.getloadavg())
    base = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                       fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4)
    mach = [replace(base, mach=round(0.40 + 0.01 * k, 4)) for k in range(21)]
    xcg = [replace(base, x_cg=round(0.30 + 0.005 * k, 4)) for k in range(21)]
    results = [sweep("mach", mach), sweep("x_cg", xcg)]
    print("load average at the end", "%.2f %.2f %.2f" % os.getloadavg())
    print(json.dumps(results))


if __name__ == "__main__":
    main()
