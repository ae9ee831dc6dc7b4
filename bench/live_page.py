"""The page's side of ``bench/app_live.py``: what the page records on its own clock (``RECORDER``),
what the server records of each step (``record_*``), and their analysis per drag (``analyse``,
``page_time``), the main thread's time in a DevTools trace (``main_thread_time``).

Per drag, from the page's records: updates per second (live frames between mouse down and up),
the latency from the slider event that set a value to the frame showing its section, release
(mouse up) -> the frame of the exact section at the final value, -> the first frame at the full
pixel ratio after it (the page may draw it at a drag's ratio first), -> the frame with its
boundary curves, and the scene's renders.
"""
from __future__ import annotations

import json
import logging
import math
import statistics
import time

RECORDER = r"""() => {
  const rec = window.__live = {slider: [], frames: [], down: [], up: [], moves: [], long: [], posts: []};
  addEventListener('mousedown', e => rec.down.push(e.timeStamp), true);
  addEventListener('mouseup', e => rec.up.push(e.timeStamp), true);
  // where the page's time goes: each mouse move as the page handles it, its main thread's long
  // tasks (> 50 ms: rendering, message handling), and each message the page hands to its
  // websocket worker (viser's client sends through a Worker; slider values are among them)
  addEventListener('mousemove', e => rec.moves.push(performance.now()), true);
  try {
    new PerformanceObserver(l => { for (const e of l.getEntries()) rec.long.push([e.startTime, e.duration]); })
      .observe({type: 'longtask', buffered: true});
  } catch (e) {}
  // each render of the scene (three.js calls the scene's onBeforeRender in every render)
  rec.renders = []; rec.full = [];
  const hookScene = () => { const sc = window.__viserMutable && window.__viserMutable.scene;
    if (!sc) { setTimeout(hookScene, 100); return; }
    const prev = sc.onBeforeRender;   // chained: the page's own hook (app/motion.py) keeps running
    // after the page's own hooks (app/motion.py sets the frame's pixel ratio there): a render at the
    // device's full ratio also goes to rec.full (the sharp frames)
    sc.onBeforeRender = function (renderer) { const t = performance.now();
      const out = typeof prev === "function" ? prev.apply(this, arguments) : undefined;
      rec.renders.push(t); if (renderer.getPixelRatio() >= (window.devicePixelRatio || 1)) rec.full.push(t); return out; }; };
  hookScene();
  const post = Worker.prototype.postMessage;
  Worker.prototype.postMessage = function (...a) { rec.posts.push(performance.now()); return post.apply(this, a); };
  const seen = new Set();
  new MutationObserver(muts => {
    const t = performance.now();
    for (const m of muts) {
      const el = m.target.nodeType === 1 ? m.target : m.target.parentElement;
      if (!el) continue;
      const g = /(live|exact) (\S+) ([-0-9.e]+):/.exec(el.textContent || '');
      if (!g || el.textContent.length > 400) continue;
      const kind = el.textContent.includes('curves drawn') ? 'curves' : g[1];
      const key = kind + g[0] + (el.textContent.includes('(cached)') ? 'c' : '');
      if (seen.has(key + rec.up.length)) continue;
      seen.add(key + rec.up.length);
      requestAnimationFrame(() => requestAnimationFrame(tf => rec.frames.push(
        {kind: kind, value: parseFloat(g[3]), dom: t, frame: tf})));
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
  window.__watchThumb = (id) => {
    const root = document.getElementById(id);
    const push = m => rec.slider.push({value: parseFloat(m[m.length - 1].target.getAttribute('aria-valuenow')),
                                       t: performance.now()});
    new MutationObserver(push).observe(root, {attributes: true, subtree: true, attributeFilter: ['aria-valuenow']});
  };
}"""



class Errors(logging.Handler):
    def __init__(self):
        super().__init__(logging.ERROR)
        self.records = []

    def emit(self, record):
        self.records.append(self.format(record))



def record_requests(worker) -> list:
    """The time.monotonic() of each slider message the tab's LiveWorker gets from now on."""
    stamps, request = [], worker.request

    def recorded(target, final=False):
        if not final:  # a slider message (a release is the page's own, app/live.py RELEASE_JS)
            stamps.append(time.monotonic())
        request(target, final)

    worker.request = recorded
    return stamps


