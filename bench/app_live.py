"""Benchmark: live sections in a real browser.  Headless system Chromium (software WebGL) on the
explorer, the 40 x 40 reduced f16-sl alpha x beta section (Omega_V = 0, H 5 km, M 0.4), the
Live folder's x_cg slider (``--slider``; Mach hardly changes this section's classes) dragged
with the real mouse (down on the thumb, moves along the track, up), a few drags back and forth.
The page itself records, on its own clock:

- slider events: each value the slider's thumb takes (its aria-valuenow), with the time;
- frames: each status line 'live x_cg V: ...' or 'exact x_cg V: ...' the server sends after a
  step's scene update, with the time of the animation frame after it appeared (the scene
  messages arrive before it on the same websocket, so that frame shows the new markers); the
  exact section's boundary curves come after its markers ('exact x_cg V: ..., boundary curves
  drawn'), timed too.

It prints, per drag and over all: updates per second during the drag (live frames between
mouse down and up per second), the latency from the slider event that set a value to the
frame showing its section (median, p90), release (mouse up) -> the frame of the exact
section at the final value, and release -> the frame with its boundary curves; the server's
errors (none expected); the gaps between the slider messages as the server got them (a loaded
browser sends them less often than viser's 50 ms throttle allows); the time and the load
average at the start and the end.  A median over the drags leaves out those without the frame
(a drag whose exact section never came) and says how many.  Aims (issue 18): >= 10
updates/s, <= 150 ms release -> final frame.  The last line is JSON.

With ``--ways prev,now`` (the default) the drags take turns between the page's way of drawing
them now (``app/canvas.py`` LIVE_JS: one frame per drag step, at half the pixel ratio) and that
script turned off ('prev': viser's 250 ms of frames after each scene update), ``--drags`` each;
it prints both ways' figures and their ratios, and renders per live update.

    .venv/bin/python bench/app_live.py [--drags 4] [--steps 40] [--ways prev,now] [--trace] [--idle]
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import os
import statistics
import sys
import tempfile
import time

from aeset.app.serve import DEFAULT_SPEC
from aeset.app.studio import Studio

AIM_RATE, AIM_RELEASE = 10.0, 0.150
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
  rec.renders = [];
  const hookScene = () => { const sc = window.__viserMutable && window.__viserMutable.scene;
    if (!sc) { setTimeout(hookScene, 100); return; }
    const prev = sc.onBeforeRender;   // chained: the page's own hook (app/motion.py) keeps running
    sc.onBeforeRender = function () { rec.renders.push(performance.now()); if (typeof prev === "function") return prev.apply(this, arguments); }; };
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


def track(page, uuid):
    box = page.locator(f"[id='{uuid}']").bounding_box()
    return box["x"], box["y"] + box["height"] / 2, box["width"]


def drag(page, uuid, lo, hi, v0, v1, steps, pause) -> list:
    """Mouse down on the thumb at v0, ``steps`` moves to v1, mouse up; returns how long each
    move took to return (Playwright's move returns once the page has handled the event)."""
    x, y, w = track(page, uuid)
    px = lambda v: x + (v - lo) / (hi - lo) * w  # noqa: E731
    page.mouse.move(px(v0), y)
    page.mouse.down()
    took = []
    for i in range(1, steps + 1):
        t = time.perf_counter()
        page.mouse.move(px(v0 + (v1 - v0) * i / steps), y)
        took.append(time.perf_counter() - t)
        time.sleep(pause)
    page.mouse.up()
    return took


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
        out.append({"drag": d, "seconds": (t_up - t_down) / 1e3, "updates": len(during),
                    "updates_per_s": len(during) / max((t_up - t_down) / 1e3, 1e-9),
                    "latency_median_ms": statistics.median(lat) if lat else float("nan"),
                    "latency_p90_ms": pct(lat, 0.9), "final_value": final_value,
                    "release_to_final_ms": max(0.0, exact[0]["frame"] - t_up) if exact else float("nan"),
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


def _median(xs):
    """(median of the finite values, how many, how many were NaN: a drag without that frame)."""
    ok = [x for x in xs if x == x]
    return (statistics.median(ok) if ok else float("nan")), len(ok), len(xs) - len(ok)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--drags", type=int, default=4)
    ap.add_argument("--slider", default="x_cg", help="the Live slider dragged (x_cg, mach, altitude, fixed:omega_v)")
    ap.add_argument("--steps", type=int, default=40, help="mouse moves per drag")
    ap.add_argument("--pause", type=float, default=0.025, help="seconds between moves")
    ap.add_argument("--settle", type=float, default=None,
                    help="an experiment: viser's 250 ms of frames after each scene update made this many ms")
    ap.add_argument("--trace", action="store_true", help="a DevTools trace of the drags: the page's main thread's time")
    ap.add_argument("--idle", action="store_true", help="the server computes nothing for the slider (the page's own pace)")
    ap.add_argument("--ways", default="prev,now",
                    help="the page's way of drawing a drag, drags taking turns: 'now' the explorer's (app/canvas.py "
                         "LIVE_JS: one frame per step, at half the pixel ratio), 'prev' that script off (viser's "
                         "250 ms of frames after each scene update, the full pixel ratio)")
    args = ap.parse_args(argv)
    errors = Errors()
    logging.getLogger("aeset.app").addHandler(errors)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as cache, Studio(cache_dir=cache) as st:
        tab = st.open_tab()
        tab.wait_rendered(60)
        tab.show_spec(DEFAULT_SPEC, 120)
        tab.wait_rendered(60)
        s = tab.session
        page = tab.page
        page.evaluate(RECORDER)
        tab.set_folder("Live", True)  # collapsed by default
        time.sleep(1.0)  # the folder's opening animation
        stamps = record_requests(s.live_worker)
        step_ms = record_steps(s)
        path = record_release_path(s)
        h = s.live_panel.sliders[args.slider]
        uuid = h._impl.uuid
        page.locator(f"[id='{uuid}']").scroll_into_view_if_needed()
        page.evaluate("id => window.__watchThumb(id)", uuid)
        lo, hi = float(h.min), float(h.max)
        clicks_before = page.evaluate("() => window.__live.down.length")  # the folder's own click
        ends = [lo + f * (hi - lo) for f in (0.5, 0.8, 0.2, 0.7, 0.3, 0.9, 0.4, 0.75, 0.15, 0.6, 0.25, 0.85)]
        ways = [w for w in args.ways.split(",") if w in ("prev", "now")] or ["now"]
        if args.idle:  # the page's own pace: slider messages reach the worker, which computes nothing
            s.live_worker._step = lambda target, final: None
        took = []
        if args.settle is not None:
            page.evaluate(SETTLE_JS, args.settle)
        if args.trace:
            st.browser.start_tracing(page=page, categories=TRACE_CATEGORIES)
        way_of = []  # per drag: its way
        for d in range(args.drags * len(ways)):
            v0, v1 = ends[d % len(ends)], ends[(d + 1) % len(ends)]
            way_of.append(ways[d % len(ways)])
            page.evaluate("on => { if (window.__aesetLive) window.__aesetLive.enabled = on; }", way_of[-1] == "now")
            took += drag(page, uuid, lo, hi, v0, v1, args.steps, args.pause)
            s.live_wait(60)
            time.sleep(0.5)  # the last frames reach the page
        trace = main_thread_time(st.browser.stop_tracing()) if args.trace else []
        rec = page.evaluate("() => window.__live")
        if not rec["slider"]:
            print("no slider values recorded:", {k: len(v) for k, v in rec.items()}, "server steps", s.live_worker.steps,
                  "x_cg", s.live_values.get(args.slider), file=sys.stderr)
        rows = analyse(rec, clicks_before)
        for r, w in zip(rows, way_of):
            r["way"] = w
        pace = page_time(rec, clicks_before, took)
        pace_of = {w: page_time(rec, clicks_before, took, {d for d, x in enumerate(way_of) if x == w}) for w in ways}
        live_state = page.evaluate("() => window.__aesetLive ? Object.fromEntries(Object.entries(window.__aesetLive)"
                                   ".filter(([k, v]) => typeof v === 'number')) : null")
        session_error = s.message if s.error else ""
        steps, finals = s.live_worker.steps, s.live_worker.finals
        tab.close()
    gap_ms = sorted(1e3 * (b - a) for a, b in zip(stamps, stamps[1:]) if b - a < 1.0)  # within drags
    gaps = (statistics.median(gap_ms) if gap_ms else float("nan"), pct(gap_ms, 0.9))
    print(f"40 x 40 reduced f16-sl, {args.slider} slider {lo:g}..{hi:g}; {args.drags} drags of {args.steps} moves every "
          f"{args.pause * 1e3:.0f} ms; load average {load:.2f} on {os.cpu_count()} cores")
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; load average now "
          f"{'%.2f %.2f %.2f' % os.getloadavg()}")
    print("drag way  seconds  updates  updates/s  latency_med_ms  latency_p90_ms  final_value release->final_ms"
          "  release->curves_ms  renders")
    for r in rows:
        print(f"{r['drag']:4d} {r['way']:>4} {r['seconds']:8.2f} {r['updates']:8d} {r['updates_per_s']:10.1f} "
              f"{r['latency_median_ms']:15.0f} {r['latency_p90_ms']:15.0f} {r['final_value']:11.4g} "
              f"{r['release_to_final_ms']:18.0f} {r['release_to_curves_ms']:19.0f} {r['renders']:8d}")
    by_way = {}
    for w in ways:
        rs = [r for r in rows if r["way"] == w]
        if not rs:
            continue
        n_up = sum(r["updates"] for r in rs)
        by_way[w] = {"updates_per_s": n_up / sum(r["seconds"] for r in rs),
                     "release_to_final_ms": _median([r["release_to_final_ms"] for r in rs])[0],
                     "renders_per_update": sum(r["renders"] for r in rs) / max(n_up, 1),
                     "move_gap_ms": pace_of[w]["move_gap_ms_median"], "drags": len(rs)}
        b = by_way[w]
        print(f"way {w}: {b['drags']} drags, updates/s {b['updates_per_s']:.2f}, release -> final median "
              f"{b['release_to_final_ms']:.0f} ms, {b['renders_per_update']:.2f} renders per live update, mouse moves "
              f"{b['move_gap_ms']:.0f} ms apart")
    if "prev" in by_way and "now" in by_way:
        a, b = by_way["prev"], by_way["now"]
        print(f"now vs prev: updates/s x {b['updates_per_s'] / a['updates_per_s']:.2f}, release -> final / "
              f"{a['release_to_final_ms'] / b['release_to_final_ms']:.2f}, renders per update / "
              f"{a['renders_per_update'] / max(b['renders_per_update'], 1e-9):.2f}")
    for k, xs in step_ms.items():
        if xs:
            print(f"server {k} steps: {len(xs)}, wall ms median {statistics.median(x[0] for x in xs):.0f}, "
                  f"CPU ms median {statistics.median(x[1] for x in xs):.0f}" if k != "draw" else
                  f"server drawing a step (chain, scene, panel): {len(xs)}, wall ms median "
                  f"{statistics.median(x[0] for x in xs):.0f}, CPU ms median {statistics.median(x[1] for x in xs):.0f}")
    server_release = release_to_ready(path)
    srv = _median(server_release)
    print(f"server: {len(path['release'])} releases from the page, release -> exact section handed to the scene "
          f"median {srv[0]:.0f} ms ({srv[2]} without), each {[round(x) for x in server_release]}")
    if live_state:
        print("the page's live script:", live_state)
    mine = [r for r in rows if r["way"] == "now"] or rows  # the aims: the explorer's own way
    rate = sum(r["updates"] for r in mine) / sum(r["seconds"] for r in mine)
    rel, rel_curves, lat = (_median([r[k] for r in mine]) for k in
                            ("release_to_final_ms", "release_to_curves_ms", "latency_median_ms"))
    print(f"{'now' if mine is not rows else 'all'}: updates/s {rate:.1f} (aim >= {AIM_RATE:g}, ratio {rate / AIM_RATE:.2f}); release -> final frame median "
          f"{rel[0]:.0f} ms over {rel[1]} drags, {rel[2]} without one (aim <= {AIM_RELEASE * 1e3:.0f}, ratio "
          f"{rel[0] / 1e3 / AIM_RELEASE:.2f}); release -> curves median {rel_curves[0]:.0f} ms ({rel_curves[2]} without); "
          f"slider -> frame median {lat[0]:.0f} ms; server steps {steps}, exact {finals}; "
          f"gaps between slider messages at the server median {gaps[0]:.0f} ms, p90 {gaps[1]:.0f} ms; "
          f"server errors {len(errors.records) + bool(session_error)}")
    print(f"the page: mouse moves {pace['move_gap_ms_median']:.0f} ms apart (median), each of Playwright's moves "
          f"returned after {pace['move_call_ms_median']:.0f} ms; messages to the websocket worker "
          f"{pace['post_gap_ms_median']:.0f} ms apart; {pace['long_tasks']} long tasks (longest "
          f"{pace['long_task_ms_max']:.0f} ms), {100 * pace['long_task_share']:.0f} % of the drags' time; "
          f"{pace['scene_renders']} renders of the scene during the drags")
    if trace:
        print("the page's main thread (DevTools trace over the drags and their ends; ms, count):")
        for name, ms, n in trace:
            print(f"  {ms:8.0f} {n:6d}  {name}")
    for e in errors.records[:5]:
        print("server error:", e.splitlines()[0], "...", " / ".join(ln.strip() for ln in e.splitlines()[-4:]))
    if session_error:
        print("session error:", session_error)
    print(json.dumps({"drags": rows, "updates_per_s": round(rate, 2), "release_to_final_ms_median": round(rel[0], 1),
                      "drags_without_final": rel[2], "release_to_curves_ms_median": round(rel_curves[0], 1),
                      "message_gap_ms_median": round(gaps[0], 1),
                      "server_release_to_ready_ms_median": round(srv[0], 1), "server_releases": len(path["release"]), "message_gap_ms_p90": round(gaps[1], 1),
                      "server_errors": len(errors.records) + bool(session_error), "live_steps": steps, "exact_steps": finals,
                      "page": {k: round(v, 3) for k, v in pace.items()}, "idle": args.idle, "settle_ms": args.settle,
                      "ways": {w: {k: round(v, 3) for k, v in b.items()} for w, b in by_way.items()},
                      "main_thread_ms": {k: round(v, 1) for k, v, _ in trace}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
