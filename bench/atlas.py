"""Benchmark: a 3 x 3 Mach x altitude atlas of 40 x 40 sections (f16-sl reduced, alpha -10..45 deg x
beta -20..20 deg, Omega_V = 0; Mach 0.3, 0.45, 0.6 x altitude 0, 5, 10 km), run serially and on a
LocalCluster of 1 and of 2 workers, in one process, each run in a fresh cache.

Prints the three times and, against the serial run of the same process:
- speed-up on 2 workers (serial time / the 2-worker run's task phase, and with its cluster start);
- per-task overhead on 1 worker: (1-worker task phase - serial time) / tasks, as a fraction of the
  mean serial task (the issue's aim: at most 10 %), in wall time and in CPU time (this process's
  plus the workers', asked before and after; independent of the machine's other load);
- from CPU time, the most 2 workers could reach on 2 otherwise idle cores: serial CPU / half the
  2-worker run's CPU (on a 2-core machine the client process, with the scheduler and the
  nannies, shares the 2 cores with the 2 workers; two busy workers on shared cores also cost
  more CPU each than one);
then times one 40 x 40 x 20 stack (Omega_V -150..150 deg/s) serially and estimates a 20 x 20 Mach x
altitude envelope of such stacks on 1, 16 and 256 workers from it:
    T(W) = ceil(400 / W) * t_stack * (1 + overhead)        (cluster start not included).
Each of the three runs is repeated (``--repeat=N``, default 2, interleaved) and the best task
phase kept.  The last line is one JSON object with every figure.  ``--readme`` also writes them
into README.md between the markers ``<!-- bench/atlas.py -->`` and ``<!-- /bench/atlas.py -->``.
    python bench/atlas.py [--readme] [--repeat=N]
"""
from __future__ import annotations

import json
import math
import os
import re
import sys
import tempfile
import time
from pathlib import Path

from aeset.engine.atlas import AtlasSpec, Sweep
from aeset.engine.atlas_run import prepare_worker, run_atlas, start_local_cluster
from aeset.engine.cache import SectionCache
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.units import DEG

RED = ("alpha", "beta", "omega_v")
README = Path(__file__).resolve().parents[1] / "README.md"


def main(write_readme: bool, repeat: int = 2) -> dict:
    base = SectionSpec("f16-sl", "reduced", RED,
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                       fixed=(("omega_v", 0.0),))
    atlas = AtlasSpec(base, (Sweep("mach", (0.3, 0.45, 0.6)), Sweep("altitude", (0.0, 5000.0, 10000.0))))
    n = math.prod(atlas.shape)
    compute(atlas.task_spec((0, 0)))  # warm-up of this process (imports, table set-up)
    load0 = os.getloadavg()[0]
    runs, cpu = {}, {}
    for rep in range(repeat):  # interleaved, the best of each kept: the machine's other load is the noise
        for label, kw in (("serial", {"serial": True}), ("1 worker", {"workers": 1}), ("2 workers", {"workers": 2})):
            with tempfile.TemporaryDirectory() as d:
                r, c = _run(atlas, SectionCache(d), kw)
            assert r.computed == n
            phase = r.seconds - r.startup_seconds
            if label not in runs or phase < runs[label].seconds - runs[label].startup_seconds:
                runs[label] = r
            cpu[label] = min(cpu.get(label, float("inf")), c)
            print(f"{label:>9}: {r.seconds:6.2f} s ({r.startup_seconds:5.2f} s cluster start, {phase:6.2f} s tasks); "
                  f"CPU {c:6.2f} s", flush=True)
    t_serial = runs["serial"].seconds
    t_task = t_serial / n
    phase1 = runs["1 worker"].seconds - runs["1 worker"].startup_seconds
    phase2 = runs["2 workers"].seconds - runs["2 workers"].startup_seconds
    overhead = (phase1 - t_serial) / n
    speedup, speedup_total = t_serial / phase2, t_serial / runs["2 workers"].seconds
    cpu_overhead = (cpu["1 worker"] - cpu["serial"]) / n
    print(f"CPU time (client + workers, tasks only): serial {cpu['serial']:.2f} s, 1 worker {cpu['1 worker']:.2f} s, "
          f"2 workers {cpu['2 workers']:.2f} s: Dask costs {1000 * cpu_overhead:.1f} ms CPU a task = "
          f"{100 * cpu_overhead * n / cpu['serial']:.1f} % (the machine's load does not enter CPU time)")
    print(f"serial task {t_task:.3f} s; per-task overhead on Dask {1000 * overhead:.1f} ms = "
          f"{100 * overhead / t_task:.1f} % of a task (aim <= 10 %)")
    print(f"speed-up on 2 workers: {speedup:.2f}x for the tasks (aim >= 1.7x), {speedup_total:.2f}x with the "
          f"cluster start")
    # what 2 workers could reach on 2 otherwise idle cores, from CPU time alone: the serial CPU over
    # half the 2-worker run's (client + workers), i.e. perfect balance and no waiting
    cpu_speedup = cpu["serial"] / (cpu["2 workers"] / 2)
    print(f"from CPU time: at most {cpu_speedup:.2f}x on 2 idle cores (serial CPU / half the 2-worker run's CPU)")
    stack = SectionSpec("f16-sl", "reduced", RED, base.axes + (AxisSpec("omega_v", -150 * DEG, 150 * DEG, 20),))
    t = time.perf_counter()
    compute(stack)
    t_stack = time.perf_counter() - t
    frac = max(overhead, 0.0) / t_task
    estimate = {w: math.ceil(400 / w) * t_stack * (1 + frac) for w in (1, 16, 256)}
    print(f"40 x 40 x 20 stack: {t_stack:.2f} s; a 20 x 20 envelope of them (400 tasks): "
          + ", ".join(f"{w} workers {_hms(s)}" for w, s in estimate.items()))
    load1 = os.getloadavg()[0]
    out = {"tasks": n, "serial_s": round(t_serial, 3), "one_worker_s": round(runs["1 worker"].seconds, 3),
           "two_workers_s": round(runs["2 workers"].seconds, 3),
           "startup_s": {k: round(r.startup_seconds, 3) for k, r in runs.items() if k != "serial"},
           "task_s": round(t_task, 4), "overhead_s": round(overhead, 4), "overhead_fraction": round(overhead / t_task, 4),
           "speedup_2_workers": round(speedup, 3), "speedup_2_workers_with_start": round(speedup_total, 3),
           "stack_s": round(t_stack, 3), "envelope_estimate_s": {str(w): round(s, 1) for w, s in estimate.items()},
           "cpu_s": {k: round(v, 3) for k, v in cpu.items()}, "cpu_overhead_s": round(cpu_overhead, 4),
           "cpu_overhead_fraction": round(cpu_overhead * n / cpu["serial"], 4),
           "cpu_speedup_2_workers": round(cpu_speedup, 3),
           "load_average": [round(load0, 2), round(load1, 2)], "cores": os.cpu_count(), "repeat": repeat}
    if write_readme:
        _write_readme(out)
    print(json.dumps(out))
    return out


