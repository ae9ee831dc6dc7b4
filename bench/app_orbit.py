"""How large a section or stack still orbits smoothly in headless Chromium (software WebGL).

    python bench/app_orbit.py [--sizes 40,70,100] [--stack 40x40x12] [--seconds 3] [--fps 15] [--rounds 1]

One explorer and one headless system Chromium tab (``aeset.app.studio.Studio``).  For each grid
(an f16-sl reduced alpha x beta section of N x N points, or a stack of them over omega_v;
computed once, cached) the scene is drawn two ways in the same browser, one after the other (both with the unattainable
dots, the tick labels and the title):

- 'before': the scene as the explorer drew it before this renderer (drawn here by
  ``draw_before``): glyph meshes on every layer, the layers other than the highlighted one
  translucent (opacity 0.25), lines 'world'-thick, the stack's surfaces unsimplified and in one
  colour;
- 'last': the explorer's view as it was before the glyphs' levels of detail (drawn here by
  ``draw_last``): the view below with every marker mesh given the glyphs of then (a polygon
  fanned from its centre: a disc 12 triangles, a ring 24, on any grid), a stack's faint dots
  their size of then and the curves through every vertex;
- 'prev': the explorer's view as it was before its meshes took the toon material, the
  background quad was hidden and a dense grid's discs, diamonds and squares became sprites
  (drawn here by ``draw_prev``: the view below, its meshes given the standard material, those
  sprites drawn as coarse meshes, viser's background-image quad drawn);
- 'now': the explorer's own view (``app/view.py``): opaque glyph meshes on the highlighted
  layer (convex glyphs fanned from a corner; coarse meshes on a dense grid, ``scene.Layout.detail``),
  one point cloud of washed dots per other layer, lines in screen pixels, the curves and the
  surfaces simplified and the attainability surface coloured by its limiting variable; the
  meshes in the toon material, on a dense grid the discs, diamonds and squares point sprites
  (``style.SPRITES``), and viser's unused background-image quad not drawn (``app/canvas.py``);
  while the camera moves, each layer's marks as one image at half the pixel ratio
  (``app/motion.py``: a level of detail; the frame at rest is the full scene).

The ways other than 'now' draw the background quad (as the explorer did then) and give
meshes the standard material.

Each is measured three times: ``render ms``, the median time of one synchronous render of the whole
scene at rest in the page (three.js ``render`` + a 1-pixel read-back, the camera turned a little
between renders: the drawing cost itself, least disturbed by other load), ``mv ms`` and
``mv cpu``, the same for frames of a moving camera (for 'now' the motion images; the older
ways have none and draw the same frame), and ``fps``, the frames drawn per second (the renderer's render calls; the page draws on demand) while a real
mouse drag orbits the camera for a few seconds.  ``cpu ms`` is the CPU time the browser's
processes (all threads: the page and the software rasterizer) spent per synchronous render:
on a loaded machine wall times stretch with the other work, CPU time much less, so the
ratio of CPU ms between ways measured in one run is the figure to trust there.
Prints a table, the ratios per grid, and the grids at or above the smooth threshold
(default 15 fps) per way.  With ``--rounds N`` the ways take turns N times on each grid (the
load changes less between neighbours than between runs); the ratios are then given per round
and as their median, and the threshold is judged on each way's median fps.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def spec_for(n: int, layers: int = 0):
    from aeset.engine.compute import AxisSpec, SectionSpec
    from aeset.engine.units import DEG

    axes = (AxisSpec("alpha", -10 * DEG, 45 * DEG, n), AxisSpec("beta", -20 * DEG, 20 * DEG, n))
    if layers:
        axes += (AxisSpec("omega_v", -150 * DEG, 150 * DEG, layers),)
    return SectionSpec(aircraft="f16-sl", system="reduced", constraints=("alpha", "beta", "omega_v"), axes=axes,
                       fixed=() if layers else (("omega_v", 0.0),), altitude=5000.0, mach=0.4)


# frames that drew the scene: the page renders on demand (react-three-fiber frameloop="demand"),
# so an animation frame without a camera change draws nothing; the renderer's render() calls are
# counted instead (the renderer is caught by RENDER_SETUP)
COUNT_FRAMES = """() => { window.__aeFrames = []; const r = window.__aeRenderer;
    window.__aeRender = r.render; r.render = function (s, c) { window.__aeFrames.push(performance.now());
        return window.__aeRender.call(r, s, c); }; }"""
STOP_FRAMES = """() => { const r = window.__aeRenderer; r.render = window.__aeRender; return window.__aeFrames; }"""


def orbit(tab, seconds: float) -> dict:
    """Drag the mouse across the canvas for ``seconds`` (orbit), counting the frames drawn."""
    page = tab.page
    page.evaluate(RENDER_SETUP)
    box = tab.scene_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    cam0 = np.array(tab.session.client.camera.position, dtype=float)
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.evaluate(COUNT_FRAMES)
    t0 = time.perf_counter()
    k = 0
    while (el := time.perf_counter() - t0) < seconds:  # one sweep left to right: the azimuth turns
        k += 1
        page.mouse.move(cx - 200 + 400 * el / seconds, cy + 30 * np.sin(2 * np.pi * el / seconds))
        time.sleep(0.008)
    frames = np.asarray(page.evaluate(STOP_FRAMES), dtype=float)
    page.mouse.up()
    time.sleep(0.3)
    cam1 = np.array(tab.session.client.camera.position, dtype=float)
    dt = np.diff(frames) if frames.size > 1 else np.array([np.nan])
    span = (frames[-1] - frames[0]) / 1000 if frames.size > 1 else float("nan")
    return {"fps": (frames.size - 1) / span if span > 0 else 0.0, "median_ms": float(np.median(dt)),
            "p95_ms": float(np.percentile(dt, 95)), "moves": k, "camera_moved": float(np.linalg.norm(cam1 - cam0))}


# the renderer caught in the scene's onBeforeRender, chained to the page's own hook there
# (the explorer's motion script, app/motion.py)
RENDER_SETUP = """() => { const m = window.__viserMutable; return new Promise((res) => {
    const prev = m.scene.onBeforeRender;
    if (!prev.__aeCatch) { const f = function (r) { window.__aeRenderer = r; return prev.apply(this, arguments); };
        f.__aeCatch = true; m.scene.onBeforeRender = f; }
    m.requestRender(); setTimeout(() => res(!!window.__aeRenderer), 400); }); }"""
# n synchronous renders, the camera turned a little each time: with the motion script on
# ('moving'), each is a frame of a moving camera; off, each is drawn as a frame at rest
RENDER_TIME = """([n, moving]) => { const m = window.__viserMutable, r = window.__aeRenderer, cam = m.camera;
    const mo = window.__aesetMotion, was = mo ? mo.enabled : null; if (mo) mo.enabled = moving;
    const gl = r.getContext(), px = new Uint8Array(4), p0 = cam.position.clone(), q0 = cam.quaternion.clone();
    const ts = [];
    for (let i = 0; i < n; i++) {
        cam.position.copy(p0); cam.quaternion.copy(q0); cam.rotateY(0.004 * i); cam.updateMatrixWorld();
        const t0 = performance.now(); r.render(m.scene, cam);
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); ts.push(performance.now() - t0); }
    cam.position.copy(p0); cam.quaternion.copy(q0); cam.updateMatrixWorld(); if (mo) mo.enabled = was; m.requestRender();
    ts.sort((a, b) => a - b);
    return {ms: ts[Math.floor(n / 2)], triangles: r.info.render.triangles, calls: r.info.render.calls}; }"""


# every motion image node of the page has its texture (app/motion.py)
MOTION_READY = """(n) => { const m = window.__viserMutable; let k = 0;
    for (const name in m.nodeRefFromName) if (name.startsWith("/aeset/motion/L") && m.nodeRefFromName[name]) {
        let ok = false; m.nodeRefFromName[name].traverse((c) => { if (c.material && c.material.map) ok = true; }); k += ok; }
    return k >= n; }"""


def browser_cpu() -> float:
    """CPU seconds (user + system, every thread) used so far by the browser processes started
    under this one (Linux /proc; nan elsewhere)."""
    tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
    kids: dict[int, list] = {}
    try:
        names = os.listdir("/proc")
    except OSError:
        return float("nan")
    for p in names:
        if not p.isdigit():
            continue
        try:
            with open(f"/proc/{p}/stat") as f:
                st = f.read()
        except OSError:
            continue
        comm, rest = st[st.index("(") + 1:st.rindex(")")], st[st.rindex(")") + 2:].split()
        kids.setdefault(int(rest[1]), []).append((int(p), comm, rest))
    total, todo = 0.0, [os.getpid()]
    while todo:
        for pid, comm, rest in kids.get(todo.pop(), []):
            todo.append(pid)
            if "chrom" in comm or "headless" in comm:
                total += (int(rest[11]) + int(rest[12])) / tick
    return total


def render_cost(tab, n: int = 15) -> dict:
    """Median ms of one synchronous render of the page's scene at rest, and the browser's CPU ms
    per render (see the module docstring); ``moving_ms``: the same for a frame of a moving camera
    (the explorer's motion images, ``app/motion.py``; the older ways have none: the same frame)."""
    if not tab.page.evaluate(RENDER_SETUP):
        return {"ms": float("nan"), "cpu_ms": float("nan"), "moving_ms": float("nan"), "moving_cpu_ms": float("nan"),
                "triangles": 0, "moving_triangles": 0, "calls": 0}
    c0 = browser_cpu()
    r = tab.page.evaluate(RENDER_TIME, [n, False])
    r = r | {"cpu_ms": (browser_cpu() - c0) / n * 1000}
    c0 = browser_cpu()
    mv = tab.page.evaluate(RENDER_TIME, [n, True])
    return r | {"moving_ms": mv["ms"], "moving_cpu_ms": (browser_cpu() - c0) / n * 1000, "moving_triangles": mv["triangles"]}


# the glyphs as the explorer drew them before their levels of detail: convex shapes fanned
# from a centre vertex (n triangles for an n-gon); the ring, cross and asterisk as now
LAST_POLYGONS = {"disc": (12, 1.0, 0.0), "diamond": (4, 1.0, 0.0), "triangle": (3, 1.0, np.pi / 2),
                 "square": (4, 0.99, np.pi / 4)}
LAST_FAINT_DOT = 1.2  # a stack's faint dots, in marker radii, then


def last_glyph(glyph: str):
    from aeset.app.style import marker_mesh

    if glyph not in LAST_POLYGONS:
        return marker_mesh(glyph, "fine")
    n, r, phase = LAST_POLYGONS[glyph]
    ang = phase + 2 * np.pi * np.arange(n) / n
    v = np.concatenate([[[0.0, 0.0, 0.0]], np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)], 1)])
    f = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)])
    return v.astype(np.float32), f.astype(np.uint32)


