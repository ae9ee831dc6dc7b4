"""Live sections in the explorer (app/live.py, app/live_steps.py): the sliders a section gets,
the spec a slider value makes, the latest-value-wins worker, the chain's live step, the
spectrum refilled without plotly, and a drag on a real server (websocket, viser's protocol):
the scene updated in place, the clicked point followed, the exact section at the end."""
import base64
import json
import socket
import threading
import time
from dataclasses import replace

import numpy as np
import pytest

from aeset.app import figures, live_figures
from aeset.app.chain import Chain
from aeset.app import live
from aeset.app.live import LiveWorker, controls, live_spec, rest_after
from aeset.app.serve import DEFAULT_SPEC, Explorer
from aeset.app.wsclient import ViserClient
from aeset.engine.compute import AxisSpec, compute, resolve_aircraft
from aeset.engine.units import DEG


def _labels(sec):
    return np.stack([sec["status"], sec["stability"]], axis=-1)


def test_sliders_of_a_section_are_its_condition_and_fixed_values():
    spec = DEFAULT_SPEC
    ac = resolve_aircraft(spec)
    got = {c.key: c for c in controls(spec, ac)}
    assert list(got) == ["mach", "altitude", "x_cg", "h_x", "fixed:omega_v"]
    assert got["mach"].value == spec.mach and got["altitude"].value == spec.altitude
    assert got["x_cg"].value == ac.x_cg and got["h_x"].value == pytest.approx(ac.h_x)
    assert got["fixed:omega_v"].value == 0.0  # deg/s
    for c in got.values():
        assert c.lo <= c.value <= c.hi and c.step > 0
    # the Mach slider stays inside the aircraft's data (f16-sl: Mach 0.05 .. 0.6)
    assert ac.mach_range[0] <= got["mach"].lo < got["mach"].hi <= ac.mach_range[1]
    # Mach on an axis: no Mach slider; a rotorless aircraft: no h_x slider; a line: none
    mach_axis = spec.with_axes(spec.axes[0], AxisSpec("mach", 0.2, 0.5, 10))
    keys = [c.key for c in controls(replace(mach_axis, fixed=(("beta", 0.0), ("omega_v", 0.0))), ac)]
    assert "mach" not in keys and "fixed:beta" in keys
    f14 = replace(spec, aircraft="f14")
    assert "h_x" not in [c.key for c in controls(f14, resolve_aircraft(f14))]
    assert controls(spec.with_axes(spec.axes[0]), ac) == []


def test_a_slider_value_makes_the_spec_in_si_without_the_preset_title():
    spec = replace(DEFAULT_SPEC, title="M 0.4 preset")
    got = live_spec(spec, {"mach": 0.45, "x_cg": 0.3, "fixed:omega_v": 30.0, "altitude": 3000.0})
    assert got.mach == 0.45 and got.x_cg == 0.3 and got.altitude == 3000.0
    assert dict(got.fixed)["omega_v"] == pytest.approx(30 * DEG, rel=1e-15)
    assert got.title == "" and got.axes == spec.axes
    with pytest.raises(KeyError):
        live_spec(spec, {"gamma": 1.0})


def _arr(v):
    if isinstance(v, dict) and "bdata" in v:  # plotly's typed-array encoding
        return np.frombuffer(base64.b64decode(v["bdata"]), dtype=np.dtype(v["dtype"]))
    return np.asarray(v)


