"""Running an atlas: every task (one section, stack or line) serially or on Dask distributed.

Each task's result goes to the section cache under the task's own cache key (aircraft data
fingerprint, spec, options, engine version) as soon as it is done.  A run that is interrupted
keeps every finished task; running the same atlas again finds them by their keys and computes
only the rest.

Dask: a ``LocalCluster`` with one single-threaded worker process per core by default, or an
existing scheduler by address (``tcp://host:8786``) or scheduler file (dask-jobqueue, Kubernetes,
``dask scheduler --scheduler-file``).  Workers need aeset installed and the aircraft data that
the spec names (the bundled aircraft come with the package; ``--data`` folders must exist at
the same path on the workers); every result's data fingerprint is checked against the client's,
so a worker with different data is an error, never a silently different atlas.  A task whose
worker dies is run again on another worker by the scheduler.

Who writes a task's file: when every worker sees the client's cache folder (always on a
LocalCluster; on a cluster with a shared file system), each worker writes its own task's file
and answers only a few numbers, so the client neither receives a whole section with its
eigenvectors nor spends its CPU on HDF5 and gzip (on a machine whose cores all run workers,
that CPU was taken from them).  Otherwise the worker answers the section and the client writes it.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from .atlas import AtlasSpec, validate_atlas, write_atlas
from .cache import SectionCache
from .compute import SectionSpec, resolve_aircraft
from .errors import AesetError
from .section import Section, SectionFileError


class AtlasError(AesetError):
    """An atlas could not be run: no scheduler, a failed task, workers with other aircraft data."""


@dataclass
class AtlasRun:
    tasks: int
    from_cache: int = 0
    computed: int = 0
    workers: int = 0  # 0: serial, in this process
    seconds: float = 0.0
    startup_seconds: float = 0.0  # connecting (or starting the LocalCluster) and preparing the workers
    task_seconds: list = field(default_factory=list)  # compute time of each computed task, s
    task_cpu_seconds: list = field(default_factory=list)  # CPU time of each task a Dask worker wrote (compute and save), s
    worker_writes: bool = False  # the Dask workers wrote their tasks' files (they see the cache folder)


def task_path(cache: SectionCache, spec: SectionSpec, line: bool) -> Path:
    """Where a task's result is cached: under the key ``aeset compute`` uses for the same spec, so
    the two share results; a line (which has located events) under a key of its own."""
    p = cache.path_for(spec)
    if not line:
        return p
    name, key = p.stem.rsplit("-", 1)
    return p.with_name(f"{name}-{hashlib.sha256((key + ':line').encode()).hexdigest()[:24]}{p.suffix}")


def solve_task(spec_dict: dict, line: bool, extra_dirs: list[str], path: str | None = None,
               fingerprint: str | None = None):
    """One task, as a worker runs it (module level, so that it pickles by reference).

    Without ``path`` it answers the section.  With ``path`` (a cache file the client sees too) it
    writes the section there itself, if its aircraft data has the client's ``fingerprint``, and
    answers only ``{"fingerprint", "compute_seconds", "cpu_seconds"}`` (``cpu_seconds``: the CPU
    time of the task's thread, compute and save, which tells a worker's own overhead apart)."""
    from .compute import compute
    from .lines import compute_line

    cpu0 = time.thread_time()
    spec = SectionSpec.from_dict(spec_dict)
    sec = (compute_line if line else compute)(spec, extra_dirs=[Path(d) for d in extra_dirs])
    if path is None:
        return sec
    if sec.attrs.get("fingerprint") != fingerprint:
        raise AtlasError(_other_data(spec.aircraft, sec.attrs.get("fingerprint"), fingerprint))
    sec.save(path)
    return {"fingerprint": sec.attrs.get("fingerprint"), "compute_seconds": float(sec.attrs.get("compute_seconds", 0.0)),
            "cpu_seconds": time.thread_time() - cpu0}


def _other_data(name, theirs, ours) -> str:
    return (f"a worker used other data for {name} (fingerprint {theirs}, here {ours}): "
            "install the same aeset and data")


def _finished(path: Path) -> bool:
    import h5py

    if not path.is_file():
        return False
    try:
        with h5py.File(path, "r") as f:
            return int(f.attrs.get("complete", 0)) == 1
    except OSError:
        return False


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


@contextlib.contextmanager
def _sigint_ignored():
    """Worker processes started inside inherit SIGINT ignored: Ctrl-C at the terminal reaches the
    whole process group, and only this process should handle it (keep results, stop the cluster)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def start_local_cluster(n: int):
    """A LocalCluster of ``n`` single-threaded worker processes (which ignore SIGINT: see above).

    Some of Dask's defaults only cost the tasks time here (every core runs a worker, and this
    process holds the scheduler and the nannies):
    - the workers' statistical profiler, whose thread samples the running task's stack every
      10 ms (a task is one long call into the engine, so its profile tells nothing): off;
    - ``MALLOC_TRIM_THRESHOLD_=65536`` for the workers, which also fixes glibc's mmap threshold, so
      every numpy temporary over 128 KiB is mapped and unmapped afresh (several times the page
      faults of a serial run, counted with getrusage): not set;
    - the event-loop health tick of every scheduler, nanny and worker (20 ms; it only feeds the
      "event loop was unresponsive" warning) every 500 ms, and the dashboard's system monitor
      every 2 s instead of 0.5 s: an idle cluster then costs about half the CPU;
    - the memory monitor of every worker and nanny (a psutil reading of the process every 100 ms)
      every second: a task's memory is bounded before it starts (the grid's memory check), and an
      idle worker then cost 6.7 ms CPU a second instead of 11.3, this process 12.4 instead of 17.1
      (1 worker, measured with a loaded machine's other work not entering CPU time)."""
    import dask
    from distributed import LocalCluster

    settings = {"distributed.worker.profile.enabled": False,
                "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                "distributed.admin.tick.interval": "500ms", "distributed.admin.system-monitor.interval": "2s",
                "distributed.worker.memory.monitor-interval": "1s"}
    with _sigint_ignored(), dask.config.set(settings):
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR)