def raw_curve_segments(sec, lay) -> list:
    """The section's boundary curves as the older renderers drew them: every vertex (no
    ``surfaces.simplify``)."""
    from aeset.app.surfaces import fractional_index

    if len(sec.shape) != 2:
        return []
    dx, dy = lay.spacing
    out: dict[str, list] = {}
    for c in sec.curves:
        p = np.stack([fractional_index(sec.axes[0].values, c.points[:, 0]) * dx,
                      fractional_index(sec.axes[1].values, c.points[:, 1]) * dy, np.full(len(c.points), 0.04)], axis=1)
        p = np.r_[p, p[:1]] if c.closed else p
        if len(p) > 1:
            out.setdefault(c.kind, []).append(np.stack([p[:-1], p[1:]], axis=1))
    return [(k, np.concatenate(v).astype(np.float32)) for k, v in out.items()]


# viser's background-image quad: drawn (the ways before 'now') or hidden as the explorer does
BACKGROUND_JS = """(shown) => { const m = window.__viserMutable, mat = m.backgroundMaterial;
    if (shown) { Object.defineProperty(mat, 'visible', {value: true, writable: true, configurable: true});
                 delete mat.__aesetHidden; }
    else { delete mat.__aesetHidden; (new Function(window.__aeHideJs))(); }
    m.requestRender(); }"""