def _norm(d):
    """A plotly figure dict with every typed array decoded to a list (so both encodings compare)."""
    if isinstance(d, dict) and "bdata" in d:
        return _arr(d).tolist()
    if isinstance(d, dict):
        return {k: _norm(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_norm(v) for v in d]
    return d


@pytest.mark.parametrize("ev", [np.array([-0.5 + 2.0j, -0.5 - 2.0j, 0.02, -3.1, -1.2]),
                                np.array([0.4 + 0.1j, 0.4 - 0.1j, -8.0, 1e-12, -0.3])])
def test_the_refilled_spectrum_is_the_figure_spectrum_figure_makes(ev):
    subtitle = "f16-sl | H 5000 m, M 0.43 | alpha 12.3 deg, beta -1 deg"
    want = json.loads(figures.spectrum_figure(ev, title="Eigenvalues at the point", subtitle=subtitle).to_json())
    got = live_figures.spectrum_dict(live_figures.spectrum_base(), ev, "Eigenvalues at the point", subtitle)
    assert _norm(got) == _norm(want)


def test_a_live_step_keeps_the_point_and_makes_every_figure_stale():
    a = compute(DEFAULT_SPEC, boundaries=False)
    b = compute(replace(DEFAULT_SPEC, mach=0.41), boundaries=False)
    ch = Chain()
    ch.set_section(a, "first")
    ch.set_point((3, 4))
    ch.set_line(a)
    ident = ch.identity("point")
    ch.put_figure("spectrum", ident, object())
    ch.step_section(b, "live mach 0.41")
    assert ch.section is b and ch.point == (3, 4) and ch.line is None
    assert ch.figure("spectrum") is None and not ch.current(ident)
    assert ch.identity("point").section == ident.section + 1


def test_the_worker_skips_the_values_that_came_while_it_was_busy():
    seen, gate, started = [], threading.Event(), threading.Event()

    def step(target, final):
        seen.append((target, final))
        if not final and target == 1:
            started.set()
            gate.wait(10)

    w = LiveWorker(step, "test")
    w.request(1)
    assert started.wait(10)
    for v in range(2, 11):  # all while step 1 computes: only the latest may run
        w.request(v)
    gate.set()
    assert w.wait_idle(10)
    w.close()
    # 1, then the latest value 10, then the exact step for 10 (1's exact step was superseded)
    assert seen == [(1, False), (10, False), (10, True)], seen


def test_the_exact_step_waits_for_the_slider_to_rest(monkeypatch):
    """A value that comes within ``live.REST`` of the last one (a drag's pace) is computed
    before any exact step: the exact step runs only for the value the slider rested on."""
    from aeset.app import live

    monkeypatch.setattr(live, "REST", 5.0)  # ample: the test's own pause below is 0.2 s
    seen, gate, started = [], threading.Event(), threading.Event()

    def step(target, final):
        seen.append((target, final))
        if target == 1:
            started.set()
            gate.wait(10)

    w = LiveWorker(step, "test")
    w.request(1)
    assert started.wait(10)
    gate.set()
    time.sleep(0.2)  # the step for 1 has ended; the next value comes before the rest is over
    w.request(2)
    assert w.wait_idle(20)
    w.close()
    assert seen == [(1, False), (2, False), (2, True)], seen


def test_a_rest_is_longer_than_the_drags_own_pace():
    """The rest that starts the exact step follows the pace of the drag's messages (1.5 x the
    usual gap between them), within REST .. REST_MAX; a drag's first message (no gap yet) and
    gaps longer than a drag's (a new drag) leave REST."""
    assert rest_after([]) == live.REST
    assert rest_after([5.0]) == live.REST  # a gap of seconds: the previous drag's last message
    assert rest_after([0.02] * 8) == live.REST  # a fast pace: never below REST
    assert rest_after([0.2] * 8) == pytest.approx(live.RHYTHM * 0.2, rel=1e-12)
    assert rest_after([0.9] * 8) == live.REST_MAX
    # the usual gap is the 75th percentile: one long gap among short ones does not set it
    assert rest_after([0.1] * 7 + [0.9]) == pytest.approx(live.RHYTHM * 0.1, rel=1e-12)


def test_a_slow_drag_starts_no_exact_step_before_it_ends(monkeypatch):
    """Messages 0.2 s apart (a loaded browser's pace, well above the 60 ms REST): only the first
    (nothing to judge a pace on yet) and the last value get an exact step.  With a fixed 60 ms
    rest every value got one.  RHYTHM 5 (a rest of 1 s here) keeps the test clear of a loaded
    machine's sleep jitter."""
    monkeypatch.setattr(live, "RHYTHM", 5.0)
    monkeypatch.setattr(live, "REST_MAX", 5.0)
    seen = []
    w = LiveWorker(lambda target, final: seen.append((target, final)), "test")
    for v in range(1, 8):
        w.request(v)
        time.sleep(0.2)
    assert w.wait_idle(20)
    w.close()
    assert [t for t, final in seen if final] == [1, 7], seen
    assert [t for t, final in seen if not final] == list(range(1, 8)), seen


def test_a_release_starts_the_exact_step_at_once(monkeypatch):
    """The page's release message (``request(target, final=True)``): with a rest of 5 s, the exact
    step follows the drag step at once (which is told to give up); a release at a new value runs
    no drag step; an exact step is never started cancelled."""
    monkeypatch.setattr(live, "REST", 5.0)
    monkeypatch.setattr(live, "REST_MAX", 5.0)
    seen, gate, started, told = [], threading.Event(), threading.Event(), []

    def step(target, final):
        seen.append((target, final, w.cancel_final.is_set()))
        if target == 1 and not final:
            started.set()
            gate.wait(10)
            told.append(w.cancel_step.is_set())

    w = LiveWorker(step, "test")
    t0 = time.monotonic()
    w.request(1)
    assert started.wait(10)
    w.request(1, final=True)  # let go at the value being computed
    gate.set()
    assert w.wait_idle(10)
    w.request(2, final=True)  # a click on the track: released at once
    assert w.wait_idle(10)
    took = time.monotonic() - t0
    assert [(t, f) for t, f, _ in seen] == [(1, False), (1, True), (2, True)], seen
    assert not any(c for t, f, c in seen if f)  # no exact step started cancelled
    assert told == [True]
    assert took < 4.0, took  # neither waited for the 5 s rest
    assert w.releases == 2
    # a release at another value than the drag step computing: that step is told to give up
    gave_up, gate2, started2 = [], threading.Event(), threading.Event()

    def slow(target, final):
        seen.append((target, final, False))
        if target == 3 and not final:
            started2.set()
            gate2.wait(10)
            gave_up.append(w.cancel_step.is_set())
    w._step = slow
    w.request(3)
    assert started2.wait(10)
    w.request(4, final=True)
    gate2.set()
    assert w.wait_idle(10)
    w.close()
    assert gave_up == [True] and seen[-2:] == [(3, False, False), (4, True, False)], seen


def test_after_a_release_the_rest_is_only_a_fallback(monkeypatch):
    """Once the page has sent a release, its drags end with one: a pause of 0.3 s within a drag
    (five times the 60 ms rest) starts no exact step; the release does."""
    monkeypatch.setattr(live, "REST_RELEASED", 5.0)
    seen = []
    w = LiveWorker(lambda target, final: seen.append((target, final)), "test")
    w.request(1, final=True)
    assert w.wait_idle(10)
    for v in (2, 3):
        w.request(v)
        time.sleep(0.3)
    w.request(3, final=True)
    assert w.wait_idle(20)
    w.close()
    assert seen == [(1, True), (2, False), (3, False), (3, True)], seen


def test_the_sliders_last_message_after_its_release_is_in_hand(monkeypatch):
    """The page names the released value at once (``RELEASE_JS``), so viser's throttle can send the
    slider's last message after the release: that message repeats the released target and starts
    nothing (no drag step, the exact step running for it is not cancelled); a new value after it
    is a new drag's step as ever."""
    monkeypatch.setattr(live, "REST_RELEASED", 5.0)
    seen, gate, started = [], threading.Event(), threading.Event()

    def step(target, final):
        seen.append((target, final))
        if final and target == 1:
            started.set()
            gate.wait(10)
            seen.append(("cancelled", w.cancel_final.is_set()))

    w = LiveWorker(step, "test")
    w.request(1, final=True)
    assert started.wait(10)
    w.request(1)  # the throttle's held message, after the release
    gate.set()
    assert w.wait_idle(10)
    w.request(2)  # the next drag
    w.request(2, final=True)
    assert w.wait_idle(10)
    w.close()
    assert seen[:2] == [(1, True), ("cancelled", False)], seen
    assert [x for x in seen[2:] if x[0] == 1] == [], seen  # nothing more for the released value
    assert seen[-1] == (2, True), seen


def test_a_pause_computes_the_exact_step_ahead_and_a_newer_target_cancels_it(monkeypatch):
    """After a drag step with no newer target waiting, the worker computes the exact step's section
    ahead (``prepare``); a newer target cancels it (``cancel_final``: the engine gives up within a
    Newton round); one that ran to its end is there for the release, which then runs the exact step."""
    monkeypatch.setattr(live, "REST_RELEASED", 5.0)
    seen = []

    def step(target, final):
        seen.append(("step", target, final))

    def prepare(target):
        seen.append(("prepare", target))
        cancelled = w.cancel_final.wait(10 if target == 1 else 0.3)  # 1: until the next target comes
        seen.append(("cancelled" if cancelled else "done", target))

    w = LiveWorker(step, "test", prepare)
    w.releases = 1  # a page that sends releases: the rest is the 5 s fallback
    w.request(1)
    t0 = time.monotonic()
    while ("prepare", 1) not in seen:
        assert time.monotonic() - t0 < 10
        time.sleep(0.01)
    w.request(2)  # the drag goes on
    t0 = time.monotonic()
    while ("done", 2) not in seen:
        assert time.monotonic() - t0 < 10
        time.sleep(0.01)
    w.request(2, final=True)
    assert w.wait_idle(10)
    w.close()
    assert seen == [("step", 1, False), ("prepare", 1), ("cancelled", 1), ("step", 2, False), ("prepare", 2),
                    ("done", 2), ("step", 2, True)], seen
    assert w.prepared == 2


def test_an_exact_step_computed_ahead_is_shown_at_the_release_without_computing_again(served, monkeypatch):
    """After a first drag and release, a drag that pauses at x_cg 0.33 (the fallback rest is 30 s):
    the worker computes the exact section there ahead; the release then shows it with no compute
    of its own, the cold compute's set, and completes it with its curves as ever."""
    from aeset.app import live_steps

    ex, client, s = served
    s.show_spec(DEFAULT_SPEC)
    assert s.wait(120)
    s.live_wait(30)
    monkeypatch.setattr(live, "REST_RELEASED", 30.0)
    s.live_set("x_cg", 0.34)
    s.live_release("x_cg", 0.34)  # the page sends releases
    assert s.live_wait(60)
    calls = []
    real = live_steps.compute

    def counted(spec, **k):
        calls.append((spec.x_cg, k.get("multistart", True)))
        return real(spec, **k)
    monkeypatch.setattr(live_steps, "compute", counted)
    prepared = s.live_worker.prepared
    s.live_set("x_cg", 0.33)
    t0 = time.monotonic()
    while s._live_ahead is None:
        assert time.monotonic() - t0 < 60, "no exact step computed ahead"
        time.sleep(0.02)
    assert s.live_worker.prepared == prepared + 1
    assert s.section_source == "live x_cg 0.33"  # computed ahead, not shown
    assert calls == [(0.33, False), (0.33, True)], calls  # the drag step, the exact step ahead
    s.live_release("x_cg", 0.33)
    assert s.live_wait(60)
    assert calls == [(0.33, False), (0.33, True)], calls  # the release computed nothing more
    assert s.section_source == "exact x_cg 0.33" and not s.error, s.message
    cold = compute(live_spec(s.live_base, s.live_values))
    assert np.mean(np.all(_labels(s.section) == _labels(cold), axis=-1)) >= 0.995
    assert s.message.endswith("boundary curves drawn"), s.message


def test_the_page_names_the_released_slider_and_its_last_value():
    """``RELEASE_JS``: the release message names the slider and the value its thumb ended on (the
    page's side is exercised by the browser's live tests); the panel parses it."""
    assert "GuiUpdateMessage" in live.RELEASE_JS and ".mantine-Slider-root" in live.RELEASE_JS
    got = []

    class Handle:
        def __init__(self, uuid, value=""):
            self._impl = type("I", (), {"uuid": uuid})()
            self.value = value

    panel = live.LivePanel.__new__(live.LivePanel)
    panel.sliders = {"x_cg": Handle("s-1"), "mach": Handle("s-2")}
    panel._on_release = lambda k, v: got.append((k, v))
    panel._release_seen, panel._release_lock = 0, threading.Lock()
    event = type("E", (), {"client": object()})()
    for text in ("s-2 0.43 1", "s-1 0.305 2", "unknown 1 3", "s-1 nan-ish 4", "", "s-1", "s-1 0.31"):
        panel.h_release = Handle("r", text)
        panel._released(event)
    assert got == [("mach", 0.43), ("x_cg", 0.305)]
    # one mouse up's two releases handled out of order (viser's callback threads): the older is
    # dropped, so the tab ends on the later value the page named
    for text in ("s-1 0.32 9", "s-1 0.315 8", "s-1 0.32 9"):
        panel.h_release = Handle("r", text)
        panel._released(event)
    assert got[2:] == [("x_cg", 0.32)]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    ex = Explorer(port=_free_port(), cache_dir=tmp_path_factory.mktemp("cache"))
    client = ViserClient(ex.url)
    s = ex.wait_for_session()
    client.wait_for(lambda m: m["type"] == "LabelMessage")
    yield ex, client, s
    client.close()
    ex.stop()


def test_a_drag_updates_the_scene_in_place_and_ends_on_the_exact_section(served):
    ex, client, s = served
    s.show_spec(DEFAULT_SPEC)
    assert s.wait(120)
    s.live_wait(30)
    sec0 = s.section
    idx = tuple(int(v) for v in np.argwhere(sec0.attainable)[len(np.argwhere(sec0.attainable)) // 2])
    s.click_point(*idx)
    handles = {h.name: h for h in s.view.layers[0]["classes"]}
    frame = s.view.static[0]
    n = client.count()
    for v in np.linspace(0.35, 0.30, 11)[1:]:  # a drag: one slider message after another
        s.live_set("x_cg", float(v))
        time.sleep(0.01)
    assert s.live_wait(60)
    spec = live_spec(s.live_base, s.live_values)
    assert spec.x_cg == pytest.approx(0.30)
    # the exact section at the final value: the cold compute's set, with its curves
    cold = compute(spec)
    sec = s.section
    assert s.section_source == "exact x_cg 0.3" and not s.error, s.message
    assert np.mean(np.all(_labels(sec) == _labels(cold), axis=-1)) >= 0.995
    both = sec.attainable & cold.attainable
    assert np.max(np.abs(sec["x"][both] - cold["x"][both])) < 1e-6
    assert len(sec.curves) == len(cold.curves) > 0
    # the curves came after the markers, and were drawn; the stability map is made when asked for
    assert s.message.endswith("boundary curves drawn") and len(s.view.boundaries) > 0, s.message
    # shown on its classes first, then completed: the cold compute's point analysis
    assert "point_analysis" not in sec.attrs
    assert np.mean(sec["mode_name"][both] == cold["mode_name"][both]) >= 0.995
    assert np.mean(sec["hq_short_period"][both] == cold["hq_short_period"][both]) >= 0.995
    np.testing.assert_allclose(sec["B"][both], cold["B"][both], rtol=1e-5, atol=1e-6 * np.abs(cold["B"][both]).max())
    if sec.attainable[idx]:  # the clicked point's panel has its modes, not a wait note
        assert "Modes, flight figures and levels:" not in s.panel.h_depth.content
    fig = s.figure("stability map")
    assert fig is not None and len(fig.data) > 0 and s.figure("stability map") is fig
    assert np.sum(sec["stability"] != sec0["stability"]) > 50  # x_cg 0.35 -> 0.30 does change classes
    # in place: the class meshes present before and after are the same handles, the frame was
    # never sent again, no class mesh was made anew for a class that was there before
    after = {h.name: h for h in s.view.layers[0]["classes"]}
    for name in set(handles) & set(after):
        assert after[name] is handles[name]
    assert s.view.static[0] is frame
    assert not client.find(lambda m: m.get("name") == "/aeset/frame", since=n)
    # the clicked point followed: still selected, its table and spectrum from the exact section
    assert s.selected == idx
    assert figures.point_html(sec, idx) == s.panel.h_point.content
    if sec.attainable[idx]:
        np.testing.assert_allclose(_arr(json.loads(s.panel.h_spectrum._plotly_json_str)["data"][0]["x"]),
                                   cold["eigenvalues"][idx].real, rtol=1e-5, atol=1e-8)
    # the panel's form names what is shown, and the exact section is cached
    assert s.panel.read().to_spec().x_cg == pytest.approx(0.30)
    t0 = time.monotonic()
    while ex.cache.get(spec) is None:
        assert time.monotonic() - t0 < 30, "the exact section was never stored in the cache"
        time.sleep(0.1)


def test_a_step_that_changes_no_class_sends_no_marker_geometry(served):
    """Drawing in place sends a class mesh only where its markers changed: the same section
    again, as a drag step after a drag step, sends no vertices or faces at all."""
    ex, client, s = served
    s.show_spec(DEFAULT_SPEC)
    assert s.wait(120)
    s.live_wait(30)
    s.live_set("x_cg", 0.33)
    assert s.live_wait(60)
    names = {h.name for h in s.view.layers[0]["classes"]}
    with s.lock:  # a drag step (the exact step may have followed the last: the coarse meshes again)
        assert s.view.update_markers(s.section, None)
    # the messages of that and of the steps before it can still be on their way (a loaded
    # socket): counted from once none has come for half a second
    t0, n = time.monotonic(), -1
    while client.count() != n and time.monotonic() - t0 < 20:
        n = client.count()
        time.sleep(0.5)
    with s.lock:  # the same section again
        assert s.view.update_markers(s.section, None)
    sent = client.find(lambda m: m.get("name") in names and m["type"] == "SceneNodeUpdateMessage", since=n)
    assert not sent, [(m["name"], list(m["updates"])) for m in sent]
    # a step that does change classes sends the meshes of those classes
    n = client.count()
    s.live_set("x_cg", 0.30)
    assert s.live_wait(60)
    # the server has sent them when the step is done; the socket may deliver them a little later
    # (seen at load 7-11: found none at once)
    client.wait_for(lambda m: m["type"] == "SceneNodeUpdateMessage" and "vertices" in m["updates"], 30, since=n)


def test_a_drag_step_draws_the_merged_meshes_coarse_and_the_exact_step_fine(served):
    """A drag step's merged class meshes take their glyphs' coarse meshes (style.DETAILS: fewer
    triangles a frame); the exact step at the end gives them the layout's own detail again, with
    the vertices View draws a section with (live_scene.merged_geometry)."""
    from aeset.app import scene
    from aeset.app.live_scene import merged_geometry
    from aeset.app.style import marker_mesh

    ex, client, s = served
    s.show_spec(DEFAULT_SPEC)
    assert s.wait(120)
    s.live_wait(30)
    with s.lock:
        lay = s.view.layout
        assert lay.detail == "fine" and s.view.marker_mode == "merged"
        sets = {f"/aeset/L0/{m.key}": m for m in scene.class_markers(s.section, lay, 0)}
        tris = {n: {d: len(marker_mesh(m.glyph, d)[1]) for d in ("fine", "coarse")} for n, m in sets.items()}
        assert any(t["coarse"] < t["fine"] for t in tris.values())  # a class whose glyph has a coarser mesh
        assert s.view.update_markers(s.section, None)  # a drag step
        handles = {h.name: h for h in s.view.layers[0]["classes"]}
        assert set(handles) == set(sets)
        for n, m in sets.items():
            assert len(handles[n].faces) == len(m.positions) * tris[n]["coarse"], n
        assert s.view.update_markers(s.section, "exact")  # the drag's end
        for n, m in sets.items():
            h = handles[n]
            assert len(h.faces) == len(m.positions) * tris[n]["fine"], n
            v, f = merged_geometry(m, lay.marker_radius)
            np.testing.assert_allclose(h.vertices, v, atol=1e-6)
            np.testing.assert_array_equal(h.faces, f)


def test_a_new_selection_drops_a_drag_that_was_still_computing(served):
    ex, client, s = served
    s.show_spec(DEFAULT_SPEC)
    assert s.wait(120)
    s.live_wait(30)
    s.live_set("fixed:omega_v", 40.0)
    s.select_preset("f16-fig6a")  # shown at once (bundled) while the step may still compute
    assert s.live_wait(60)
    s.wait(30)
    assert s.section_source == "bundled section f16-fig6a", s.section_source
    assert dict(s.section.attrs["fixed"])["omega_v"] == pytest.approx(0.0)
