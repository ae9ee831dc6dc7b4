"""The explorer under load: the real server (``aeset-serve`` in its own process) with 8 concurrent
websocket clients for 60 s doing what users do (pick a paper preset, click markers, compute a
small section, sometimes cancel it), then 30 rapid connect/close cycles (half of them closing
before their first section arrives).

    .venv/bin/python bench/app_load.py [--clients 8] [--seconds 60] [--cycles 30]

Prints the requests and errors per kind, the tracebacks in the server's log, p50/p95 of
click -> spectrum (over the socket, as the browser sees it) and the server's RSS at the start
(no client), during the load (its peak) and after every client left.  Aims (issue 10, item 13):
0 errors, 0 tracebacks, p95 <= 250 ms, RSS after within 100 MB of the start.  Each client speaks
the browser's protocol (app/wsclient.py); an error is an action whose answer did not come within
its timeout, a status line in the error colour, or a connection that closed under the client.
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from aeset.app import scene
from aeset.app.wsclient import ViserClient
from aeset.engine.aircraft import DATA_DIR
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.units import DEG
from served import free_port, percentiles

AIM_P95 = 0.250
AIM_RSS_MB = 100.0
ERROR_COLOUR = "#c0392b"  # app/panel.py: a status line said as an error
REDUCED = [n for n, p in PRESETS.items() if p.kind != "line" and p.spec.system == "reduced"
           and len(p.spec.axes) == 2 and (DATA_DIR / "sections" / f"{n}.h5").is_file()]


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


class Server:
    """``python -m aeset.app.serve`` on a free port with a fresh cache; its output kept."""

    def __init__(self, cache: str):
        self.port = free_port()
        self.proc = subprocess.Popen([sys.executable, "-m", "aeset.app.serve", "--port", str(self.port),
                                      "--cache", cache], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, bufsize=1)
        self.log: list[str] = []
        self._ready = threading.Event()
        threading.Thread(target=self._read, daemon=True).start()
        if not self._ready.wait(120):
            raise RuntimeError("the server did not start:\n" + "".join(self.log[-20:]))
        self.url = f"http://127.0.0.1:{self.port}"

    def _read(self):
        for line in self.proc.stdout:
            self.log.append(line)
            if "aeset explorer:" in line:
                self._ready.set()

    def tracebacks(self) -> int:
        return sum("Traceback (most recent call last)" in line for line in self.log)

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def _text(html: str) -> str:
    return re.sub(r"<[^>]+>", "", html)


class Tab:
    """One browser tab: the client, the uuids of its status line and spectrum, what it shows."""

    def __init__(self, url: str, rng: np.random.Generator, stats):
        self.c = ViserClient(url)
        self.rng, self.stats = rng, stats
        self.c.wait_for(lambda m: m["type"] == "LabelMessage", timeout=60)
        msgs = [m for _, m in self.c.messages]
        compute = next(i for i, m in enumerate(msgs) if m.get("props", {}).get("label") == "Compute / show")
        self.msg_uuid = next(m["uuid"] for m in msgs[compute:] if m["type"] == "GuiHtmlMessage")
        hint = next(i for i, m in enumerate(msgs) if "Click a marker" in str(m.get("props", {}).get("content", "")))
        self.spectrum_uuid = next(m["uuid"] for m in msgs[hint:] if m["type"] == "GuiPlotlyMessage")
        self.shown: str | None = "f16-fig6a"  # the server's default section (app/serve.py DEFAULT_PRESETS)
        self.selected: tuple | None = None  # the clicked grid point in the section shown
        self.sections = {}

    def section(self, name: str) -> Section:
        if name not in self.sections:
            self.sections[name] = Section.load(DATA_DIR / "sections" / f"{name}.h5")
        return self.sections[name]

    def status_after(self, since: int, done, timeout: float) -> str:
        """The status line as the page holds it, from message ``since`` on, once ``done(text)``; an
        error-coloured one counts as an error (and ends the wait).  viser sends only a line's newest
        text between two of its sends, so the line is read as a state (ViserClient.props), not
        as one particular message."""
        def pred(props):
            html = props.get("content", "")
            return ERROR_COLOUR in html or done(_text(html))
        try:
            _, props = self.c.wait_props(self.msg_uuid, pred, timeout=timeout, since=since)
        except TimeoutError:
            seen = [_text(m["updates"]["content"]) for m in self.c.find(
                lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == self.msg_uuid
                and "content" in m["updates"], since=since)]
            raise TimeoutError(f"no answer in {timeout:g} s; status lines meanwhile: {seen[-4:]}") from None
        html = props["content"]
        if ERROR_COLOUR in html:
            raise RuntimeError(f"status: {_text(html)[:120]}")
        return _text(html)

    # -- actions -------------------------------------------------------------------------
    def preset(self):
        name = str(self.rng.choice([n for n in REDUCED if n != self.shown]))
        n = self.c.count()
        self.c.set_value("Paper preset", name)
        self.status_after(n, lambda t: t.startswith(("bundled", "cached", "computed")), 60)
        self.shown, self.selected = name, None

    def click(self):
        """Click an attainable marker other than the selected one (a second click on the selected
        point changes nothing on the page, so viser sends nothing), until its spectrum shows."""
        sec = self.section(self.shown)
        att = [tuple(a) for a in np.argwhere(sec.attainable) if tuple(a) != self.selected]
        i, j = att[self.rng.integers(len(att))]
        p = scene.layout_for(sec).positions(np.array([i]), np.array([j]))[0]
        n = self.c.count()
        before = self.c.props(self.spectrum_uuid)
        t0 = time.perf_counter()
        self.c.click_scene(p + [0, 0, 10.0], (0, 0, -1.0))
        # shown: visible, with a figure other than the one held before (the same figure again, only
        # made visible, when this point was clicked in this section before a preset round trip)
        t, _ = self.c.wait_props(self.spectrum_uuid, lambda s: s.get("visible") and (
            not before.get("visible") or s.get("_plotly_json_str") != before.get("_plotly_json_str")),
            timeout=30, since=n)
        self.selected = (i, j)
        self.stats.latency.append(t - t0)

    def compute(self, cancel: bool):
        """A small section over the shown preset's ranges (8..14 points an axis), maybe cancelled."""
        sec = self.section(self.shown)
        for k, ax in enumerate(sec.axes[:2]):
            scale = DEG if ax.units in ("rad", "rad/s") else 1.0
            lo, hi = ax.values[0] / scale, ax.values[-1] / scale
            self.c.set_value(f"Axis {k + 1} start : stop : points", f"{lo:g} : {hi:g} : {int(self.rng.integers(8, 15))}")
        n = self.c.count()
        self.c.click_button("Compute / show")
        if cancel:
            time.sleep(float(self.rng.uniform(0.05, 0.3)))
            self.c.click_button("Cancel")
        text = self.status_after(n, lambda t: t.startswith(("cached", "computed", "cancelled")), 120)
        self.stats.outcome[text.split()[0].rstrip(":")] += 1
        self.shown, self.selected = None, None  # another grid (or none): clicks need its layout, so a preset first

    def act(self):
        if self.shown is None:
            return "preset", self.preset
        kind = str(self.rng.choice(["preset", "click", "click", "click", "compute", "cancel"]))
        fn = {"preset": self.preset, "click": self.click, "compute": lambda: self.compute(False),
              "cancel": lambda: self.compute(True)}[kind]
        return kind, fn

    def close(self):
        self.c.close()