def background(tab, shown: bool) -> None:
    from aeset.app.canvas import HIDE_BACKGROUND_JS

    tab.page.evaluate("(js) => { window.__aeHideJs = js; }", HIDE_BACKGROUND_JS)
    tab.page.evaluate(BACKGROUND_JS, shown)


def standard_material(session, sec) -> None:
    """The view's marker and surface meshes in three.js's standard material (as before the toon),
    a dense grid's sprite classes (``style.SPRITES``) as the coarse meshes they were before."""
    from aeset.app import live_scene, scene
    from aeset.app.style import scene_mesh_color

    view = session.view
    r = view.layout.marker_radius
    with session.client.atomic():
        for k, d in enumerate(view.layers):
            sets = {f"/aeset/L{k}/{m.key}": m for m in scene.class_markers(sec, view.layout, k)}
            for i, h in enumerate(d["classes"]):
                if hasattr(h, "point_shape"):
                    name, visible, m = h.name, h.visible, sets[h.name]
                    h.remove()
                    verts, faces = live_scene.merged_geometry(m, r)
                    h = d["classes"][i] = session.client.scene.add_mesh_simple(
                        name, verts, faces, color=scene_mesh_color(m.color), side="double", flat_shading=True,
                        cast_shadow=False, receive_shadow=False, visible=visible)
                h.material = "standard"
        for h in view.boundaries:
            if hasattr(h, "material"):
                h.material = "standard"