def record_steps(session) -> dict:
    """Wall and CPU (the worker thread's) ms of each live step the tab runs from now on, drag
    steps and exact ones apart, and of drawing each (``_show_step``: the chain, the scene in place,
    the panel)."""
    out = {"drag": [], "exact": [], "draw": []}
    step, show = session.live_worker._step, session._show_step

    def timed(target, final):
        t, c = time.perf_counter(), time.thread_time()
        try:
            return step(target, final)
        finally:
            out["exact" if final else "drag"].append((1e3 * (time.perf_counter() - t), 1e3 * (time.thread_time() - c)))

    def drawn(*a, **k):
        t, c = time.perf_counter(), time.thread_time()
        try:
            return show(*a, **k)
        finally:
            out["draw"].append((1e3 * (time.perf_counter() - t), 1e3 * (time.thread_time() - c)))

    session.live_worker._step, session._show_step = timed, drawn
    return out


def record_release_path(session) -> dict:
    """The server's side of each release from now on: the time.monotonic() of the page's release
    message (app/live.py RELEASE_JS) and of each exact section handed to the scene (the end of
    ``_show_step`` for a final step: the scene messages are queued then)."""
    out = {"release": [], "ready": []}
    request, show = session.live_worker.request, session._show_step

    def released(target, final=False):
        if final:
            out["release"].append(time.monotonic())
        return request(target, final)

    def shown(*a, **k):
        try:
            return show(*a, **k)
        finally:
            if a[4] if len(a) > 4 else k.get("final"):
                out["ready"].append(time.monotonic())

    session.live_worker.request, session._show_step = released, shown
    return out


def release_to_ready(path) -> list:
    """ms from each release to the next exact section handed to the scene (NaN: none came)."""
    return [1e3 * (next((t for t in path["ready"] if t >= r), math.nan) - r) for r in path["release"]]


def pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else float("nan")


def analyse(rec, n_before):
    """Per drag (the n-th mouse up after n_before): rate, latencies, release -> final, renders."""
    out = []
    slider = rec["slider"]
    for d, (t_down, t_up) in enumerate(zip(rec["down"][n_before:], rec["up"][n_before:])):
        live = [f for f in rec["frames"] if f["kind"] == "live" and t_down <= f["frame"] <= t_up + 1e3]
        during = [f for f in live if f["frame"] <= t_up]
        lat = []
        for f in live:
            first = [s["t"] for s in slider if abs(s["value"] - f["value"]) < 1e-9 and t_down - 50 <= s["t"] <= f["dom"]]
            if first:
                lat.append(f["frame"] - first[0])
        settled = [s for s in slider if s["t"] <= t_up + 100][-1]  # the value the thumb ended on
        final_value = settled["value"]
        # the exact section at that value, shown after the thumb got there: a slow mouse-up can come
        # after it (release -> final is then 0: the final frame was on screen when the user let go)
        exact, curves = ([f for f in rec["frames"] if f["kind"] == kind and abs(f["value"] - final_value) < 1e-9
                          and f["frame"] >= settled["t"]] for kind in ("exact", "curves"))
        # the first frame at the full pixel ratio showing it (the page may draw the exact section
        # at a drag's ratio first)
        sharp = [t for t in rec["full"] if exact and t >= exact[0]["dom"]]
        seq = [v["value"] for v in slider if t_down <= v["t"] <= t_up]
        values = sum(a != b for a, b in zip(seq, seq[1:])) + bool(seq)  # the thumb's values, in turn
        out.append({"drag": d, "seconds": (t_up - t_down) / 1e3, "updates": len(during), "values": values,
                    "values_per_s": values / max((t_up - t_down) / 1e3, 1e-9),
                    "updates_per_s": len(during) / max((t_up - t_down) / 1e3, 1e-9),
                    "latency_median_ms": statistics.median(lat) if lat else float("nan"),
                    "latency_p90_ms": pct(lat, 0.9), "final_value": final_value,
                    "release_to_final_ms": max(0.0, exact[0]["frame"] - t_up) if exact else float("nan"),
                    "release_to_sharp_ms": max(0.0, sharp[0] - t_up, exact[0]["frame"] - t_up) if sharp else float("nan"),
                    "release_to_curves_ms": max(0.0, curves[0]["frame"] - t_up) if curves else float("nan"),
                    "renders": sum(t_down <= t <= t_up for t in rec["renders"])})
    return out


