"""Benchmark: 20 x 20 level trims of jsbsim:f16 three ways, and a 40 x 40 reduced section.

Grid: 20 altitudes 1..10 km x 20 Mach numbers 0.35..0.8, wings level, gamma = 0, beta = 0.
1. aeset's batched engine: all 400 points in one Newton batch, each in its own flight condition
   (``TrimProblem.over``: altitude, air and JSBSim's effective gravity there), A, B and
   eigenvalues included; also timed, for the step's ratio, one batch per altitude (20 points
   each, as before the all-conditions batch existed);
2. JSBSim's own do_trim(0), point by point (engine/jsbsim/oracle.py level_trim);
3. a per-point scipy.optimize.root loop (unknowns alpha, elevator, throttle; theta = alpha)
   with the JSBSim oracle as the model (its FCS off, given aeset's steady FCS outputs, as in
   tests/test_jsbsim.py), no eigenvalues.
Prints the times, the ratios and the agreement (alpha, elevator, thrust), then the time of a
40 x 40 reduced alpha x beta section of jsbsim:f16 against the built-in f16's, same process
(the least of three computes, wall and CPU).
    python bench/jsbsim_trim.py [--quick]
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time

import numpy as np
from scipy.optimize import root

from aeset.engine import FlightCondition, load_aircraft
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.equations import FULL
from aeset.engine.jsbsim.oracle import Oracle, level_trim
from aeset.engine.trim import TrimOptions, TrimProblem
from aeset.engine.units import DEG, FT

LBF = 4.4482216152605
# from the default guesses (alpha 5 deg, throttle 0.5) steps of 0.2 of each range converge
# every point of the grid in <= 7 iterations; the default 0.5 overshoots at 1-3 km.  (With
# standard gravity, 9.80665 m/s^2, instead of JSBSim's at each altitude, two points have no
# equilibrium: their trim needs the lift the f16's leading-edge-flap step jumps over at alpha
# 5 or 15 deg; Newton cycles across it and stops after 7 iterations, tests/test_newton_cycles.py)
OPTIONS = TrimOptions(max_step=0.2)


def grid(n):
    return np.linspace(1000.0, 10000.0, n), np.linspace(0.35, 0.8, n)


def conditions(alts, g_eff):
    out = []
    for i, h in enumerate(alts):
        fc = FlightCondition.from_mach(h, 0.5, "jsbsim")
        out.append(dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=g_eff[i])))
    return out


def aeset_trims(ac, alts, machs, g_eff, per_altitude=False):
    """alpha, elevator, throttle (alts, machs, 3), the time, the number of points with eigenvalues."""
    names = ("V", "gamma", "turn_rate", "beta")
    t = time.perf_counter()
    fcs = conditions(alts, g_eff)
    ys = [np.stack([machs * fc.air.a] + [0 * machs] * 3, axis=1) for fc in fcs]
    if per_altitude:
        batches = [TrimProblem(ac, fc, FULL, names).solve(y, None, OPTIONS) for fc, y in zip(fcs, ys)]
    else:
        prob = TrimProblem.over(ac, [fc for fc in fcs for _ in machs], FULL, names)
        batches = [prob.solve(np.concatenate(ys), None, OPTIONS)]
    dt = time.perf_counter() - t
    x = np.concatenate([b.x for b in batches])
    u = np.concatenate([b.u for b in batches])
    ok = np.concatenate([b.status for b in batches]) == 0
    ev = np.concatenate([b.eigenvalues for b in batches])
    out = np.full((x.shape[0], 3), np.nan)
    out[ok] = np.stack([x[ok, 3], u[ok, 0], u[ok, 3]], axis=1)
    return out.reshape(alts.size, machs.size, 3), dt, int(np.isfinite(ev[ok]).all(axis=1).sum())


def jsbsim_trims(ac, alts, machs):
    out = np.full((alts.size, machs.size, 3), np.nan)
    g = np.zeros(alts.size)
    t = time.perf_counter()
    for i, h in enumerate(alts):
        a = FlightCondition.from_mach(h, 0.5, "jsbsim").air.a
        for k, m in enumerate(machs):
            j = level_trim(ac.path, h / FT, m * a / FT)
            if j is not None:
                out[i, k] = j["alpha"], j["elevator_pos"], j["throttle_cmd"]
                g[i] = j["g_eff_fps2"] * FT
    return out, time.perf_counter() - t, g


def oracle_root_trims(ac, alts, machs, g_eff):
    """scipy root on (alpha, elevator, throttle) with JSBSim's forces: X - m g sin th = 0,
    Z + m g cos th = 0, M = 0 with theta = alpha (level, wings level, beta 0, no rates)."""
    bu, m = ac.model, ac.model.m
    orc = Oracle(m.path, len(m.engines))
    out = np.full((alts.size, machs.size, 3), np.nan)
    one, zero = np.ones(1), np.zeros(1)
    t = time.perf_counter()
    for i, h in enumerate(alts):
        fc = FlightCondition.from_mach(h, 0.5, "jsbsim")
        fc = dataclasses.replace(fc, air=dataclasses.replace(fc.air, g=g_eff[i]))
        for k, mach in enumerate(machs):
            V = mach * fc.air.a

            def residual(z):
                a, de, thr = z
                u = {"elevator": de * one, "aileron": zero, "rudder": zero, "throttle": thr * one}
                env, _ = bu.env_for(a * one, zero, zero, zero, zero, V * one, u, fc, 0.0)
                props = {n: env.get(n) for n in m.needed if n.startswith("fcs/") and not n.startswith("fcs/throttle")}
                res, _ = orc.evaluate(h / FT, a * one, zero, V / FT * one, zero, zero, zero, props,
                                      throttle=env.get("fcs/throttle-pos-norm"))
                X = (res[0, 0] + res[0, 6]) * LBF
                Z = (res[0, 2] + res[0, 8]) * LBF
                M = (res[0, 4] + res[0, 10]) * LBF * FT
                W = ac.mass * fc.air.g
                return [(X - W * np.sin(a)) / W, (Z + W * np.cos(a)) / W, M / (W * ac.cbar)]

            sol = root(residual, [0.05, 0.0, 0.3], method="hybr", tol=1e-12)
            if sol.success:
                out[i, k] = sol.x
    return out, time.perf_counter() - t


def agreement(a, b):
    both = np.isfinite(a[..., 0]) & np.isfinite(b[..., 0])
    d = np.abs(a - b)[both]
    return int(both.sum()), (float(d[:, 0].max() / DEG), float(d[:, 1].max() / DEG), float(d[:, 2].max())) if both.any() else None


def section_time(name, atm):
    spec = SectionSpec(name, "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 44.9 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                       fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.4, atmosphere=atm)
    compute(spec)   # warm-up (tables, caches)
    wall, cpu = [], []
    for _ in range(3):   # the least of three: the machine's other load only ever adds
        t, c = time.perf_counter(), time.process_time()
        compute(spec)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return min(wall), min(cpu)


def main(argv):
    n = 6 if "--quick" in argv else 20
    ac = load_aircraft("jsbsim:f16")
    alts, machs = grid(n)
    j, t_j, g = jsbsim_trims(ac, alts, machs)
    g = np.where(g > 0, g, 9.80665)
    aeset_trims(ac, alts[:1], machs[:2], g[:1])   # warm-up
    a1, t_a1, _ = aeset_trims(ac, alts, machs, g, per_altitude=True)
    a, t_a, n_eig = aeset_trims(ac, alts, machs, g)
    same = float(np.nanmax(np.abs(a - a1)))
    r, t_r = oracle_root_trims(ac, alts, machs, g)
    throttle_note = "throttle: JSBSim's command vs aeset's"
    ag_j, ag_r = agreement(a, j), agreement(a, r)
    (t_sj, c_sj), (t_sb, c_sb) = section_time("jsbsim:f16", "jsbsim"), section_time("f16", "isa")
    out = {"points": n * n, "aeset_batched_s": round(t_a, 3), "aeset_eigenvalues": n_eig,
           "aeset_per_altitude_s": round(t_a1, 3), "ratio_jsbsim_over_aeset_per_altitude": round(t_j / t_a1, 1),
           "per_altitude_vs_batched_max_diff": same,
           "jsbsim_do_trim_s": round(t_j, 3), "scipy_root_oracle_s": round(t_r, 3),
           "ratio_jsbsim_over_aeset": round(t_j / t_a, 1), "ratio_root_over_aeset": round(t_r / t_a, 1),
           "agree_with_jsbsim": ag_j, "agree_with_root": ag_r,
           "section_40x40_jsbsim_f16_s": round(t_sj, 3), "section_40x40_f16_s": round(t_sb, 3),
           "section_40x40_jsbsim_f16_cpu_s": round(c_sj, 3), "section_40x40_f16_cpu_s": round(c_sb, 3)}
    print(f"{n} x {n} level trims of jsbsim:f16")
    print(f"  aeset, one batch per altitude: {t_a1:.3f} s   (JSBSim {t_j / t_a1:.1f}x)")
    print(f"  aeset, all conditions in one batch (eigenvalues of {n_eig} points): {t_a:.3f} s   "
          f"({t_a1 / t_a:.2f}x the per-altitude batches; largest difference {same:.1e})")
    print(f"  JSBSim do_trim(0) per point:  {t_j:.3f} s   ({t_j / t_a:.1f}x aeset)")
    print(f"  scipy root + JSBSim oracle:   {t_r:.3f} s   ({t_r / t_a:.1f}x aeset)")
    for label, ag in (("JSBSim's trim", ag_j), ("the root loop", ag_r)):
        if ag:
            print(f"  vs {label}: {ag[0]} points both trimmed; max |d alpha| {ag[1][0]:.1e} deg, "
                  f"|d elevator| {ag[1][1]:.1e} deg, |d throttle| {ag[1][2]:.1e} ({throttle_note})")
    print(f"40 x 40 reduced section (least of 3): jsbsim:f16 {t_sj:.3f} s ({c_sj:.3f} s CPU), "
          f"built-in f16 {t_sb:.3f} s ({c_sb:.3f} s CPU) ({t_sj / t_sb:.2f}x)")
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
