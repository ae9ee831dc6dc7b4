"""Benchmark: a 3 x 3 Mach x altitude atlas of 40 x 40 sections (f16-sl reduced, alpha -10..45 deg x
beta -20..20 deg, Omega_V = 0; Mach 0.3, 0.45, 0.6 x altitude 0, 5, 10 km), run serially, on a
LocalCluster of 1 and of 2 workers, and on 2 plain processes (multiprocessing, no Dask), in one
process, each run in a fresh cache.

Prints the four times and, against the serial run of the same process:
- speed-up on 2 workers (serial time / the 2-worker run's task phase, and with its cluster start),
  and that of 2 plain processes: what the machine gives two processes, which Dask cannot beat;
- per-task overhead on 1 worker: (1-worker task phase - serial time) / tasks, as a fraction of the
  mean serial task (the issue's aim: at most 10 %), in wall time;
- Dask's own CPU a task: the CPU the workers spent outside their tasks' threads (every task
  answers its thread's CPU) plus this process's (client, scheduler, nannies), as a fraction of the
  tasks' own CPU in the same run.  Not the difference of two runs' CPU times: on this 2-core VM
  CPU time grows with the machine's load (the same code's task, the tree of 2026-12-14, took
  0.25 s wall at load 1.3 then and 0.78-0.89 s CPU at load 6 on 2026-12-19), so two runs a minute
  apart can differ by more than Dask costs;
- a task's own CPU (its thread's) in each run, and the ratios 2 workers / 1 worker and 2 plain
  processes / serial: what running two busy processes on the 2 cores costs each task, Dask or not
  (on an idle machine; at load 4-9 on 2026-12-19 they ranged from 0.90 to 1.30, set by the other load);
- the ceilings: the granularity (9 tasks on 2 workers run in 5 rounds, so with equal tasks no
  schedule beats 9/5 = 1.8x; from the serial run's own task times, the best greedy, longest-first,
  schedule on 2 workers) and the CPU time (serial CPU / half the 2-worker run's CPU: perfect
  balance and no waiting on 2 otherwise idle cores);
then times one 40 x 40 x 20 stack (Omega_V -150..150 deg/s) serially and estimates a 20 x 20 Mach x
altitude envelope of such stacks on 1, 16 and 256 workers from it:
    T(W) = ceil(400 / W) * t_stack * (1 + overhead)        (cluster start not included).
Each of the four runs is repeated (``--repeat=N``, default 3, interleaved) and the best task
phase kept; every run prints the 1-minute load average when it started (other processes on the
machine make the wall times slower, and the CPU times too).  The last line is one JSON object
with every figure.  ``--readme`` also writes them into README.md between the markers
``<!-- bench/atlas.py -->`` and ``<!-- /bench/atlas.py -->``.

The serial run uses single-threaded BLAS, as Dask's nanny gives every worker
(OMP/MKL/OPENBLAS_NUM_THREADS=1): the same numerics on each side, so the overhead is Dask's alone
(with OpenBLAS's default of a thread per core the serial run spent about 5 % more CPU in its main
thread, measured on a loaded machine, and its spare threads took the second core).
    python bench/atlas.py [--readme] [--repeat=N]
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):  # before numpy is imported
    os.environ[_var] = "1"

import heapq  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import multiprocessing  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from aeset.engine.atlas import AtlasSpec, Sweep  # noqa: E402
from aeset.engine.atlas_run import prepare_worker, run_atlas, solve_task, start_local_cluster  # noqa: E402
from aeset.engine.cache import SectionCache  # noqa: E402
from aeset.engine.compute import AxisSpec, SectionSpec, compute, resolve_aircraft  # noqa: E402
from aeset.engine.units import DEG  # noqa: E402

RED = ("alpha", "beta", "omega_v")
README = Path(__file__).resolve().parents[1] / "README.md"


def main(write_readme: bool, repeat: int = 3) -> dict:
    base = SectionSpec("f16-sl", "reduced", RED,
                       (AxisSpec("alpha", -10 * DEG, 45 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)),
                       fixed=(("omega_v", 0.0),))
    atlas = AtlasSpec(base, (Sweep("mach", (0.3, 0.45, 0.6)), Sweep("altitude", (0.0, 5000.0, 10000.0))))
    n = math.prod(atlas.shape)
    compute(atlas.task_spec((0, 0)))  # warm-up of this process (imports, table set-up)
    load0 = os.getloadavg()[0]
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; {os.cpu_count()} cores; load average "
          + ", ".join(f"{x:.2f}" for x in os.getloadavg()) + "; serial BLAS threads "
          + os.environ["OPENBLAS_NUM_THREADS"], flush=True)
    runs, cpu, own, task_cpu, durations = {}, {}, {}, {}, None
    for rep in range(repeat):  # interleaved, the best of each kept: the machine's other load is the noise
        for label, kw in (("serial", {"serial": True}), ("1 worker", {"workers": 1}), ("2 workers", {"workers": 2}),
                          ("2 plain", {"plain": 2})):
            load = os.getloadavg()[0]
            with tempfile.TemporaryDirectory() as d:
                r, c = _run(atlas, SectionCache(d), kw)
            assert r.computed == n
            phase = r.seconds - r.startup_seconds
            if label not in runs or phase < runs[label].seconds - runs[label].startup_seconds:
                runs[label] = r
                if label == "serial":
                    durations = r.durations
            cpu[label] = min(cpu.get(label, float("inf")), c)
            if hasattr(r, "dask_cpu"):  # Dask's own CPU a task, and as a fraction of the tasks' own CPU in that run
                own[label] = min(own.get(label, (float("inf"),)), (r.dask_cpu / n, r.dask_cpu / sum(r.task_cpu_seconds)))
            task_cpu[label] = min(task_cpu.get(label, float("inf")), r.own_task_cpu if hasattr(r, "own_task_cpu") else c)
            print(f"{label:>9}: {r.seconds:6.2f} s ({r.startup_seconds:5.2f} s start, {phase:6.2f} s tasks); "
                  f"CPU {c:6.2f} s; load {load:.2f}", flush=True)
            if hasattr(r, "cpu_note"):
                print(r.cpu_note, flush=True)
    t_serial = runs["serial"].seconds
    t_task = t_serial / n
    phase1 = runs["1 worker"].seconds - runs["1 worker"].startup_seconds
    phase2 = runs["2 workers"].seconds - runs["2 workers"].startup_seconds
    overhead = (phase1 - t_serial) / n
    speedup, speedup_total = t_serial / phase2, t_serial / runs["2 workers"].seconds
    phase_plain = runs["2 plain"].seconds - runs["2 plain"].startup_seconds
    speedup_plain = t_serial / phase_plain
    cpu_overhead, cpu_fraction = own["1 worker"]
    print(f"CPU time (tasks only): serial {cpu['serial']:.2f} s, 1 worker {cpu['1 worker']:.2f} s, "
          f"2 workers {cpu['2 workers']:.2f} s, 2 plain processes {cpu['2 plain']:.2f} s; Dask's own CPU (outside the "
          f"tasks' threads) {1000 * cpu_overhead:.1f} ms a task = {100 * cpu_fraction:.1f} % of the tasks' own CPU on 1 "
          f"worker, {1000 * own['2 workers'][0]:.1f} ms = {100 * own['2 workers'][1]:.1f} % on 2")
    # the tasks' own CPU (their threads) on each: two busy processes on the 2 cores cost each task more
    # CPU than one does, Dask or not (the machine's share of the CPU ceiling below)
    print("a task's own CPU: " + ", ".join(f"{k} {1000 * v / n:.0f} ms" for k, v in task_cpu.items())
          + f"; 2 workers / 1 worker {task_cpu['2 workers'] / task_cpu['1 worker']:.2f}, "
          f"2 plain / serial {task_cpu['2 plain'] / task_cpu['serial']:.2f}")
    print(f"serial task {t_task:.3f} s; per-task overhead on Dask {1000 * overhead:.1f} ms = "
          f"{100 * overhead / t_task:.1f} % of a task (aim <= 10 %)")
    # what 2 workers could reach on 2 otherwise idle cores, from CPU time alone: the serial CPU over
    # half the 2-worker run's (client + workers), i.e. perfect balance and no waiting
    cpu_speedup = cpu["serial"] / (cpu["2 workers"] / 2)
    # what the tasks' granularity allows: the serial run's task times scheduled longest first on 2 workers
    grain_speedup = sum(durations) / _makespan(durations, 2)
    print(f"speed-up on 2 workers: {speedup:.2f}x for the tasks (aim >= 1.7x), {speedup_total:.2f}x with the "
          f"cluster start; 2 plain processes (no Dask) {speedup_plain:.2f}x, so Dask reached "
          f"{100 * speedup / speedup_plain:.0f} % of what the machine gave 2 processes; ceilings: {grain_speedup:.2f}x "
          f"from the granularity ({n} tasks of the serial run's times on 2 workers), {cpu_speedup:.2f}x from CPU time "
          f"on 2 idle cores (serial CPU / half the 2-worker run's CPU)")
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
           "cpu_overhead_fraction": round(cpu_fraction, 4),
           "cpu_overhead_2_workers_s": round(own["2 workers"][0], 4),
           "task_cpu_s": {k: round(v / n, 4) for k, v in task_cpu.items()},
           "plain_2_s": round(runs["2 plain"].seconds, 3), "speedup_2_plain": round(speedup_plain, 3),
           "cpu_speedup_2_workers": round(cpu_speedup, 3), "granularity_speedup_2_workers": round(grain_speedup, 3),
           "serial_task_s": [round(t, 3) for t in durations],
           "load_average": [round(load0, 2), round(load1, 2)], "cores": os.cpu_count(), "repeat": repeat}
    if write_readme:
        _write_readme(out)
    print(json.dumps(out))
    return out


def _run(atlas, cache, kw):
    """One run, and the CPU seconds it cost: this process's, plus its workers' while they ran the
    tasks (a LocalCluster started here and passed by address, so its workers can be asked).  A
    Dask run also gets ``dask_cpu``: the CPU its workers and this process spent outside the tasks
    (the workers' process CPU less each task thread's own, which every task answers, plus this
    process's: client, scheduler, nannies), measured within the run (see the module's note)."""
    if kw.get("serial"):
        stamps = []
        c0 = time.process_time()
        stamps.append(time.perf_counter())
        r = run_atlas(atlas, cache, serial=True, progress=lambda done, total, idx: stamps.append(time.perf_counter()))
        r.durations = [b - a for a, b in zip(stamps[1:], stamps[2:])]  # each task (compute and write)
        return r, time.process_time() - c0
    if kw.get("plain"):
        return _plain(atlas, cache, kw["plain"])
    from distributed import Client

    t0 = time.perf_counter()
    cluster = start_local_cluster(kw["workers"])  # as `aeset atlas` starts it
    start = time.perf_counter() - t0
    try:
        with Client(cluster) as watch:
            # the engine imported and the aircraft loaded on each worker first (run_atlas does it too,
            # then at no cost): a one-time start-up cost per worker, not a per-task one
            watch.run(prepare_worker, sorted({s.aircraft for _, s in atlas.tasks()}), [], None, "")
            w0 = sum(watch.run(time.process_time).values())
            c0 = time.process_time()
            r = run_atlas(atlas, cache, scheduler=cluster.scheduler_address)
            c1 = time.process_time()
            w1 = sum(watch.run(time.process_time).values())
    finally:
        cluster.close()
    r.seconds += start  # as `aeset atlas` starts its LocalCluster inside the run
    r.startup_seconds += start
    tasks_cpu = r.own_task_cpu = sum(r.task_cpu_seconds)
    r.dask_cpu = (c1 - c0) + (w1 - w0 - tasks_cpu)
    r.cpu_note = (f"           CPU: this process (client, scheduler, nannies) {c1 - c0:.2f} s, workers {w1 - w0:.2f} s, "
                  f"of which the tasks' own threads {tasks_cpu:.2f} s: Dask's own {r.dask_cpu:.2f} s")
    return r, (c1 - c0) + (w1 - w0)


def _plain_task(args):
    spec_dict, path, fingerprint = args
    c = time.process_time()
    solve_task(spec_dict, False, [], path, fingerprint)
    return time.process_time() - c


def _plain(atlas, cache, n: int):
    """The tasks on ``n`` plain processes (multiprocessing, spawned and prepared as Dask's workers
    are, with single-threaded BLAS), no Dask: what the machine allows ``n`` processes, to judge
    Dask's speed-up by.  CPU time: this process's and the pool processes' while they ran the tasks."""
    from aeset.engine.atlas_run import task_path

    tasks = atlas.tasks()
    jobs = [(spec.to_dict(), str(task_path(cache, spec, False)), resolve_aircraft(spec, ()).fingerprint)
            for _, spec in tasks]
    names = sorted({s.aircraft for _, s in tasks})
    ctx = multiprocessing.get_context("spawn")
    t0 = time.perf_counter()
    with ctx.Pool(n, initializer=prepare_worker, initargs=(names, [])) as pool:
        pool.map(time.sleep, [0.3] * n, chunksize=1)  # every process started and prepared
        start = time.perf_counter() - t0
        t1 = time.perf_counter()
        c0 = time.process_time()
        task_cpu = list(pool.imap_unordered(_plain_task, jobs, chunksize=1))
        phase = time.perf_counter() - t1
        c1 = time.process_time()
    cpu = (c1 - c0) + sum(task_cpu)
    from aeset.engine.atlas_run import AtlasRun

    r = AtlasRun(tasks=len(tasks), computed=len(tasks), workers=n, seconds=start + phase, startup_seconds=start)
    return r, cpu


def _makespan(times, workers: int) -> float:
    """The finish time of ``times`` given longest first, each to the worker free first."""
    free = [0.0] * workers
    for t in sorted(times, reverse=True):
        heapq.heapreplace(free, free[0] + t)
    return max(free)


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
            f"in wall time; Dask's own CPU (outside the tasks' threads, client and workers) "
            f"{1000 * o['cpu_overhead_s']:.0f} ms a task ({100 * o['cpu_overhead_fraction']:.1f} % of the tasks' CPU). "
            f"Two plain processes (multiprocessing, no Dask) gave {o['speedup_2_plain']:.2f}x, from CPU time 2 workers "
            f"could reach at most {o['cpu_speedup_2_workers']:.2f}x on 2 idle cores, and the granularity of "
            f"{o['tasks']} tasks on 2 workers allows at most {o['granularity_speedup_2_workers']:.2f}x. "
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
    main("--readme" in sys.argv[1:], int(reps[0]) if reps else 3)