def page_time(rec, n_before, move_took, drags=None) -> dict:
    """Over the drags (those numbered ``drags``, default all): the gaps between mouse moves and
    between messages to the websocket worker as the page made them, the time Playwright's moves
    took, and the page's long tasks (ms)."""
    gaps = {"moves": [], "posts": []}
    long_ms = busy = span = 0.0
    n_long = renders = 0
    for d, (t_down, t_up) in enumerate(zip(rec["down"][n_before:], rec["up"][n_before:])):
        if drags is not None and d not in drags:
            continue
        renders += sum(t_down <= t <= t_up for t in rec["renders"])
        for k in gaps:
            ts = [t for t in rec[k] if t_down <= t <= t_up]
            gaps[k] += [b - a for a, b in zip(ts, ts[1:])]
        for start, dur in rec["long"]:
            if t_down <= start <= t_up:
                n_long += 1
                long_ms = max(long_ms, dur)
                busy += dur
        span += t_up - t_down
    med = lambda xs: statistics.median(xs) if xs else float("nan")  # noqa: E731
    return {"move_gap_ms_median": med(gaps["moves"]), "post_gap_ms_median": med(gaps["posts"]),
            "move_call_ms_median": 1e3 * med(move_took), "long_tasks": n_long, "long_task_ms_max": long_ms,
            "long_task_share": busy / span if span else float("nan"), "scene_renders": renders}


# an experiment (--settle MS): viser renders frames for 250 ms after each scene update (its
# RENDER_SETTLE_MS, client/src/App.tsx), about six software-GL frames a live step; this makes that
# window MS long by shifting the clock its requestRender reads while it sets the window's end
SETTLE_JS = """ms => {
  const m = window.__viserMutable, orig = m.requestRender, now = performance.now.bind(performance);
  m.requestRender = () => { performance.now = () => now() - (250 - ms); try { orig(); } finally { performance.now = now; } };
}"""
TRACE_CATEGORIES = ["devtools.timeline", "disabled-by-default-devtools.timeline", "v8.execute", "toplevel", "blink"]


def main_thread_time(raw: bytes, top: int = 12) -> list[tuple[str, float, int]]:
    """(event name, total ms, count) of the page's main thread (CrRendererMain) in a DevTools
    trace, the longest first: 'Commit' is the main thread waiting for the compositor to take a
    frame, 'FireAnimationFrame' the animation-frame callbacks (three.js issues its draw there)."""
    ev = json.loads(raw)
    ev = ev["traceEvents"] if isinstance(ev, dict) else ev
    main = {(e["pid"], e["tid"]) for e in ev if e.get("ph") == "M" and e.get("name") == "thread_name"
            and e.get("args", {}).get("name") == "CrRendererMain"}
    total, count = {}, {}
    for e in ev:
        if e.get("ph") == "X" and (e.get("pid"), e.get("tid")) in main and not e["name"].startswith("ThreadController"):
            total[e["name"]] = total.get(e["name"], 0.0) + e.get("dur", 0) / 1e3
            count[e["name"]] = count.get(e["name"], 0) + 1
    return sorted(((k, v, count[k]) for k, v in total.items()), key=lambda t: -t[1])[:top]


def median_of(xs):
    """(median of the finite values, how many, how many were NaN: a drag without that frame)."""
    ok = [x for x in xs if x == x]
    return (statistics.median(ok) if ok else float("nan")), len(ok), len(xs) - len(ok)


__all__ = ["RECORDER", "SETTLE_JS", "TRACE_CATEGORIES", "Errors", "analyse", "main_thread_time", "median_of", "page_time",
           "pct", "record_release_path", "record_requests", "record_steps", "release_to_ready"]