def _run(atlas, cache, kw):
    """One run, and the CPU seconds it cost: this process's, plus its workers' while they ran the
    tasks (a LocalCluster started here and passed by address, so its workers can be asked)."""
    if kw.get("serial"):
        c0 = time.process_time()
        r = run_atlas(atlas, cache, serial=True)
        return r, time.process_time() - c0
    from distributed import Client

    t0 = time.perf_counter()
    cluster = start_local_cluster(kw["workers"])  # as `aeset atlas` starts it
    start = time.perf_counter() - t0
    try:
        with Client(cluster) as watch:
            # the engine imported and the aircraft loaded on each worker first (run_atlas does it too,
            # then at no cost): a one-time start-up cost per worker, not a per-task one
            watch.run(prepare_worker, sorted({s.aircraft for _, s in atlas.tasks()}), [])
            w0 = sum(watch.run(time.process_time).values())
            c0 = time.process_time()
            r = run_atlas(atlas, cache, scheduler=cluster.scheduler_address)
            c1 = time.process_time()
            w1 = sum(watch.run(time.process_time).values())
    finally:
        cluster.close()
    r.seconds += start  # as `aeset atlas` starts its LocalCluster inside the run
    r.startup_seconds += start
    print(f"           CPU: this process (client, scheduler, nannies) {c1 - c0:.2f} s, workers {w1 - w0:.2f} s")
    return r, (c1 - c0) + (w1 - w0)


def _hms(s: float) -> str:
    return f"{s / 3600:.1f} h" if s >= 5400 else f"{s / 60:.1f} min" if s >= 90 else f"{s:.0f} s"


def _write_readme(o: dict) -> None:
    e = o["envelope_estimate_s"]
    text = (f"<!-- bench/atlas.py -->\n`bench/atlas.py` (3 x 3 Mach x altitude atlas of 40 x 40 sections, "
            f"{o['cores']} cores, load average {o['load_average'][0]:g} at the start): serially "
            f"{o['serial_s']:.2f} s ({o['task_s']:.3f} s a task), on a LocalCluster of 1 worker "
            f"{o['one_worker_s']:.2f} s and of 2 workers {o['two_workers_s']:.2f} s, of which "
            f"{o['startup_s']['2 workers']:.1f} s starting the cluster; speed-up on 2 workers "
            f"{o['speedup_2_workers']:.2f}x for the tasks ({o['speedup_2_workers_with_start']:.2f}x with the start); "
            f"per-task overhead of Dask {1000 * o['overhead_s']:.0f} ms, {100 * o['overhead_fraction']:.1f} % of a task "
            f"in wall time, {1000 * o['cpu_overhead_s']:.0f} ms ({100 * o['cpu_overhead_fraction']:.1f} %) in CPU time "
            f"(client and workers; the other load on the machine does not enter it), and from CPU time 2 workers "
            f"could reach at most {o['cpu_speedup_2_workers']:.2f}x on 2 idle cores. "
            f"A 40 x 40 x 20 stack took {o['stack_s']:.2f} s, so a 20 x 20 Mach x altitude envelope of them "
            f"(400 tasks) would take about {_hms(e['1'])} on 1 worker, {_hms(e['16'])} on 16 and {_hms(e['256'])} "
            f"on 256 (ceil(400 / workers) rounds of one stack plus the measured overhead; cluster start and "
            f"network not included).\n<!-- /bench/atlas.py -->")
    readme = README.read_text()
    pat = re.compile(r"<!-- bench/atlas.py -->.*?<!-- /bench/atlas.py -->", re.S)
    if not pat.search(readme):
        raise SystemExit("README.md has no <!-- bench/atlas.py --> block")
    README.write_text(pat.sub(lambda m: text, readme))


if __name__ == "__main__":
    reps = [a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--repeat=")]
    main("--readme" in sys.argv[1:], int(reps[0]) if reps else 2)