class Stats:
    def __init__(self):
        self.lock = threading.Lock()
        self.requests = collections.Counter()
        self.errors = collections.Counter()
        self.samples: list[str] = []
        self.latency: list[float] = []
        self.outcome = collections.Counter()

    def error(self, kind: str, e: BaseException):
        with self.lock:
            self.errors[kind] += 1
            if len(self.samples) < 10:
                self.samples.append(f"{kind}: {type(e).__name__}: {str(e)[:160]}")


def user(url: str, seed: int, until: float, stats: Stats):
    rng = np.random.default_rng(seed)
    try:
        tab = Tab(url, rng, stats)
    except Exception as e:  # noqa: BLE001 - counted
        stats.error("connect", e)
        return
    try:
        while time.monotonic() < until:
            kind, fn = tab.act()
            with stats.lock:
                stats.requests[kind] += 1
            try:
                fn()
            except Exception as e:  # noqa: BLE001 - counted
                stats.error(kind, e)
                tab.shown = None
                if tab.c._closed:
                    stats.error("connection closed", e)
                    return
            time.sleep(float(rng.uniform(0.05, 0.5)))  # a user's pause
    finally:
        tab.close()


def cycles(url: str, n: int, stats: Stats, wave: int = 10):
    """``n`` connect/close cycles, ``wave`` at a time; every other one closes at once (before its
    panel and first section arrive), the others after the first section."""
    def one(k):
        try:
            c = ViserClient(url)
            if k % 2:
                time.sleep(0.02)
            else:
                c.wait_for(lambda m: m["type"] == "LabelMessage", timeout=60)
            c.close()
        except Exception as e:  # noqa: BLE001 - counted
            stats.error("cycle", e)
    for start in range(0, n, wave):
        ts = [threading.Thread(target=one, args=(k,)) for k in range(start, min(n, start + wave))]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        with stats.lock:
            stats.requests["connect/close"] += len(ts)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--cycles", type=int, default=30)
    args = ap.parse_args(argv)
    load0 = os.getloadavg()[0]
    stats = Stats()
    with tempfile.TemporaryDirectory() as cache:
        srv = Server(cache)
        try:
            time.sleep(1.0)
            rss0 = rss_mb(srv.proc.pid)
            peak = [rss0]
            stop = threading.Event()

            def sample():
                while not stop.wait(0.5):
                    peak.append(rss_mb(srv.proc.pid))
            threading.Thread(target=sample, daemon=True).start()
            until = time.monotonic() + args.seconds
            users = [threading.Thread(target=user, args=(srv.url, k, until, stats)) for k in range(args.clients)]
            for t in users:
                t.start()
            for t in users:
                t.join()
            rss_load = rss_mb(srv.proc.pid)
            cycles(srv.url, args.cycles, stats)
            time.sleep(5.0)  # the server hands closed tabs' memory back 1 s after the last one left
            stop.set()
            rss_after = rss_mb(srv.proc.pid)
            tracebacks = srv.tracebacks()
        finally:
            srv.stop()
    p50, p95 = percentiles(stats.latency, 0.95) if stats.latency else (float("nan"),) * 2
    n_err = sum(stats.errors.values())
    print(f"{args.clients} clients for {args.seconds:g} s, then {args.cycles} connect/close cycles; "
          f"load average {load0:.2f} on {os.cpu_count()} cores at the start")
    print("requests:", ", ".join(f"{k} {v}" for k, v in sorted(stats.requests.items())),
          f"(computes ended: {', '.join(f'{k} {v}' for k, v in sorted(stats.outcome.items()))})")
    print(f"errors: {n_err}" + (" (" + ", ".join(f"{k} {v}" for k, v in stats.errors.items()) + ")" if n_err else ""))
    for s in stats.samples:
        print("   ", s)
    print(f"server tracebacks: {tracebacks}")
    print(f"click -> spectrum ({len(stats.latency)} clicks): p50 {p50 * 1e3:.0f} ms, p95 {p95 * 1e3:.0f} ms; "
          f"aim p95 {AIM_P95 * 1e3:.0f} ms, ratio {p95 / AIM_P95:.2f}")
    print(f"server RSS: start {rss0:.0f} MB, peak during the load {max(peak):.0f} MB, after the clients "
          f"{rss_load:.0f} MB, after the cycles and 5 s {rss_after:.0f} MB (aim within {AIM_RSS_MB:.0f} MB "
          f"of the start: {rss_after - rss0:+.0f} MB)")
    ok = n_err == 0 and tracebacks == 0 and p95 <= AIM_P95 and rss_after - rss0 <= AIM_RSS_MB
    print("aims met" if ok else "aims NOT met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
