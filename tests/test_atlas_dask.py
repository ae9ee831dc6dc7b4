"""Atlases on a real Dask cluster: `dask scheduler` and `dask worker` processes on 127.0.0.1.

The same atlas through --scheduler, a LocalCluster and serially gives identical files; a worker
killed in the middle of an atlas costs nothing but time; Ctrl-C keeps the finished tasks and the
same command resumes from them.  Every process a test starts is stopped, also when it fails.
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from aeset.engine.atlas import AtlasSpec, Sweep
from aeset.engine.atlas_run import assemble, run_atlas, task_path
from aeset.engine.cache import SectionCache
from aeset.engine.compute import AxisSpec, SectionSpec
from aeset.engine.units import DEG

from conftest import free_port
from test_atlas import assert_atlases_equal

BIN = Path(sys.executable).parent
ATLAS_ARGS = ["--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=-10:40:14", "--axis", "beta=-20:20:12",
              "--set", "omega_v=30", "--over", "mach=0.3:0.5:3", "--over", "altitude_m=0,6000"]


class Processes:
    """Processes started by a test, each in its own session so that its whole tree can be stopped."""

    def __init__(self, log_dir: Path):
        self.log_dir, self.started = log_dir, []

    def start(self, name, *argv, env=None) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")
        # SIGINT at its default, as in a terminal's foreground job: a test run started in the
        # background of a shell without job control inherits SIGINT ignored, and so would the
        # atlas that the Ctrl-C test interrupts (seen: it then ran to its end, exit 0)
        p = subprocess.Popen([str(a) for a in argv], stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                             env=env, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        self.started.append(p)
        return p

    def kill(self, p: subprocess.Popen, sig=signal.SIGKILL):
        try:
            os.killpg(p.pid, sig)  # the group of this one process (its nanny's worker with it)
        except ProcessLookupError:
            pass

    def stop_all(self):
        for p in self.started:
            self.kill(p, signal.SIGTERM)
        deadline = time.monotonic() + 10
        for p in self.started:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.kill(p)
                p.wait(timeout=5)
        for p in self.started:  # nothing of any group is left
            try:
                os.killpg(p.pid, 0)
            except ProcessLookupError:
                continue
            self.kill(p)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-threaded workers on 127.0.0.1, random free ports."""
    from distributed import Client

    procs = Processes(tmp_path_factory.mktemp("dask-logs"))
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    try:
        procs.start("scheduler", BIN / "dask", "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard")
        for name in ("w1", "w2"):
            procs.start(name, BIN / "dask", "worker", address, "--nthreads", "1", "--nworkers", "1", "--name", name,
                        "--host", "127.0.0.1", "--no-dashboard")
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        yield address, procs
    finally:
        procs.stop_all()


def _cli(*args, env, timeout=240):
    p = subprocess.run([str(BIN / "aeset"), *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)
    assert p.returncode == 0, p.stderr
    return p


def test_scheduler_local_cluster_and_serial_give_identical_atlases(cluster, tmp_path):
    address, _ = cluster
    files = {}
    for mode, extra in (("scheduler", ["--scheduler", address]), ("local", ["--workers", "2"]), ("serial", ["--serial"])):
        env = dict(os.environ, AESET_CACHE=str(tmp_path / f"cache-{mode}"))  # each computes every task itself
        files[mode] = tmp_path / f"{mode}.h5"
        run = json.loads(_cli("atlas", *ATLAS_ARGS, *extra, "-o", files[mode], "--json", env=env).stdout)["run"]
        assert (run["tasks"], run["computed"], run["from_cache"]) == (6, 6, 0)
        assert run["workers"] == (0 if mode == "serial" else 2)
        # workers on this machine see the cache folder, so they write their tasks' files themselves
        assert run["worker_writes"] == (mode != "serial")
    assert_atlases_equal(files["scheduler"], files["serial"])
    assert_atlases_equal(files["local"], files["serial"])


def test_sections_sent_back_to_the_client_give_the_same_atlas(cluster, tmp_path):
    """Workers that do not see the cache folder send whole sections, written by the client."""
    address, _ = cluster
    base = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 40 * DEG, 12), AxisSpec("beta", -20 * DEG, 20 * DEG, 10)),
                       fixed=(("omega_v", 30 * DEG),))
    atlas = AtlasSpec(base, (Sweep("mach", (0.3, 0.5)), Sweep("altitude", (0.0, 6000.0))))
    sent = SectionCache(tmp_path / "sent")
    run = run_atlas(atlas, sent, scheduler=address, worker_writes=False)
    assert (run.computed, run.workers, run.worker_writes) == (4, 2, False)
    serial = SectionCache(tmp_path / "serial")
    run_atlas(atlas, serial, serial=True)
    assert_atlases_equal(assemble(atlas, sent, tmp_path / "a.h5"), assemble(atlas, serial, tmp_path / "s.h5"))


def test_a_worker_tells_whether_it_sees_the_cache_folder(tmp_path):
    from aeset.engine.atlas_run import prepare_worker

    probe = tmp_path / ".atlas-probe"
    probe.write_text("token-1")
    assert prepare_worker(["f16-sl"], [], str(probe), "token-1")["sees_cache"] is True
    assert prepare_worker(["f16-sl"], [], str(probe), "token-2")["sees_cache"] is False  # another machine's file
    assert prepare_worker(["f16-sl"], [], str(tmp_path / "absent"), "token-1")["sees_cache"] is False
    assert prepare_worker(["f16-sl"], [])["sees_cache"] is False


