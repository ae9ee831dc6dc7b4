"""Tabs that come and go leave nothing behind (issue 10, item 2): a real in-process ``Explorer``
and real websocket clients (app/wsclient.py), half of them closing before their panel and first
section arrive.  After the cycles the server lists no session, no ``Session`` object is alive,
the log holds no traceback, and the process's resident memory is back near where it was (a generous explicit tolerance:
the leak seen before was 22 sessions left and +630 MB after 50 connections)."""
from __future__ import annotations

import gc
import logging
import threading
import time
from pathlib import Path

from aeset.app.serve import Explorer, _release_memory
from aeset.app.session import Session
from aeset.app.wsclient import ViserClient

from conftest import free_port

CYCLES, WAVE = 20, 10
RSS_TOLERANCE_MB = 150.0


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise AssertionError("no VmRSS in /proc/self/status")


def alive_sessions() -> int:
    gc.collect()
    return sum(isinstance(o, Session) for o in gc.get_objects())


def one_tab(url: str, early: bool) -> None:
    c = ViserClient(url)
    if early:
        time.sleep(0.01)  # gone before the server has built its panel
    else:
        c.wait_for(lambda m: m["type"] == "LabelMessage", timeout=120)
    c.close()


def drained(ex: Explorer, deadline_s: float = 300.0) -> None:
    """Wait until the server has finished with every connection (a liveness bound, generous)."""
    t0 = time.monotonic()
    while ex.sessions or ex._connecting:
        assert time.monotonic() - t0 < deadline_s, f"{len(ex.sessions)} sessions still listed"
        time.sleep(0.1)
    with ex._sessions_lock:  # assigned and started under this lock
        timer = ex._trim_timer
    if timer is not None:
        timer.join()  # the memory hand-back the server schedules after the last tab left


def test_connect_close_cycles_leave_no_session_and_memory_comes_back(tmp_path, caplog):
    caplog.set_level(logging.INFO)
    ex = Explorer(port=free_port(), cache_dir=tmp_path / "cache")
    try:
        one_tab(ex.url, early=False)  # warm: imports, the default section, viser's threads
        drained(ex)
        rss0 = rss_mb()
        for start in range(0, CYCLES, WAVE):
            ts = [threading.Thread(target=one_tab, args=(ex.url, k % 2 == 1)) for k in range(start, start + WAVE)]
            for t in ts:
                t.start()
            for t in ts:
                t.join()
        drained(ex)
        assert ex.sessions == {}
        # a closed tab's Session can outlive the server's lists by a moment (Explorer._connect closes
        # an early-gone tab's session after taking it off the connecting list; viser's disconnect
        # coroutine holds the client handle, whose callbacks hold the session, until its callbacks
        # return; a loaded machine stretches both): freed within a generous bound, then its memory
        # handed back as the server does 1 s after a tab leaves
        t0 = time.monotonic()
        while (alive := alive_sessions()) != 0:
            assert time.monotonic() - t0 < 120, f"{alive} Session objects alive with no tab"
            time.sleep(0.2)
        _release_memory()
        grown = rss_mb() - rss0
        assert grown < RSS_TOLERANCE_MB, f"RSS grew {grown:.0f} MB over {CYCLES} connect/close cycles"
        # a tab gone while its panel was built is one log line, never a traceback
        assert [r.getMessage() for r in caplog.records if r.exc_info] == []
    finally:
        ex.stop()
