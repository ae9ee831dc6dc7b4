"""Benchmark: live sections in a real browser.  Headless system Chromium (software WebGL) on the
explorer, the 40 x 40 reduced f16-sl alpha x beta section (Omega_V = 0, H 5 km, M 0.4), the
Live folder's x_cg slider (``--slider``; Mach hardly changes this section's classes) dragged
with the real mouse (down on the thumb, moves along the track, up), a few drags back and forth.
The page itself records, on its own clock (``live_page.RECORDER``):

- slider events: each value the slider's thumb takes (its aria-valuenow), with the time;
- frames: each status line 'live x_cg V: ...' or 'exact x_cg V: ...' the server sends after a
  step's scene update, with the time of the animation frame after it appeared (the scene
  messages arrive before it on the same websocket, so that frame shows the new markers); the
  exact section's boundary curves come after its markers ('exact x_cg V: ..., boundary curves
  drawn'), timed too; each render of the scene, and which were at the full pixel ratio.

It prints, per drag and over all: updates per second during the drag (live frames between
mouse down and up per second), the latency from the slider event that set a value to the
frame showing its section (median, p90), release (mouse up) -> the frame of the exact
section at the final value, -> the first frame at the full pixel ratio after it (sharp), ->
the frame with its boundary curves, and the page's part of release -> final (that less the
server's time from the page's release message to the exact section handed to the scene, the
wire's share included); the server's errors (none expected); the gaps between the
slider messages as the server got them (a loaded browser sends them less often than viser's
50 ms throttle allows); the time and the load average at the start and the end.  A median
over the drags leaves out those without the frame (a drag whose exact section never came) and
says how many.  Aims (issue 18): >= 10 updates/s, <= 150 ms release -> final frame.  The last
line is JSON.

The mouse (``--paces``):

- 'ack' (the old way): ``--steps`` moves, each after the page has handled the one before
  (Playwright's move returns then) and a ``--pause``; a busy page makes the drag longer and its
  moves fewer per second;
- 'clock': the mouse goes to and fro over the same stretch of the track for ``--seconds`` at
  ``--speed`` slider steps a second of wall time, as a hand would, its position read off the
  clock at each move; a move goes at once when the page has handled the one before and every
  ``TICK`` s (a 60 Hz mouse) otherwise.
  The moves the page could not take while busy are left out, as Chromium coalesces a real
  mouse's moves.

The slider takes one value per step (x_cg: 0.005), so a drag offers at most as many sections
as the steps it crosses: 'values/s' (the thumb's values per second, each change counted) caps
'updates/s'.
The default speed, 20 steps a second, is what viser's 50 ms throttle can send.

Both are real input events (CDP's Input.dispatchMouseEvent, through Playwright).  With
``--ways prev,now`` (the default) the drags take turns between the page's way of drawing them
now (``app/canvas.py`` LIVE_JS: one frame per drag step, at half the pixel ratio, the exact
step at the end too, then in full) and that script turned off ('prev': viser's 250 ms of
frames after each scene update), ``--drags`` each per pace ('last': the script with the drag's
first step and its end drawn as any scene update, as in session 7); it prints each way's and
pace's figures, the ratios, and renders per live update.

    .venv/bin/python bench/app_live.py [--drags 4] [--ways prev,now] [--paces ack,clock] [--trace] [--idle]
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import tempfile
import time

from live_page import (RECORDER, SETTLE_JS, TRACE_CATEGORIES, Errors, analyse, main_thread_time, median_of, page_time,
                       pct, record_release_path, record_requests, record_steps, release_to_ready)

from aeset.app.serve import DEFAULT_SPEC
from aeset.app.studio import Studio

AIM_RATE, AIM_RELEASE = 10.0, 0.150
TICK = 1 / 60  # s: the clock pace's mouse reports its position at most this often


def track(page, uuid):
    box = page.locator(f"[id='{uuid}']").bounding_box()
    return box["x"], box["y"] + box["height"] / 2, box["width"]


def drag(page, uuid, lo, hi, v0, v1, steps, pause, pace="ack", seconds=4.0, crossing=1.0) -> list:
    """Mouse down on the thumb at v0, moves, mouse up; returns how long each move took to return
    (Playwright's move returns once the page has handled the event).  ``pace`` 'ack': ``steps``
    moves to v1, each followed by ``pause`` s; 'clock': for ``seconds``, the position at each move
    is where a hand going to and fro between v0 and v1, ``crossing`` s each way, is then, the next
    move at once or at the next ``TICK``."""
    x, y, w = track(page, uuid)
    px = lambda v: x + (v - lo) / (hi - lo) * w  # noqa: E731
    page.mouse.move(px(v0), y)
    page.mouse.down()
    took = []
    if pace == "ack":
        for i in range(1, steps + 1):
            t = time.perf_counter()
            page.mouse.move(px(v0 + (v1 - v0) * i / steps), y)
            took.append(time.perf_counter() - t)
            time.sleep(pause)
    else:
        t0 = time.perf_counter()
        while True:
            t = time.perf_counter()
            phase = (min(t - t0, seconds) / crossing) % 2.0
            page.mouse.move(px(v0 + (v1 - v0) * (phase if phase <= 1.0 else 2.0 - phase)), y)
            took.append(time.perf_counter() - t)
            if t - t0 >= seconds:
                break
            time.sleep(max(0.0, t + TICK - time.perf_counter()))
    page.mouse.up()
    return took


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--drags", type=int, default=4, help="drags per way and pace")
    ap.add_argument("--slider", default="x_cg", help="the Live slider dragged (x_cg, mach, altitude, fixed:omega_v)")
    ap.add_argument("--steps", type=int, default=40, help="the ack pace: mouse moves per drag")
    ap.add_argument("--pause", type=float, default=0.025, help="the ack pace: seconds between moves")
    ap.add_argument("--speed", type=float, default=20.0, help="the clock pace: slider steps a second")
    ap.add_argument("--seconds", type=float, default=4.0, help="the clock pace: seconds a drag takes")
    ap.add_argument("--paces", default="ack", help="the mouse's pace, drags taking turns: 'ack' (each move once the page "
                    "handled the last, then --pause), 'clock' (the position off the wall clock, --speed)")
    ap.add_argument("--settle", type=float, default=None,
                    help="an experiment: viser's 250 ms of frames after each scene update made this many ms")
    ap.add_argument("--trace", action="store_true", help="a DevTools trace of the drags: the page's main thread's time")
    ap.add_argument("--idle", action="store_true", help="the server computes nothing for the slider (the page's own pace)")
    ap.add_argument("--ways", default="prev,now",
                    help="the page's way of drawing a drag, drags taking turns: 'now' the explorer's (app/canvas.py "
                         "LIVE_JS: one frame per step, at half the pixel ratio, the drag's end too, in full later), 'last' "
                         "its first step and end drawn as any scene update (session 7's), 'prev' that script off "
                         "(viser's 250 ms of frames after each scene update, the full pixel ratio)")
    args = ap.parse_args(argv)
    ways = [w for w in args.ways.split(",") if w in ("prev", "last", "now")] or ["now"]
    paces = [p for p in args.paces.split(",") if p in ("ack", "clock")] or ["ack"]
    groups = [(w, p) for p in paces for w in ways]  # the drags take turns between these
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
        if args.idle:  # the page's own pace: slider messages reach the worker, which computes nothing
            s.live_worker._step = lambda target, final: None
        took = []  # per drag: how long each of its moves took to return
        if args.settle is not None:
            page.evaluate(SETTLE_JS, args.settle)
        if args.trace:
            st.browser.start_tracing(page=page, categories=TRACE_CATEGORIES)
        group_of = []  # per drag: its (way, pace)
        for d in range(args.drags * len(groups)):
            v0, v1 = ends[d % len(ends)], ends[(d + 1) % len(ends)]
            group_of.append(groups[d % len(groups)])
            way, pace = group_of[-1]
            page.evaluate("([on, low]) => { const st = window.__aesetLive; if (st) { st.enabled = on; st.ends_low = low; } }",
                          [way != "prev", way == "now"])
            crossing = abs(v1 - v0) / float(h.step) / args.speed  # seconds from v0 to v1
            took.append(drag(page, uuid, lo, hi, v0, v1, args.steps, args.pause, pace, args.seconds, crossing))
            s.live_wait(60)
            time.sleep(0.5)  # the last frames reach the page
        trace = main_thread_time(st.browser.stop_tracing()) if args.trace else []
        rec = page.evaluate("() => window.__live")
        if not rec["slider"]:
            print("no slider values recorded:", {k: len(v) for k, v in rec.items()}, "server steps", s.live_worker.steps,
                  "x_cg", s.live_values.get(args.slider), file=sys.stderr)
        rows = analyse(rec, clicks_before)
        server_release = release_to_ready(path)  # one release a drag, in turn (else not matched)
        for d, (r, (w, p)) in enumerate(zip(rows, group_of)):
            r["way"], r["pace"] = w, p
            srv_ms = server_release[d] if len(server_release) == len(rows) else float("nan")
            r["page_release_ms"] = r["release_to_final_ms"] - srv_ms  # the page's and the wire's part
        pace_all = page_time(rec, clicks_before, [t for ts in took for t in ts])
        pace_of = {g: page_time(rec, clicks_before, [t for ts, x in zip(took, group_of) if x == g for t in ts],
                                {d for d, x in enumerate(group_of) if x == g}) for g in groups}
        live_state = page.evaluate("() => window.__aesetLive ? Object.fromEntries(Object.entries(window.__aesetLive)"
                                   ".filter(([k, v]) => typeof v === 'number')) : null")
        session_error = s.message if s.error else ""
        steps, finals = s.live_worker.steps, s.live_worker.finals
        tab.close()
    gap_ms = sorted(1e3 * (b - a) for a, b in zip(stamps, stamps[1:]) if b - a < 1.0)  # within drags
    gaps = (statistics.median(gap_ms) if gap_ms else float("nan"), pct(gap_ms, 0.9))
    print(f"40 x 40 reduced f16-sl, {args.slider} slider {lo:g}..{hi:g}; {args.drags} drags per way and pace "
          f"(ack: {args.steps} moves, {args.pause * 1e3:.0f} ms pauses; clock: {args.speed:g} steps/s for {args.seconds:g} s); load average "
          f"{load:.2f} on {os.cpu_count()} cores")
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; load average now "
          f"{'%.2f %.2f %.2f' % os.getloadavg()}")
    print("drag way  pace seconds values/s updates updates/s latency_med_ms latency_p90_ms final_value release->final_ms"
          " release->sharp_ms release->curves_ms renders")
    for r in rows:
        print(f"{r['drag']:4d} {r['way']:>4} {r['pace']:>5} {r['seconds']:7.2f} {r['values_per_s']:8.1f} {r['updates']:7d} {r['updates_per_s']:9.1f} "
              f"{r['latency_median_ms']:14.0f} {r['latency_p90_ms']:14.0f} {r['final_value']:11.4g} "
              f"{r['release_to_final_ms']:17.0f} {r['release_to_sharp_ms']:17.0f} {r['release_to_curves_ms']:18.0f} "
              f"{r['renders']:7d}")
    by = {}
    for g in groups:
        rs = [r for r in rows if (r["way"], r["pace"]) == g]
        if not rs:
            continue
        n_up = sum(r["updates"] for r in rs)
        span = sum(r["seconds"] for r in rs)
        by[g] = {"updates_per_s": n_up / span, "values_per_s": sum(r["values"] for r in rs) / span,
                 "release_to_final_ms": median_of([r["release_to_final_ms"] for r in rs])[0],
                 "release_to_sharp_ms": median_of([r["release_to_sharp_ms"] for r in rs])[0],
                 "page_release_ms": median_of([r["page_release_ms"] for r in rs])[0],
                 "renders_per_update": sum(r["renders"] for r in rs) / max(n_up, 1),
                 "move_gap_ms": pace_of[g]["move_gap_ms_median"], "move_call_ms": pace_of[g]["move_call_ms_median"],
                 "drags": len(rs)}
        b = by[g]
        print(f"way {g[0]}, pace {g[1]}: {b['drags']} drags, updates/s {b['updates_per_s']:.2f} of {b['values_per_s']:.1f} values/s, release -> final median "
              f"{b['release_to_final_ms']:.0f} ms (the page's part {b['page_release_ms']:.0f}), -> sharp "
              f"{b['release_to_sharp_ms']:.0f} ms, "
              f"{b['renders_per_update']:.2f} renders per live update, mouse moves {b['move_gap_ms']:.0f} ms apart, "
              f"each returned after {b['move_call_ms']:.0f} ms")
    for p, base in ((p, base) for p in paces for base in ("prev", "last")):
        if (base, p) in by and ("now", p) in by:
            a, b = by[(base, p)], by[("now", p)]
            print(f"pace {p}, now vs {base}: updates/s x {b['updates_per_s'] / a['updates_per_s']:.2f}, release -> final / "
                  f"{a['release_to_final_ms'] / b['release_to_final_ms']:.2f} (the page's part / "
                  f"{a['page_release_ms'] / b['page_release_ms']:.2f}), renders per update / "
                  f"{a['renders_per_update'] / max(b['renders_per_update'], 1e-9):.2f}")
    for k, xs in step_ms.items():
        if xs:
            print(f"server {k} steps: {len(xs)}, wall ms median {statistics.median(x[0] for x in xs):.0f}, "
                  f"CPU ms median {statistics.median(x[1] for x in xs):.0f}" if k != "draw" else
                  f"server drawing a step (chain, scene, panel): {len(xs)}, wall ms median "
                  f"{statistics.median(x[0] for x in xs):.0f}, CPU ms median {statistics.median(x[1] for x in xs):.0f}")
    srv = median_of(server_release)
    print(f"server: {len(path['release'])} releases from the page, release -> exact section handed to the scene "
          f"median {srv[0]:.0f} ms ({srv[2]} without), each {[round(x) if x == x else None for x in server_release]}")
    if live_state:
        print("the page's live script:", live_state)
    mine = [r for r in rows if r["way"] == "now"] or rows  # the aims: the explorer's own way
    rate = sum(r["updates"] for r in mine) / sum(r["seconds"] for r in mine)
    rel, rel_sharp, rel_curves, lat = (median_of([r[k] for r in mine]) for k in
                                       ("release_to_final_ms", "release_to_sharp_ms", "release_to_curves_ms",
                                        "latency_median_ms"))
    print(f"{'now' if mine is not rows else 'all'} ({', '.join(paces)}): updates/s {rate:.1f} (aim >= {AIM_RATE:g}, ratio "
          f"{rate / AIM_RATE:.2f}); release -> final frame median {rel[0]:.0f} ms over {rel[1]} drags, {rel[2]} without "
          f"one (aim <= {AIM_RELEASE * 1e3:.0f}, ratio {rel[0] / 1e3 / AIM_RELEASE:.2f}); -> sharp {rel_sharp[0]:.0f} ms; "
          f"-> curves median {rel_curves[0]:.0f} ms ({rel_curves[2]} without); "
          f"slider -> frame median {lat[0]:.0f} ms; server steps {steps}, exact {finals}; "
          f"gaps between slider messages at the server median {gaps[0]:.0f} ms, p90 {gaps[1]:.0f} ms; "
          f"server errors {len(errors.records) + bool(session_error)}")
    print(f"the page: mouse moves {pace_all['move_gap_ms_median']:.0f} ms apart (median), each of Playwright's moves "
          f"returned after {pace_all['move_call_ms_median']:.0f} ms; messages to the websocket worker "
          f"{pace_all['post_gap_ms_median']:.0f} ms apart; {pace_all['long_tasks']} long tasks (longest "
          f"{pace_all['long_task_ms_max']:.0f} ms), {100 * pace_all['long_task_share']:.0f} % of the drags' time; "
          f"{pace_all['scene_renders']} renders of the scene during the drags")
    if trace:
        print("the page's main thread (DevTools trace over the drags and their ends; ms, count):")
        for name, ms, n in trace:
            print(f"  {ms:8.0f} {n:6d}  {name}")
    for e in errors.records[:5]:
        print("server error:", e.splitlines()[0], "...", " / ".join(ln.strip() for ln in e.splitlines()[-4:]))
    if session_error:
        print("session error:", session_error)
    print(json.dumps({"drags": rows, "updates_per_s": round(rate, 2), "release_to_final_ms_median": round(rel[0], 1),
                      "release_to_sharp_ms_median": round(rel_sharp[0], 1), "drags_without_final": rel[2],
                      "release_to_curves_ms_median": round(rel_curves[0], 1), "message_gap_ms_median": round(gaps[0], 1),
                      "message_gap_ms_p90": round(gaps[1], 1), "server_release_to_ready_ms_median": round(srv[0], 1),
                      "server_releases": len(path["release"]), "server_errors": len(errors.records) + bool(session_error),
                      "live_steps": steps, "exact_steps": finals, "page": {k: round(v, 3) for k, v in pace_all.items()},
                      "idle": args.idle, "settle_ms": args.settle,
                      "groups": {f"{w},{p}": {k: round(v, 3) for k, v in b.items()} for (w, p), b in by.items()},
                      "main_thread_ms": {k: round(v, 1) for k, v, _ in trace}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