def _connect(workers, scheduler, scheduler_file):
    from distributed import Client

    if scheduler or scheduler_file:
        where = scheduler or f"scheduler file {scheduler_file}"
        try:
            return Client(address=scheduler, scheduler_file=scheduler_file and str(scheduler_file),
                          timeout="15s", set_as_default=False), None
        except (OSError, TimeoutError, ValueError) as e:
            raise AtlasError(f"cannot reach the Dask scheduler at {where}: {e}") from None
    cluster = start_local_cluster(workers or available_cores())
    return Client(cluster, set_as_default=False), cluster


def _stop_local_workers() -> None:
    """End the LocalCluster's worker processes (the children this process started) and wait for them."""
    import multiprocessing

    for child in multiprocessing.active_children():
        child.terminate()
    for child in multiprocessing.active_children():
        child.join(timeout=5)
        if child.is_alive():
            child.kill()


def run_atlas(atlas: AtlasSpec, cache: SectionCache, *, serial: bool = False, workers: int | None = None,
              scheduler: str | None = None, scheduler_file: str | Path | None = None, progress=None,
              worker_writes: bool | None = None) -> AtlasRun:
    """Compute every task of the atlas not yet in the cache.

    ``progress(done, total, index)`` is called once for each task found in the cache (index None)
    and after each task computed (its sweep index).  KeyboardInterrupt stops the run; the tasks
    finished so far stay in the cache.  ``worker_writes``: Dask workers write their tasks' files
    themselves (True), send the sections to be written here (False), or the former when every
    worker sees the cache folder (None, the default).
    """
    t0 = time.perf_counter()
    extra = [str(d) for d in cache.extra_dirs]
    validate_atlas(atlas, cache.extra_dirs)
    tasks = atlas.tasks()
    paths = [task_path(cache, spec, atlas.line) for _, spec in tasks]
    fingerprints = [resolve_aircraft(spec, cache.extra_dirs).fingerprint for _, spec in tasks]
    todo = [i for i, p in enumerate(paths) if not _finished(p)]
    run = AtlasRun(tasks=len(tasks), from_cache=len(tasks) - len(todo))
    done = run.from_cache
    if progress is not None:
        progress(done, len(tasks), None)

    def keep(i, result):
        """A finished task: a section to write here, or what a worker that wrote it answered."""
        nonlocal done
        meta = result if isinstance(result, dict) else result.attrs
        if meta.get("fingerprint") != fingerprints[i]:
            raise AtlasError(_other_data(tasks[i][1].aircraft, meta.get("fingerprint"), fingerprints[i]))
        if isinstance(result, dict):
            run.task_cpu_seconds.append(float(result.get("cpu_seconds", 0.0)))
            if not _finished(paths[i]):
                raise AtlasError(f"a worker wrote its task to {paths[i]}, which this machine does not see: "
                                 "give the workers this cache folder on a shared file system")
        else:
            result.save(paths[i])
        run.computed += 1
        run.task_seconds.append(float(meta.get("compute_seconds", 0.0)))
        done += 1
        if progress is not None:
            progress(done, len(tasks), tasks[i][0])

    if todo and serial:
        for i in todo:
            keep(i, solve_task(tasks[i][1].to_dict(), atlas.line, extra))
    elif todo:
        t_connect = time.perf_counter()
        client, cluster = _connect(workers, scheduler, scheduler_file)
        run.startup_seconds = time.perf_counter() - t_connect
        try:
            run.workers = len(client.scheduler_info().get("workers", {}))
            sees_cache = _check_workers(client, tasks, fingerprints, extra, cache.root)
            run.startup_seconds = time.perf_counter() - t_connect
            writes = run.worker_writes = sees_cache if worker_writes is None else worker_writes
            _run_on(client, atlas, tasks, todo, paths, fingerprints if writes else None, extra, keep)
        except BaseException:
            if cluster is not None:
                _stop_local_workers()  # their running tasks are lost anyway: do not wait for them
            raise
        finally:
            with contextlib.suppress(Exception):
                client.close()
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close()
                _stop_local_workers()
    run.seconds = time.perf_counter() - t0
    return run