def draw_prev(session, sec, title: str) -> list:
    """The scene of ``sec`` as the explorer drew it before the toon material (the background
    quad is drawn by the caller) and the motion images."""
    from aeset.app import motion

    session.show(sec, title)
    motion.clear(session.view)
    standard_material(session, sec)
    return []


def draw_last(session, sec, title: str) -> list:
    """The scene of ``sec`` as the explorer drew it before the glyphs' levels of detail (see the
    module docstring): the session's own view, its marker meshes and faint dots changed in place."""
    from aeset.app import motion, scene
    from aeset.app.style import CURVE_STYLE

    session.show(sec, title)
    motion.clear(session.view)
    standard_material(session, sec)
    view = session.view
    lay = view.layout
    r = lay.marker_radius
    with session.client.atomic():
        for k, d in enumerate(view.layers):
            handles = {h.name: h for h in d["classes"]}
            for m in scene.class_markers(sec, lay, k):
                v, f = last_glyph(m.glyph)
                n = len(m.positions)
                h = handles[f"/aeset/L{k}/{m.key}"]
                h.vertices = (m.positions[:, None, :] + r * v[None, :, :]).reshape(-1, 3).astype(np.float32)
                h.faces = (f[None, :, :] + (np.arange(n, dtype=np.uint32) * len(v))[:, None, None]).reshape(-1, 3)
            if d.get("faint") is not None:
                d["faint"].point_size = LAST_FAINT_DOT * r
        for kind, segs in raw_curve_segments(sec, lay):  # the view's curve handles replaced
            k = [h.name for h in view.boundaries].index(f"/aeset/curves/{kind}")
            h = view.boundaries[k]
            name, visible = h.name, h.visible
            h.remove()  # first: a node removed by name after its successor would take that one
            color, width, _ = CURVE_STYLE[kind]
            view.boundaries[k] = session.client.scene.add_line_segments(
                name, segs, color, thickness=width, thickness_units="screen", visible=visible)
    return []