def _kill_when_busy(address, name, procs, proc, seen: dict):
    """Watch the scheduler; kill worker ``name`` as soon as it holds an atlas task."""
    from distributed import Client

    with Client(address, timeout="30s") as c:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            addr = [a for a, w in c.scheduler_info()["workers"].items() if w.get("name") == name]
            busy = c.processing(workers=addr) if addr else {}
            keys = [k for v in busy.values() for k in v if str(k).startswith("aeset-")]
            if keys:
                seen["keys"] = keys
                procs.kill(proc)  # SIGKILL to the worker and its nanny: no goodbye to the scheduler
                return
            time.sleep(0.01)


def test_worker_killed_mid_atlas_completes_identical(cluster, tmp_path):
    from distributed import Client

    address, procs = cluster
    victim = procs.start("victim", BIN / "dask", "worker", address, "--nthreads", "1", "--nworkers", "1",
                         "--name", "victim", "--host", "127.0.0.1", "--no-dashboard")
    with Client(address, timeout="30s") as c:
        c.wait_for_workers(3, timeout=60)
    base = SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", -10 * DEG, 40 * DEG, 20), AxisSpec("beta", -20 * DEG, 20 * DEG, 16)),
                       fixed=(("omega_v", 30 * DEG),))
    atlas = AtlasSpec(base, (Sweep("mach", (0.3, 0.4, 0.5)), Sweep("altitude", (0.0, 3000.0, 6000.0))))
    seen: dict = {}
    watcher = threading.Thread(target=_kill_when_busy, args=(address, "victim", procs, victim, seen))
    watcher.start()
    cache = SectionCache(tmp_path / "cache")
    try:
        run = run_atlas(atlas, cache, scheduler=address)
    finally:
        watcher.join(timeout=60)
    assert seen.get("keys"), "the victim was never given a task"
    assert victim.wait(timeout=10) is not None
    with Client(address, timeout="30s") as c:
        assert "victim" not in {w.get("name") for w in c.scheduler_info()["workers"].values()}
    # the victim's tasks were rerun elsewhere: every task is there, and equal to a serial run
    assert (run.tasks, run.computed, run.worker_writes) == (9, 9, True)
    assert len(run.task_cpu_seconds) == 9 and min(run.task_cpu_seconds) > 0  # each kept task's own CPU, from its worker
    assert all(task_path(cache, spec, False).is_file() for _, spec in atlas.tasks())
    serial = SectionCache(tmp_path / "serial")
    run_atlas(atlas, serial, serial=True)
    assert_atlases_equal(assemble(atlas, cache, tmp_path / "a.h5"), assemble(atlas, serial, tmp_path / "s.h5"))


def test_ctrl_c_keeps_finished_tasks_and_the_same_command_resumes(tmp_path):
    env = dict(os.environ, AESET_CACHE=str(tmp_path / "cache"))
    cache_dir = tmp_path / "cache"
    # tasks of 40 x 40 points: large enough that two workers cannot finish all 15 between the first
    # cached file and the Ctrl-C on a quiet machine (with 18 x 14 they did, exit 0 instead of 130)
    args = ["atlas", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=-10:40:40",
            "--axis", "beta=-20:20:40", "--set", "omega_v=30", "--over", "mach=0.2:0.6:5",
            "--over", "altitude_m=0,4000,8000", "-o", tmp_path / "atlas.h5", "--json"]
    procs = Processes(tmp_path)
    try:
        p = procs.start("interrupted", BIN / "aeset", *args, "--workers", "2", env=env)
        deadline = time.monotonic() + 600  # liveness bounds, generous: a loaded machine starts a cluster slowly
        while time.monotonic() < deadline and len(list(cache_dir.glob("*.h5"))) < 1 and p.poll() is None:
            time.sleep(0.01)
        assert p.poll() is None and len(list(cache_dir.glob("*.h5"))) >= 1, "no task finished, or the atlas ended"
        os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole foreground group
        assert p.wait(timeout=300) == 130
        log = (tmp_path / "interrupted.log").read_text()
        assert "interrupted" in log and "resume" in log and "Traceback" not in log, log
        kept = len(list(cache_dir.glob("*.h5")))
        assert 1 <= kept < 15 and not (tmp_path / "atlas.h5").exists()
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # the LocalCluster's workers went with it
            try:
                os.killpg(p.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.05)
        else:
            raise AssertionError("processes of the interrupted atlas outlived it")
    finally:
        procs.stop_all()
    run = json.loads(_cli(*args, "--serial", env=env, timeout=1800).stdout)["run"]  # 40 x 40 tasks serially:
    assert run["from_cache"] == kept and run["computed"] == 15 - kept              # 240 s was short at load 18
    fresh_env = dict(os.environ, AESET_CACHE=str(tmp_path / "fresh"))
    _cli(*args[:-3], "-o", tmp_path / "fresh.h5", "--serial", env=fresh_env, timeout=1800)
    assert_atlases_equal(tmp_path / "atlas.h5", tmp_path / "fresh.h5")
