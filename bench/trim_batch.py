"""Benchmark: batched Newton trim against a per-point scipy.optimize.root loop.

1,600 reduced-system f16-sl points (alpha -10..45 deg x beta -20..20 deg, Omega_V = 0,
M 0.4, H 5 km), both from the same default guesses.  Prints both times, the ratio, and the
fraction of points on which both agree (status attainable or not, and stability class).
    python bench/trim_batch.py
"""
from __future__ import annotations

import json
import time

import numpy as np
from scipy.optimize import root

from aeset.engine import REDUCED, FlightCondition, TrimOptions, TrimProblem, classify, linearize, load_aircraft
from aeset.engine.units import DEG


def main():
    ac = load_aircraft("f16-sl")
    fc = FlightCondition.from_mach(5000.0, 0.4)
    prob = TrimProblem(ac, fc, REDUCED, ("alpha", "beta", "omega_v"))
    a, b = np.meshgrid(np.linspace(-10, 45, 40) * DEG, np.linspace(-20, 20, 40) * DEG, indexing="ij")
    y = np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], axis=1)
    z0 = prob.default_guess(y)
    prob.solve(y[:10], z0[:10])  # warm-up
    t = time.perf_counter()
    batch = prob.solve(y, z0, TrimOptions())
    t_batch = time.perf_counter() - t

    n = REDUCED.n
    t = time.perf_counter()
    att_loop = np.zeros(len(y), dtype=bool)
    cls_loop = np.full(len(y), -1)
    for i in range(len(y)):
        sol = root(lambda z: prob.residual(z[None, :], y[i:i + 1])[0], z0[i], method="hybr", tol=1e-12)
        z = sol.x
        inside = np.all((z > prob.lower) & (z < prob.upper))
        ok = sol.success and np.max(np.abs(prob.residual(z[None, :], y[i:i + 1]))) < 1e-9 and inside
        if ok:
            A, _ = linearize(prob, z[None, :n], z[None, n:])
            att_loop[i] = True
            cls_loop[i] = classify(np.linalg.eigvals(A))[0]
    t_loop = time.perf_counter() - t
    agree = np.mean((batch.attainable == att_loop) & (np.where(batch.attainable, batch.stability, -1) == cls_loop))
    out = {"points": len(y), "batched_s": round(t_batch, 4), "scipy_root_loop_s": round(t_loop, 3),
           "ratio": round(t_loop / t_batch, 1), "agreement": round(float(agree), 4),
           "attainable_batched": int(batch.attainable.sum()), "attainable_loop": int(att_loop.sum())}
    print(f"batched Newton: {t_batch:.4f} s   scipy root loop: {t_loop:.3f} s   ratio {t_loop / t_batch:.1f}x")
    print(f"agreement on status and class: {100 * agree:.2f} %")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