def draw_before(session, sec, title: str) -> list:
    """The scene of ``sec`` as the explorer drew it before (see the module docstring): the
    session's view is emptied and these nodes drawn in its place; returns their handles."""
    from aeset.app import scene
    from aeset.app.style import CURVE_STYLE, FRAME_COLOR, UNATTAINABLE, marker_mesh, scene_mesh_color
    from aeset.app.view import ViewOptions

    view, sc = session.view, session.client.scene
    session.view.show(None, ViewOptions())
    lay = scene.layout_for(sec)
    r = lay.marker_radius
    out = []
    with session.client.atomic():
        for k in range(lay.layers):
            for m in scene.class_markers(sec, lay, k):
                v, f = marker_mesh(m.glyph)
                n = len(m.positions)
                verts = (m.positions[:, None, :] + r * v[None, :, :]).reshape(-1, 3).astype(np.float32)
                faces = (f[None, :, :] + (np.arange(n, dtype=np.uint32) * len(v))[:, None, None]).reshape(-1, 3)
                out.append(sc.add_mesh_simple(f"/before/L{k}/{m.key}", verts, faces.astype(np.uint32),
                                              color=scene_mesh_color(m.color), opacity=0.25 if k else None,
                                              side="double", flat_shading=True, cast_shadow=False,
                                              receive_shadow=False))
            pts = scene.unattainable_points(sec, lay, k)
            if len(pts):
                out.append(sc.add_point_cloud(f"/before/L{k}/unattainable", pts.astype(np.float32), UNATTAINABLE.color,
                                              point_size=0.5 * r, point_shape="circle", point_shading="flat",
                                              visible=k == 0))
        for kind, segs in raw_curve_segments(sec, lay):
            color, width, _ = CURVE_STYLE[kind]
            out.append(sc.add_line_segments(f"/before/curves/{kind}", segs, color, thickness=0.1 * width * r))
        if len(sec.shape) == 3:
            dx, dy = lay.spacing
            for s in sec.surfaces:
                v = np.asarray(s["vertices"], float)
                ijk = [np.interp(v[:, d], a.values, np.arange(a.values.size)) for d, a in enumerate(sec.axes)]
                pos = np.stack([ijk[0] * dx, ijk[1] * dy, ijk[2] * lay.layer_gap], axis=1).astype(np.float32)
                out.append(sc.add_mesh_simple(f"/before/surfaces/{s['kind']}", pos, np.asarray(s["faces"], np.uint32),
                                              color=CURVE_STYLE[s["kind"]][0], opacity=0.35, side="double",
                                              cast_shadow=False, receive_shadow=False))
        labels, segs = scene.axis_ticks(sec, lay)
        out.append(sc.add_line_segments("/before/frame", segs, FRAME_COLOR, thickness=0.02))
        for n_, (text, pos, anchor) in enumerate(labels):
            out.append(sc.add_label(f"/before/label{n_}", text, position=tuple(pos), anchor=anchor,
                                    font_screen_scale=0.9))
        out.append(sc.add_label("/before/title", title, position=scene.title_position(lay), anchor="bottom-center",
                                font_screen_scale=1.05))
    view.layout = lay  # the camera frames the grid as the view would
    view.frame(force=True)
    return out


MODES = ("before", "last", "prev", "now")