def prepare_worker(names: list[str], extra_dirs: list[str], probe: str | None = None, token: str = "") -> dict:
    """Run on every worker before the tasks: import the engine with the modules a task imports
    lazily (h5py 65 ms, the boundary and curve code 30-40 ms CPU, measured at load 11) and load
    the atlas's aircraft, so the first task pays for neither (a one-time cost per worker, not a
    per-task one); answer the engine version, the data fingerprints and whether the file
    ``probe`` holds ``token`` here (the worker sees the client's cache folder)."""
    import h5py  # noqa: F401

    from . import __version__, compute, curves, lines  # noqa: F401  (imported here, not in the first task)
    from .aircraft import load_aircraft

    try:
        sees = probe is not None and Path(probe).read_text() == token
    except OSError:
        sees = False
    return {"engine": __version__, "sees_cache": sees,
            "fingerprints": {n: load_aircraft(n, extra_dirs=[Path(d) for d in extra_dirs]).fingerprint for n in names}}


def _check_workers(client, tasks, fingerprints, extra, cache_root: Path) -> bool:
    """Prepare and check every worker; True when all of them see the cache folder ``cache_root``."""
    import secrets

    from . import __version__
    from .safe_io import atomic_write

    names = sorted({spec.aircraft for _, spec in tasks})
    want = {spec.aircraft: fp for (_, spec), fp in zip(tasks, fingerprints)}
    token = secrets.token_hex(16)
    probe = cache_root / f".atlas-probe-{token[:8]}"
    try:
        atomic_write(probe, token.encode())
    except OSError:  # a cache this process cannot write: the tasks' saves will say so
        probe = None
    try:
        answers = client.run(prepare_worker, names, extra, probe and str(probe), token)
    except Exception as e:  # a worker without aeset, or without the data: its own error, one line
        raise AtlasError(f"a Dask worker cannot run aeset tasks: {type(e).__name__}: {e}") from None
    finally:
        if probe is not None:
            with contextlib.suppress(OSError):
                probe.unlink()
    for addr, a in answers.items():
        if a["engine"] != __version__:
            raise AtlasError(f"worker {addr} runs aeset {a['engine']}, here {__version__}")
        for n, fp in a["fingerprints"].items():
            if fp != want[n]:
                raise AtlasError(f"worker {addr} has other data for {n} (fingerprint {fp}, here {want[n]})")
    return bool(answers) and all(a.get("sees_cache") for a in answers.values())


def _run_on(client, atlas, tasks, todo, paths, fingerprints, extra, keep):
    """Submit the tasks and keep each as it finishes; with ``fingerprints`` the workers write the
    files (at ``paths``) themselves."""
    from distributed import as_completed

    futures = {}
    for i in todo:
        where = (str(paths[i]), fingerprints[i]) if fingerprints is not None else ()
        fut = client.submit(solve_task, tasks[i][1].to_dict(), atlas.line, extra, *where,
                            key=f"aeset-{paths[i].stem}", pure=False)
        futures[fut] = i
    try:
        for fut in as_completed(list(futures), loop=client.loop):
            i = futures.pop(fut)
            if fut.status == "error":
                exc = fut.exception()
                where = ", ".join(f"{sw.name} = {sw.values[j]}" for sw, j in zip(atlas.sweeps, tasks[i][0]))
                raise AtlasError(f"task at {where} failed: {type(exc).__name__}: {exc}")
            keep(i, fut.result())
            fut.release()
    finally:
        if futures:
            with contextlib.suppress(Exception):
                client.cancel(list(futures))


def assemble(atlas: AtlasSpec, cache: SectionCache, path: str | Path) -> Path:
    """Write the atlas file from the cached tasks, then hold the cache to its size cap again.

    A task missing from the cache (removed by another process's eviction since it was computed)
    is computed here again."""
    tasks = atlas.tasks()
    extra = [str(d) for d in cache.extra_dirs]

    def sections():
        for idx, spec in tasks:
            p = task_path(cache, spec, atlas.line)
            try:
                sec = Section.load(p)
            except SectionFileError:
                sec = solve_task(spec.to_dict(), atlas.line, extra)
                sec.save(p)
            yield idx, p.stem, sec

    out = write_atlas(path, atlas, sections())
    cache.evict()
    return out


def up_to_date(atlas: AtlasSpec, cache: SectionCache, path: str | Path) -> bool:
    """True when ``path`` is a sound, complete atlas of this spec whose tasks have today's cache
    keys (same aircraft data, options and engine version)."""
    from .atlas import Atlas

    try:
        at = Atlas(path)
        if at.spec != atlas:
            return False
        keys = at.task_keys()
    except (OSError, KeyError, ValueError, AesetError):
        return False
    return all(keys[idx] == task_path(cache, spec, atlas.line).stem for idx, spec in atlas.tasks())