def main(argv=None) -> int:
    from aeset.app import motion
    from aeset.app.studio import Studio
    from aeset.engine.cache import SectionCache

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="40,70,100")
    ap.add_argument("--stack", default="40x40x12", help="a stack NxNxL also measured ('' for none)")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--fps", type=float, default=15.0, help="smooth threshold")
    ap.add_argument("--size", default="1280x800", help="browser viewport")
    ap.add_argument("--cache", type=Path, default=None)
    ap.add_argument("--ways", default=",".join(MODES), help=f"some of {', '.join(MODES)} ('now' always)")
    ap.add_argument("--rounds", type=int, default=1, help="the ways take turns this many times per grid")
    args = ap.parse_args(argv)
    modes = tuple(m for m in MODES if m in args.ways.split(",") or m == "now")
    grids = [(int(s), 0) for s in args.sizes.split(",") if s]
    if args.stack:
        n0, _, layers = (int(v) for v in args.stack.lower().split("x"))
        grids.append((n0, layers))
    w, hgt = (int(v) for v in args.size.lower().split("x"))
    cache = SectionCache(args.cache)
    sections = {}
    for n, layers in grids:
        t0 = time.perf_counter()
        sections[n, layers], hit = cache.get_or_compute(spec_for(n, layers))
        print(f"section {n} x {n}{f' x {layers}' if layers else ''}: "
              f"{'cached' if hit else f'computed in {time.perf_counter() - t0:.1f} s'}", flush=True)
    rows = []
    with Studio(size=(w, hgt), cache_dir=args.cache) as studio:
        tab = studio.open_tab()
        tab.wait_rendered(60)
        for (n, layers), sec in sections.items():
            name = f"{n} x {n}" + (f" x {layers}" if layers else "")
            for rnd, mode in ((r_, m_) for r_ in range(args.rounds) for m_ in modes):
                handles = []
                draw = {"before": draw_before, "last": draw_last, "prev": draw_prev}.get(mode)
                with tab.session.lock:
                    if draw is not None:
                        handles = draw(tab.session, sec, f"bench {name} {mode}")
                    else:
                        tab.session.show(sec, f"bench {name} {mode}")
                    tab.session.view.frame(force=True)  # each way from the same camera (an orbit moved it)
                background(tab, mode != "now")
                if mode == "now":  # the motion images painted, sent and loaded
                    motion.wait(tab.session.view, 120)
                    t0 = time.monotonic()
                    while not tab.page.evaluate(MOTION_READY, len(tab.session.view.motion)) and time.monotonic() - t0 < 60:
                        time.sleep(0.1)
                tab.wait_rendered(120)
                r = render_cost(tab) | orbit(tab, args.seconds)
                rows.append((name, mode, int(np.sum(sec["stability"] >= 0)), r | {"round": rnd}))
                with tab.session.lock:
                    for h in handles:
                        h.remove()
    print(f"\norbit in headless Chromium (software WebGL), viewport {w}x{hgt}, {args.seconds:g} s mouse drag each; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("triangles, render ms, cpu ms: a frame at rest; mv tri, mv ms, mv cpu: a frame of a moving camera; "
          "fps, frame ms, p95 ms: while orbiting")
    print(f"{'grid':<16}{'way':<8}{'markers':>8}{'triangles':>10}{'render ms':>10}{'cpu ms':>8}{'mv tri':>8}"
          f"{'mv ms':>7}{'mv cpu':>7}{'fps':>7}{'frame ms':>9}{'p95 ms':>8}{'camera moved':>13}")
    for name, mode, markers, r in rows:
        print(f"{name:<16}{mode:<8}{markers:>8d}{r['triangles']:>10d}{r['ms']:>10.1f}{r['cpu_ms']:>8.1f}"
              f"{r['moving_triangles']:>8d}{r['moving_ms']:>7.1f}{r['moving_cpu_ms']:>7.1f}"
              f"{r['fps']:>7.1f}{r['median_ms']:>9.1f}{r['p95_ms']:>8.1f}{r['camera_moved']:>13.2f}")
    by = {(name, mode, r["round"]): r for name, mode, _, r in rows}
    fps = {(name, mode): float(np.median([by[name, mode, k]["fps"] for k in range(args.rounds)]))
           for name, mode, _, _ in rows}
    for name in dict.fromkeys(n for n, _, _, _ in rows):
        for old in modes[:-1]:
            q = {key: [] for key in ("fps", "ms", "cpu", "mv cpu")}
            for k in range(args.rounds):
                b, m = by[name, old, k], by[name, "now", k]
                q["fps"].append(m["fps"] / b["fps"] if b["fps"] > 0 else float("nan"))
                q["ms"].append(b["ms"] / m["ms"])
                q["cpu"].append(b["cpu_ms"] / m["cpu_ms"])
                q["mv cpu"].append(b["moving_cpu_ms"] / m["moving_cpu_ms"])
            each = (lambda v: " (rounds " + " ".join(f"{x:.2f}" for x in v) + ")") if args.rounds > 1 else (lambda v: "")
            print(f"{name}: now vs {old}: fps x {np.median(q['fps']):.2f}{each(q['fps'])}, "
                  f"render ms / {np.median(q['ms']):.2f}, cpu ms / {np.median(q['cpu']):.2f}, "
                  f"mv cpu / {np.median(q['mv cpu']):.2f}{each(q['mv cpu'])}")
    for mode in modes:
        ok = [name for (name, md), f in fps.items() if md == mode and f >= args.fps]
        print(f"{mode}: at >= {args.fps:g} fps: {', '.join(ok) if ok else 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
