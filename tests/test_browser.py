"""Real-browser end-to-end tests: the explorer in headless system Chromium (Playwright).

One in-process ``Explorer`` on a free port and one browser for the module
(``aeset.app.studio.Studio``); every test opens its own tab.  Panel edits go through the
page (dropdowns, buttons, mouse clicks in the canvas) and are checked against the session
the server built for that tab and against the engine's stored results.

Without chromium (or playwright) these tests skip with one reason; with ``CI=true`` in the
environment a missing browser fails the run instead.
"""
import os
import re
import time

import numpy as np
import pytest

from aeset.engine.status import Status
from aeset.app.studio import ShotError, Studio, decode_png, find_chromium, marker_pixels
from aeset.app.chain import point_text
from aeset.engine.units import DEG
from aeset.app.style import CLASS_STYLE
from conftest import wait_until

IN_CI = os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")
EDIT_PAUSE = 0.2  # viser's 50 ms GUI throttle keeps only the latest message: pause between edits


def _missing_browser() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the Python package playwright is not installed (pip install playwright)"
    try:
        find_chromium()
    except ShotError as e:
        return str(e)
    return None


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    reason = _missing_browser()
    if reason:
        if IN_CI:
            pytest.fail(f"CI=true but the real-browser tests cannot run: {reason}")
        pytest.skip(f"real-browser tests need chromium: {reason}")
    with Studio(cache_dir=tmp_path_factory.mktemp("cache")) as st:
        yield st


@pytest.fixture()
def tab(studio):
    t = studio.open_tab()
    t.wait_rendered(60)
    yield t
    t.session.cancel()
    t.session.wait(10)
    t.close()


def scene_png(tab) -> np.ndarray:
    return decode_png(tab.page.screenshot(clip=tab.scene_box()))


def choose(tab, label: str, option: str) -> None:
    """Pick ``option`` in the panel's dropdown ``label`` as a user does: open it, click it."""
    tab.page.get_by_label(label, exact=True).first.click()
    tab.page.get_by_role("option", name=option, exact=True).first.click()
    time.sleep(EDIT_PAUSE)


def attainable_point(sec, frac=0.5):
    att = np.argwhere(sec.attainable)
    return tuple(int(v) for v in att[int(frac * (len(att) - 1))])


def line_through_a_click(tab, frac: float):
    """Click an attainable point of the shown section in the canvas, then the Line folder's
    button, as a user does; (section, clicked index, the line) once the line is computed."""
    sec = tab.session.section
    idx = attainable_point(sec, frac)
    tab.click_grid(idx)
    tab.set_folder("Line", True)
    tab.page.get_by_role("button", name="Line through the clicked point").click()
    wait_until(lambda: tab.session.line is not None and not tab.session.busy(), 60, "the line")
    return sec, idx, tab.session.line


def panel_modes(tab) -> list[complex]:
    """The eigenvalues the panel's point table shows (its '-0.438 ± 3.063j' cells)."""
    table = tab.page.locator("table", has_text="eigenvalue (1/s)").last
    out = []
    for row in table.locator("tr").all()[1:]:
        cell = row.locator("td").first.inner_text().strip().replace("\u2212", "-")
        m = re.fullmatch(r"([-+0-9.eE]+)(?:\s*±\s*([0-9.eE+-]+)j)?", cell)
        assert m, f"cannot read eigenvalue cell {cell!r}"
        re_, im = float(m.group(1)), float(m.group(2) or 0.0)
        out += [complex(re_, im), complex(re_, -im)] if im else [complex(re_, 0.0)]
    return out


def plotly_traces(tab) -> dict[str, list]:
    """Title -> [x, y] of trace 0 of every plotly figure on the page (as the browser drew them)."""
    return tab.page.evaluate("""() => {
        const out = {};
        for (const g of document.querySelectorAll('.js-plotly-plot')) {
            const t = g.layout && g.layout.title && g.layout.title.text;
            const d = g._fullData && g._fullData[0];
            if (t && d && d.x) out[t] = [Array.from(d.x), Array.from(d.y)];
        }
        return out; }""")


def test_page_loads_and_the_scene_shows_markers(tab):
    sec = tab.session.section
    assert sec is not None
    n = marker_pixels(scene_png(tab))
    assert n > 500, f"only {n} coloured pixels in the scene region"
    # the scene's axis titles are drawn (labels) and the panel shows the section's status line
    assert tab.page.get_by_text(tab.session.message, exact=False).count() >= 1
    assert "(deg" in tab.page.inner_text("body")


def test_the_background_quad_is_drawn_only_with_a_background_image(tab):
    """viser draws a background-image quad over the whole canvas in every frame, discarding
    every pixel when no image is set (app/canvas.py); the explorer sets none, so the page
    must skip that pass, and draw it again once an image is enabled."""
    shown = """() => { const m = window.__viserMutable, mat = m.backgroundMaterial, r = [mat.visible];
        mat.uniforms.enabled.value = true; r.push(mat.visible); mat.uniforms.enabled.value = false;
        return r; }"""
    wait_until(lambda: tab.page.evaluate(shown) == [False, True], 30, "the background quad hidden")
    assert marker_pixels(scene_png(tab)) > 500  # the scene itself is still drawn


MOTION_READY = """() => { const m = window.__viserMutable, o = m && m.nodeRefFromName["/aeset/motion/L0"];
    let ok = false; if (o) o.traverse((c) => { if (c.material && c.material.map) ok = true; }); return ok; }"""
# one frame of a camera turned by ``eps`` (rad) drawn in the page, as the canvas holds it
# afterwards, and the visibility the motion script gave layer 0's nodes in it
MOVING_FRAME = """(eps) => { const m = window.__viserMutable, cam = m.camera; return new Promise((res) => {
    const prev = m.scene.onBeforeRender;
    m.scene.onBeforeRender = function (r) { window.__aeRenderer = r; return prev.apply(this, arguments); };
    m.requestRender();
    setTimeout(() => { m.scene.onBeforeRender = prev; const r = window.__aeRenderer, q0 = cam.quaternion.clone();
        cam.rotateY(eps); cam.updateMatrixWorld(); r.render(m.scene, cam);
        const vis = {};
        for (const k in m.nodeRefFromName) if (/^[/]aeset[/](motion[/])?L0/.test(k)) vis[k] = m.nodeRefFromName[k].visible;
        const out = {vis, ratio: r.getPixelRatio(), url: r.domElement.toDataURL("image/png"),
                     frames: window.__aesetMotion.movingFrames};
        cam.quaternion.copy(q0); cam.updateMatrixWorld(); m.requestRender(); res(out); }, 400); }); }"""


def class_colour_errors(tab, sec, lay, url: str, ratio: float) -> dict[str, float]:
    """Per filled-glyph class of ``sec``: the median RGB distance between its legend colour and
    the canvas image ``url`` (a data URL of the drawing buffer, ``ratio`` buffer pixels per CSS
    pixel) nearest it in 3 x 3 pixels around each of its markers' projected places."""
    import base64

    from aeset.app import scene
    from aeset.app.studio import project

    rgb = decode_png(base64.b64decode(url.split(",", 1)[1])).astype(float)
    err = {}
    for m in scene.class_markers(sec, lay):
        if len(m.positions) < 3 or m.glyph not in ("disc", "diamond", "square", "triangle"):
            continue  # filled glyphs: their centre pixel is the class colour (bars and rings are thinner)
        want = np.asarray(CLASS_STYLE[m.key].color, dtype=float)
        d = []
        for x, y in project(tab.session.client.camera, m.positions)[:150] * ratio:
            xi, yi = int(round(x)), int(round(y))
            win = rgb[max(yi - 1, 0):yi + 2, max(xi - 1, 0):xi + 2].reshape(-1, 3)
            if len(win):
                d.append(np.min(np.linalg.norm(win - want, axis=1)))
        err[m.key] = float(np.median(d))
    return err


def test_a_moving_camera_draws_each_layer_as_one_image_and_the_rest_frame_is_unchanged(tab):
    """Issue 11.10 (orbit speed, app/motion.py).  In a frame whose camera moved, layer 0's marks
    are its one image (its marker nodes hidden), drawn at half the pixel ratio, with each class
    in its legend colour at its markers' places; after a real mouse orbit, the frame at rest from
    the same camera equals the frame before the orbit (viser's adaptive pixel ratio, which
    lowered it after slow frames, is fixed at the device's)."""
    from aeset.app import motion, scene
    from aeset.app.motion import MOTION_PIXELS, PREFIX

    with tab.session.lock:
        tab.session.view.frame(force=True)
    assert motion.wait(tab.session.view)
    wait_until(lambda: tab.page.evaluate(MOTION_READY), 30, "layer 0's image loaded in the page")
    before = decode_png(tab.wait_rendered(30))
    sec = tab.session.section
    lay = scene.layout_for(sec)
    got = tab.page.evaluate(MOVING_FRAME, 1e-5)
    image = f"{PREFIX}0"
    assert got["vis"].get(image) is True, got["vis"]
    markers = [k for k in got["vis"] if k.startswith("/aeset/L0/")]
    assert markers and not any(got["vis"][k] for k in markers), got["vis"]
    assert got["ratio"] == pytest.approx(MOTION_PIXELS * 1.0)  # the headless page's devicePixelRatio is 1
    err = class_colour_errors(tab, sec, lay, got["url"], got["ratio"])
    assert err and max(err.values()) <= 25, err

    box = tab.scene_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    tab.page.mouse.move(cx, cy)
    tab.page.mouse.down()
    t0 = time.monotonic()
    while (el := time.monotonic() - t0) < 2.5:  # long enough for viser's adaptive pixel ratio to act
        tab.page.mouse.move(cx - 150 + 300 * el / 2.5, cy + 20 * np.sin(2 * np.pi * el / 2.5))
        time.sleep(0.01)
    tab.page.mouse.up()
    assert tab.page.evaluate("() => window.__aesetMotion.movingFrames") > got["frames"] + 3
    time.sleep(1.0)
    with tab.session.lock:  # the camera put back (via another view: the server may not know the orbit's camera)
        tab.session.view.aim("top")
    tab.wait_rendered(30)
    with tab.session.lock:
        tab.session.view.aim("reset")
    after = decode_png(tab.wait_rendered(30))
    x0, y0, w, h = (int(round(box[k])) for k in ("x", "y", "width", "height"))
    w -= 340  # the scene left of the panel (PANEL_PX)
    diff = np.abs(before[y0:y0 + h, x0:x0 + w].astype(int) - after[y0:y0 + h, x0:x0 + w].astype(int)).max(axis=2)
    # the same camera, the same pixels: at most 0.1 % of them differ by more than 4 (of 255)
    assert np.mean(diff > 4) <= 0.001, (np.mean(diff > 4), diff.max())


def test_choosing_aircraft_and_preset_in_the_panel_changes_the_scene(tab):
    before = scene_png(tab)
    choose(tab, "Paper preset", "f14-fig8c")
    wait_until(lambda: tab.session.section_source == "bundled section f14-fig8c", 15, "the preset's section")
    tab.wait_rendered(30)
    after_preset = scene_png(tab)
    assert tab.session.section.attrs["aircraft"] == "f14"
    assert before.shape != after_preset.shape or np.mean(np.any(before != after_preset, axis=2)) > 0.01

    # another aircraft with the same form, then Compute / show
    choose(tab, "Aircraft", "f16-sl")
    tab.page.get_by_role("button", name="Compute / show").click()
    wait_until(lambda: tab.session.section is not None and tab.session.section.attrs["aircraft"] == "f16-sl"
               and not tab.session.busy(), 60, "the f16-sl section")
    assert not tab.session.error, tab.session.message
    tab.wait_rendered(30)
    after_aircraft = scene_png(tab)
    assert np.mean(np.any(after_preset != after_aircraft, axis=2)) > 0.005
    assert marker_pixels(after_aircraft) > 300
    # the panel shows the new section's aircraft
    assert "F-16" in tab.page.inner_text("body")


def test_clicking_a_grid_point_shows_its_spectrum(tab):
    sec = tab.session.section
    idx = attainable_point(sec, 0.37)
    tab.click_grid(idx)
    assert tab.session.selected == idx, (tab.session.selected, idx)
    tab.wait_text(tab.session.message)
    ev = sec["eigenvalues"][idx]
    # the table in the panel: 4 significant digits of the engine's eigenvalues
    shown = panel_modes(tab)
    assert len(shown) == len(ev)
    for lam in ev:
        d = min(abs(s - lam) for s in shown)
        assert d <= 1e-3 * max(1.0, abs(lam)), (lam, shown)
    # the spectrum figure the browser drew: exactly the stored eigenvalues
    traces = plotly_traces(tab)
    # the title names what it was made for: aircraft, condition, point
    got = [t for t in traces if t.startswith("Eigenvalues at the point<br>")]
    assert len(got) == 1 and sec.attrs["aircraft"] in got[0], list(traces)
    assert point_text(sec, idx) in re.sub(r"<[^>]+>", " ", got[0]).replace("  ", " "), got[0]
    x, y = (np.asarray(v, dtype=float) for v in traces[got[0]])
    np.testing.assert_allclose(x, ev.real, rtol=1e-12, atol=0)
    np.testing.assert_allclose(y, ev.imag, rtol=1e-12, atol=0)
    # and eig(A) at that point agrees
    w = np.linalg.eigvals(sec["A"][idx])
    assert np.max(np.min(np.abs(w[:, None] - ev[None, :]), axis=0)) < 1e-9 * max(1, np.abs(ev).max())


def test_a_line_is_drawn_from_a_clicked_point(tab):
    sec, idx, line = line_through_a_click(tab, 0.6)
    assert not tab.session.error, tab.session.message
    along = sec.axes[1].name  # the panel's default: along axis 2
    assert line.axes[0].name == along and line.shape == (121,)
    other = sec.axes[0]
    assert dict(line.attrs["fixed"])[other.name] == pytest.approx(float(other.values[idx[0]]))
    tab.wait_text(tab.session.message)
    t0 = time.monotonic()
    while True:
        traces = plotly_traces(tab)
        if any(t.startswith("Eigenvalue locus along the line") for t in traces):
            break
        assert time.monotonic() - t0 < 15, list(traces)
        time.sleep(0.2)
    x, _ = next(v for t, v in traces.items() if t.startswith("Eigenvalue locus along the line"))
    # the locus holds every attainable equilibrium of the line's continued branch (or of its grid)
    att = line.branch.status == Status.ATTAINABLE if line.branch is not None else line.attainable
    assert len(x) == int(att.sum()) * line["eigenvalues"].shape[1] > 0
    assert any(t.startswith("Trim controls along the line") for t in traces)


def test_two_tabs_keep_separate_selections(studio):
    a = studio.open_tab()
    b = studio.open_tab()
    try:
        a.wait_rendered(60)
        b.wait_rendered(60)
        assert a.session is not b.session
        choose(a, "Paper preset", "f16-fig6b")
        wait_until(lambda: a.session.section_source == "bundled section f16-fig6b", 15, "tab A's preset")
        a.wait_rendered(30)
        ia = attainable_point(a.session.section, 0.3)
        ib = attainable_point(b.session.section, 0.8)
        a.click_grid(ia)
        b.click_grid(ib)
        assert a.session.selected == ia and b.session.selected == ib
        assert a.session.section is not b.session.section
        assert b.session.section_source != "bundled section f16-fig6b"
        a.wait_text(a.session.message)
        b.wait_text(b.session.message)
        ta, tb = a.page.inner_text("body"), b.page.inner_text("body")
        pa, pb = (point_text(t.session.section, i) for t, i in ((a, ia), (b, ib)))
        assert pa != pb
        assert f"point {pa}:" in ta and f"point {pb}:" not in ta
        assert f"point {pb}:" in tb and f"point {pa}:" not in tb
        assert "Fig. 6b" in ta and "Fig. 6b" not in tb
    finally:
        a.close()
        b.close()


def figure_boxes(tab, prefix: str) -> dict:
    """Page boxes [x0, y0, x1, y1] of the first displayed plotly figure whose title starts with
    ``prefix``: the figure, its title text, its legend's entries and its plot area; {} if none."""
    return tab.page.evaluate("""p => {
        const box = (el) => { const r = el.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
        for (const g of document.querySelectorAll('.js-plotly-plot')) {
            const t = g.layout && g.layout.title && g.layout.title.text;
            if (!t || !t.startsWith(p) || g.offsetParent === null) continue;
            const title = g.querySelector('.g-gtitle text'), plot = g.querySelector('.bglayer rect, .draglayer .nsewdrag');
            const entries = [...g.querySelectorAll('.legend .traces')].map(box);
            if (!title || !entries.length || !plot) return {};
            const legend = [Math.min(...entries.map(b => b[0])), Math.min(...entries.map(b => b[1])),
                            Math.max(...entries.map(b => b[2])), Math.max(...entries.map(b => b[3]))];
            return {figure: box(g), title: box(title), legend: legend, plot: box(plot),
                    lines: title.querySelectorAll('tspan.line').length || 1};
        }
        return {}; }""", prefix)


# -- issue 11: what is shown belongs to the selection; feedback where the user looks --------

def visible_plots(tab, prefix: str) -> int:
    """How many plotly figures whose title starts with ``prefix`` the page displays."""
    return tab.page.evaluate("""p => Array.from(document.querySelectorAll('.js-plotly-plot')).filter(g => {
        const t = g.layout && g.layout.title && g.layout.title.text;
        const r = g.getBoundingClientRect();
        return t && t.startsWith(p) && g.offsetParent !== null && r.width > 0 && r.height > 0; }).length""", prefix)


def panel_view(tab) -> dict:
    """The visible rectangle of the panel's scrolling body (page CSS pixels)."""
    return tab.page.evaluate("""() => {
        const h = document.querySelector('[data-testid=floating-panel-handle]');
        const root = h ? (h.closest('[data-dock-group]') || h.parentElement.parentElement) : document.body;
        let best = root.getBoundingClientRect();
        for (const el of root.querySelectorAll('*')) {
            const oy = getComputedStyle(el).overflowY;
            if ((oy === 'auto' || oy === 'scroll') && el.scrollHeight > el.clientHeight + 4) {
                best = el.getBoundingClientRect(); break; }
        }
        return {left: best.left, top: Math.max(best.top, 0), right: best.right,
                bottom: Math.min(best.bottom, window.innerHeight)}; }""")


def in_view(tab, locator) -> bool:
    """The element is displayed inside the panel's visible part, without scrolling."""
    box = locator.bounding_box()
    if box is None or box["height"] <= 0:
        return False
    v = panel_view(tab)
    return box["y"] >= v["top"] - 1 and box["y"] + min(box["height"], 20) <= v["bottom"] + 1


def text_field(tab, label: str):
    """The input of the panel's text field ``label`` (viser's text inputs are not tied to their
    label by id, so found as the input in the label's row)."""
    lab = tab.page.locator("label").filter(has_text=re.compile(rf"^\s*{re.escape(label)}\s*$")).first
    return lab.locator("xpath=ancestor::div[.//input][1]").locator("input").first


def fill(tab, label: str, text: str) -> None:
    """Type ``text`` into the panel's text field ``label`` as a user does."""
    box = text_field(tab, label)
    box.scroll_into_view_if_needed()
    box.click()
    box.fill(text)
    box.press("Enter")
    time.sleep(EDIT_PAUSE)


def nearest_index(sec, values):
    return tuple(int(np.argmin(np.abs(a.values / (DEG if a.name in ("alpha", "beta", "omega_v") else 1) - v)))
                 for a, v in zip(sec.axes, values))


def test_a_new_preset_clears_the_old_spectrum_from_panel_and_export(tab):
    """Issue 11.1.  Before: after a click in f16-fig6a and the choice of f14-fig8b the F-16
    spectrum stayed under the F-14 section and Export -> spectrum -> HTML wrote it (the old
    session kept one figure cache that only a click replaced).  Now the chain clears the point
    with the section: no spectrum is shown and the export refuses."""
    choose(tab, "Paper preset", "f16-fig6a")
    wait_until(lambda: tab.session.section_source == "bundled section f16-fig6a", 15, "f16-fig6a")
    tab.wait_rendered(30)
    idx = nearest_index(tab.session.section, (19.5, -3.85))
    assert tab.session.section["stability"][idx] == 0  # the stable marker the issue clicked
    tab.click_grid(idx)
    tab.wait_text(tab.session.message)
    wait_until(lambda: visible_plots(tab, "Eigenvalues at the point") == 1, 10, "the spectrum")
    choose(tab, "Paper preset", "f14-fig8b")
    wait_until(lambda: tab.session.section_source == "bundled section f14-fig8b", 15, "f14-fig8b")
    tab.wait_text(tab.session.message)
    wait_until(lambda: visible_plots(tab, "Eigenvalues at the point") == 0, 10, "the old spectrum to go")
    assert tab.session.selected is None and tab.session.figure("spectrum") is None
    assert "Click a marker" in tab.page.inner_text("body")
    tab.set_folder("Export", True)
    choose(tab, "Figure", "spectrum")
    downloads = []
    tab.page.on("download", downloads.append)
    tab.page.get_by_role("button", name="Figure as HTML").click()
    wait_until(lambda: "no spectrum figure for what is shown now" in tab.session.message, 10, "the refusal")
    time.sleep(0.5)
    assert downloads == [] and tab.session.last_download is None


def test_a_line_preset_shows_its_host_section_and_form(tab):
    """Issue 11.2.  Before: f18-fig3a then f16-fig7 left the F-18 Mach x altitude section in the
    scene, 'f18-harv' in the form and 'along altitude' as direction, with F-16 line figures
    (the old select_preset computed the line and touched neither scene nor form).  Now the
    line preset shows the section whose plane holds it, its form and the line's direction."""
    choose(tab, "Paper preset", "f18-fig3a")
    wait_until(lambda: tab.session.section_source == "bundled section f18-fig3a", 15, "f18-fig3a")
    tab.wait_rendered(30)
    choose(tab, "Paper preset", "f16-fig7")
    wait_until(lambda: tab.session.line is not None and not tab.session.busy(), 60, "the line")
    assert not tab.session.error, tab.session.message
    tab.wait_text(tab.session.message)
    assert tab.session.section_source == "bundled section f16-fig6b"
    assert tab.session.section.attrs["aircraft"] == tab.session.line.attrs["aircraft"] == "f16"
    assert tab.page.get_by_label("Aircraft", exact=True).first.input_value() == "f16"
    assert tab.page.get_by_label("Direction", exact=True).first.input_value() == "along omega_v"
    assert tab.page.get_by_label("Axis 2", exact=True).first.input_value() == "omega_v"
    # the aircraft's caveat under the dropdown and the info of the section: both the F-16's
    assert tab.page.inner_text("body").count("F-16 (full NASA TP-1538") >= 2
    titles = [h.text for h in tab.session.view.static if getattr(h, "text", "").startswith("F-")]
    assert len(titles) == 1 and "Fig. 6b" in titles[0]  # the scene's title label is the host's
    # the trim-controls figure in the narrow panel: its title block (3 subtitle lines here), its
    # two-row legend and its plot area do not overlap (before, the last subtitle line brushed
    # the legend's first row)
    tab.layout("line")
    t0 = time.monotonic()
    while not (boxes := figure_boxes(tab, "Trim controls along the line")):
        assert time.monotonic() - t0 < 15, "no trim-controls figure drawn"
        time.sleep(0.2)
    assert boxes["lines"] >= 4, boxes  # the title and its subtitle lines
    assert boxes["title"][3] <= boxes["legend"][1] + 1, boxes
    assert boxes["legend"][3] <= boxes["plot"][1] + 1, boxes
    assert boxes["title"][1] >= boxes["figure"][1] - 1, boxes  # not cut off at the top


def test_an_error_shows_at_the_button_and_the_field(tab):
    """Issue 11.3.  Before: with Fixed 'omega_v = abc' Compute changed nothing in view: the
    message went to the top of the panel, out of view once scrolled down to the button.  Now
    the error shows under its field and in the status line under Compute, both in view."""
    fill(tab, "Fixed (deg, deg/s)", "omega_v = abc")
    button = tab.page.get_by_role("button", name="Compute / show")
    button.scroll_into_view_if_needed()
    button.click()
    wait_until(lambda: tab.session.error, 10, "the refusal")
    assert "'abc' is not a number" in tab.session.message
    tab.wait_text(tab.session.message)
    shown = tab.page.get_by_text(tab.session.message, exact=True)
    # (a notification repeats it in the live page; the screenshots' CSS hides it)
    visible = lambda: [shown.nth(k) for k in range(shown.count()) if shown.nth(k).is_visible()]  # noqa: E731
    wait_until(lambda: len(visible()) >= 2, 5, "the message at the field and at the button")
    assert all(in_view(tab, el) for el in visible()), "the error is out of view"
    assert not tab.session.busy()


BAD_VALUES = [
    ("Axis 1 start : stop : points", "-10 : 45 : 7.5", "points must be a whole number from 2 to 100, got '7.5'"),
    ("Axis 1 start : stop : points", "-10 : 45 : 1", "got 1"),
    ("Altitude (m)", "1e308", "is outside"),
    ("Mach", "abc", "'abc' is not a number"),
]


def test_bad_values_are_refused_with_their_reason(tab):
    """Issue 11.4.  Before: points 7.5 became 75, 1 became 2, 1e308 became 1308 and 'abc'
    blanked the field (browser number inputs), and the section was computed from the mangled
    or old value without a word.  Now the text is kept as typed and refused with its reason."""
    before = tab.session.section
    for label, text, reason in BAD_VALUES:
        good = text_field(tab, label).input_value()
        fill(tab, label, text)
        tab.page.get_by_role("button", name="Compute / show").click()
        wait_until(lambda: tab.session.error and reason in tab.session.message, 10, f"the refusal of {text!r}")
        assert text_field(tab, label).input_value() == text  # not mangled
        assert tab.session.section is before and not tab.session.busy()
        fill(tab, label, good)


def test_a_cancelled_computation_is_never_shown(tab):
    """Issue 11.6.  Before: Cancel at 0.63 s of a 100 x 100 job said 'cancelling...' and the
    result appeared anyway (the old worker showed whatever the work returned), and the
    progress bar stayed ~2 s after a job (hidden only after the scene was redrawn).  Now the
    result of a cancelled job is dropped and the bar goes with the Cancel press."""
    choose(tab, "Aircraft", "f16-sl")
    fill(tab, "Axis 1 start : stop : points", "-10 : 44.5 : 100")  # a range no other test caches
    fill(tab, "Axis 2 start : stop : points", "-20 : 20 : 100")
    fill(tab, "Fixed (deg, deg/s)", "omega_v = 0")
    shown = tab.session.section
    tab.page.get_by_role("button", name="Compute / show").click()
    wait_until(lambda: tab.session.busy(), 10, "the job")
    cancel = tab.page.get_by_role("button", name="Cancel")
    cancel.wait_for(state="visible", timeout=10_000)
    time.sleep(0.3)
    assert tab.session.busy(), "the job ended before Cancel (the test would prove nothing)"
    cancel.click()
    t0 = time.monotonic()
    cancel.wait_for(state="hidden", timeout=5_000)
    assert time.monotonic() - t0 < 1.0  # progress and Cancel go at once
    assert tab.session.wait(60)
    assert tab.session.message == "cancelled" and tab.session.section is shown
    assert tab.session.section.shape != (100, 100)
    # a job that runs to its end: its bar is gone by the time its result is on screen
    fill(tab, "Axis 1 start : stop : points", "-10 : 44.5 : 30")
    tab.page.get_by_role("button", name="Compute / show").click()
    wait_until(lambda: tab.session.message.startswith("computed in"), 60, "the section")
    assert tab.session.section.shape == (30, 100)
    tab.wait_text(tab.session.message)
    # the bar and Cancel were hidden before the result was drawn: gone when its message shows
    tab.page.get_by_role("button", name="Cancel").wait_for(state="hidden", timeout=1_000)


def legend_colour_errors(tab) -> dict[str, float]:
    """Per class of the shown section (3 markers or more): the median over its markers of the
    RGB distance from the legend colour to the nearest pixel within 2 px of the marker's
    projected position (a ring's at 0.8 r out, on its band)."""
    from aeset.app import scene
    from aeset.app.studio import project
    from aeset.app.style import CLASS_STYLE

    rgb = decode_png(tab.wait_rendered(30)).astype(float)
    sec = tab.session.section
    lay = scene.layout_for(sec)
    ox, oy = tab.canvas_origin()
    out = {}
    for m in scene.class_markers(sec, lay):
        if len(m.positions) < 3:
            continue
        pts = m.positions + (np.array([0.8 * lay.marker_radius, 0, 0]) if m.glyph == "ring" else 0.0)
        want = np.asarray(CLASS_STYLE[m.key].color, dtype=float)
        best = []
        for x, y in project(tab.session.client.camera, pts)[:150]:
            xi, yi = int(round(ox + x)), int(round(oy + y))
            win = rgb[max(yi - 2, 0):yi + 3, max(xi - 2, 0):xi + 3].reshape(-1, 3)
            if len(win):
                best.append(np.min(np.linalg.norm(win - want, axis=1)))
        out[m.key] = float(np.median(best))
    return out


def test_markers_are_drawn_in_their_legend_colours(tab):
    """Issue 11.7.  Before: drawn saddles (153, 98, 3) against the legend's (217, 95, 2),
    stable (33, 131, 113) against (27, 158, 119) (viser's ACES tone mapping and linear
    instance colours).  Now each class's markers are drawn within 20 (RGB distance) of the
    legend colour, read from the canvas pixels at the projected marker positions; on a dense
    grid the discs, diamonds and squares, drawn there as point sprites (style.SPRITES), too."""
    from aeset.app.style import SPRITES
    from aeset.engine.compute import AxisSpec, SectionSpec, compute

    choose(tab, "Paper preset", "f16-fig6b")
    wait_until(lambda: tab.session.section_source == "bundled section f16-fig6b", 15, "f16-fig6b")
    err = legend_colour_errors(tab)
    assert len(err) >= 3 and max(err.values()) <= 20, err
    dense = compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                                (AxisSpec("alpha", -10 * DEG, 45 * DEG, 80), AxisSpec("beta", -20 * DEG, 20 * DEG, 30)),
                                fixed=(("omega_v", 0.0),)))
    with tab.session.lock:
        tab.session.show(dense, "dense", sync_form=True)
    err = legend_colour_errors(tab)
    glyphs = {k: CLASS_STYLE[k].glyph for k in err}
    sprites = {k: e for k, e in err.items() if glyphs[k] in SPRITES}
    # (the meshes' thin bars and bands, about a pixel wide at this size, blend with the white
    # around them: their colour is checked on the grid above)
    assert sprites and max(sprites.values()) <= 20, err


def test_layout_at_1024x700_frames_the_section_and_shows_the_point_first(studio):
    """Issue 11.9.  Before, at 1024 x 700: the panel hid the section's right edge; a click's
    controls and eigenvalues sat below the legend and the mini-map; the status line said
    'point (14, 17)'; the scene had no title.  Now every marker lies left of the panel, the
    point's table is in view after a click, the status names the point, the scene is titled."""
    from aeset.app import scene
    from aeset.app.studio import project

    t = studio.open_tab(size=(1024, 700))
    try:
        t.wait_rendered(60)
        sec = t.session.section
        lay = scene.layout_for(sec)
        box = t.scene_box()
        ox, oy = t.canvas_origin()
        pos = np.concatenate([m.positions for m in scene.class_markers(sec, lay)])
        px = project(t.session.client.camera, pos) + [ox, oy]
        assert px[:, 0].min() > box["x"] and px[:, 0].max() < box["x"] + box["width"], (px[:, 0].max(), box)
        assert px[:, 1].min() > box["y"] and px[:, 1].max() < box["y"] + box["height"]
        assert sec.attrs["title"].split(":")[0] in t.page.inner_text("body")  # the scene's title label
        idx = attainable_point(sec, 0.5)
        t.click_grid(idx)
        t.wait_text(t.session.message)
        assert t.session.message.startswith(f"point {point_text(sec, idx)}: ")
        t.scroll_panel_top()
        table = t.page.locator("table", has_text="eigenvalue (1/s)").last
        assert in_view(t, table), "the point's eigenvalues need scrolling"
        assert in_view(t, t.page.locator("table", has_text="trim").first)
    finally:
        t.close()


def test_line_data_and_figures_export_with_their_identity(tab):
    """Issue 11.11.  Before: a computed line could not be exported as data, and the spectrum's
    export was titled 'Eigenvalues at alpha .., beta ..' without aircraft or condition.  Now
    'Line as CSV' and 'Line as HDF5' send the line (checked against the session's line), and
    figure exports carry aircraft, condition and point in the title and the file name."""
    import csv
    import io

    from aeset.engine.section import Section

    sec, idx, line = line_through_a_click(tab, 0.45)
    tab.set_folder("Export", True)
    with tab.page.expect_download(timeout=15_000) as dl:
        tab.page.get_by_role("button", name="Line as CSV").click()
    rows = list(csv.reader(io.StringIO(open(dl.value.path()).read())))
    head, body = rows[0], rows[1:]
    assert len(body) == line.shape[0] and dl.value.suggested_filename.endswith(".csv")
    ax = line.axes[0]
    scale = 1 / DEG if ax.name in ("alpha", "beta", "omega_v") else 1.0
    np.testing.assert_allclose([float(r[0]) for r in body], ax.values * scale, rtol=1e-9)
    c = head.index(f"{line.controls[0]}_deg")
    att = np.flatnonzero(line.attainable)
    np.testing.assert_allclose([float(body[i][c]) for i in att], line["u"][att, 0] / DEG, rtol=1e-8)
    with tab.page.expect_download(timeout=15_000) as dl:
        tab.page.get_by_role("button", name="Line as HDF5").click()
    got = Section.load(dl.value.path())
    np.testing.assert_array_equal(got["status"], line["status"])
    np.testing.assert_allclose(got["eigenvalues"][att], line["eigenvalues"][att], rtol=1e-12)
    choose(tab, "Figure", "spectrum")
    tab.click_grid(idx)  # the line went with the new click; the spectrum is this point's
    with tab.page.expect_download(timeout=15_000) as dl:
        tab.page.get_by_role("button", name="Figure as HTML").click()
    page = open(dl.value.path()).read()
    assert sec.attrs["aircraft"] in dl.value.suggested_filename
    assert sec.attrs["aircraft"] in page and "H 5000 m" in page and point_text(sec, idx) in page


def test_simulate_from_a_clicked_point_in_the_browser(tab):
    """Click a point, read its modes in the panel, press 'Simulate from this point': the browser
    draws the time histories (trace 0 is alpha of the engine's run), the flight's glyph moves,
    and the section's markers are still in the scene."""
    sec = tab.session.section
    idx = attainable_point(sec, 0.45)
    tab.click_grid(idx)
    assert tab.session.selected == idx
    names = [m["name"] for m in __import__("aeset.engine.point", fromlist=["x"]).section_report(sec, idx)["modes"]]
    # the panel's text reaches the page after the click's server-side state: wait for it to be drawn
    wait_until(lambda: all(n in tab.page.inner_text("body") for n in names), 30, f"the point's modes {names} in the panel")
    before = marker_pixels(scene_png(tab))
    tab.page.get_by_role("button", name="Simulate from this point").click()
    wait_until(lambda: tab.session.last_simulation is not None and not tab.session.busy(), 60, "the simulation")
    assert not tab.session.error, tab.session.message
    sim = tab.session.last_simulation
    t0 = time.monotonic()
    while True:
        traces = plotly_traces(tab)
        got = [t for t in traces if t.startswith("Simulation from the point")]
        if got:
            break
        assert time.monotonic() - t0 < 20, list(traces)
        time.sleep(0.2)
    x, y = (np.asarray(v, dtype=float) for v in traces[got[0]])
    np.testing.assert_allclose(x, sim.t, rtol=1e-12)
    np.testing.assert_allclose(y, sim.state("alpha") / DEG, rtol=1e-9, atol=1e-12)
    wait_until(lambda: tab.session.flight.played > 5, 20, "the glyph to fly")
    assert marker_pixels(scene_png(tab)) > 0.5 * before  # the section is still drawn


def test_atlas_sliders_show_the_atlas_sections_and_keep_the_clicked_point(tab):
    """Issue 14.4 in the browser: open the bundled atlas in the panel's dropdown, click a grid
    point, move the Mach slider with the keyboard and the altitude slider with the mouse.  After
    each step the session shows the atlas file's own section at the slider's index (no job runs:
    it is precomputed), the page's slider and caption say which one, the same grid point stays
    selected, and the panel's table and the spectrum the browser drew are the stored eigenvalues
    of that point in the new section."""
    from aeset.app.serve import ATLASES_DIR
    from aeset.engine.atlas import Atlas

    at = Atlas(ATLASES_DIR / "f16-envelope.h5")
    s = tab.session
    choose(tab, "Atlas", "f16-envelope")
    wait_until(lambda: s.atlas is not None and all(s.atlas.loaded(i) for i in np.ndindex(at.shape))
               and not s.busy(), 60, "the atlas read into memory")
    thumbs = tab.page.get_by_role("slider")
    assert [thumbs.nth(k).get_attribute("aria-valuemax") for k in range(thumbs.count())] == ["4", "2"]
    steps = [(0, 0), (2, 0), (2, 2)]  # Mach 0.2 -> 0.4 (two arrow keys), altitude 0 -> 10 km (a click)
    stored = {k: at.section(k) for k in steps}
    common = np.logical_and.reduce([stored[k].attainable for k in steps])
    att = np.argwhere(common)
    idx = tuple(int(v) for v in att[len(att) // 2])  # attainable in all three sections
    tab.wait_rendered(30)
    tab.click_grid(idx)

    def check(k):
        wait_until(lambda: s.atlas_index == k and not s.busy(), 20, f"the step to {k}")
        with s.lock:  # a step runs under the tab's lock: once it is free, the step is fully sent
            pass
        tab.wait_text(s.message)
        want = stored[k]
        for key in ("status", "stability", "x", "u", "eigenvalues"):
            assert np.array_equal(s.section[key], want[key], equal_nan=True), (k, key)
        assert s.selected == idx, (k, s.selected)
        mach, alt = at.sweep_values["mach"][k[0]], at.sweep_values["altitude"][k[1]]
        assert s.section.attrs["condition"]["mach"] == mach and s.section.attrs["condition"]["altitude"] == alt
        assert [thumbs.nth(d).get_attribute("aria-valuenow") for d in (0, 1)] == [str(k[0]), str(k[1])]
        assert f"mach = {mach:.4g}" in tab.page.inner_text("body")
        ev = want["eigenvalues"][idx]
        wait_until(lambda: len(panel_modes(tab)) == len(ev) and all(
            min(abs(m - lam) for m in panel_modes(tab)) <= 1e-3 * max(1.0, abs(lam)) for lam in ev),
            20, f"the panel's eigenvalues of the point at {k}")
        wait_until(lambda: any(np.array_equal(np.asarray(xy[0], float), ev.real) for t, xy in plotly_traces(tab).items()
                               if t.startswith("Eigenvalues at the point<br>")), 20, f"the spectrum at {k}")
        assert len([t for t in plotly_traces(tab) if t.startswith("Eigenvalues at the point<br>")]) == 1

    check(steps[0])
    thumbs.nth(0).focus()
    tab.page.keyboard.press("ArrowRight")
    time.sleep(EDIT_PAUSE)  # viser keeps only the latest of the edits within its 50 ms throttle
    tab.page.keyboard.press("ArrowRight")
    check(steps[1])
    track = thumbs.nth(1).locator("xpath=..").bounding_box()  # the altitude slider's track: click its right end
    tab.page.mouse.click(track["x"] + track["width"] - 1, track["y"] + track["height"] / 2)
    check(steps[2])


def live_slider(tab, key: str):
    """The Live folder opened and its slider ``key`` in view: its handle, its track's locator, the
    track's x pixel of a value and the track's middle y."""
    tab.set_folder("Live", True)
    h = tab.session.live_panel.sliders[key]
    track = tab.page.locator(f"[id='{h._impl.uuid}']")
    track.scroll_into_view_if_needed()
    box = track.bounding_box()
    lo, hi = float(h.min), float(h.max)
    return h, track, lambda v: box["x"] + (v - lo) / (hi - lo) * box["width"], box["y"] + box["height"] / 2


def test_a_live_drag_changes_the_markers_and_ends_on_the_exact_section(tab):
    """Drag the Live folder's x_cg slider with the real mouse (down, moves, up): the markers
    change under the drag, the tab ends on the exact section at the slider's final value (the
    cold compute's set), and the clicked point's table in the page is the engine's trim there."""
    from aeset.app.live import live_spec
    from aeset.engine.compute import compute

    s = tab.session
    sec0 = s.section
    idx = attainable_point(sec0, 0.5)
    tab.click_grid(idx)
    h, track, px, y = live_slider(tab, "x_cg")
    before = scene_png(tab)
    steps, releases = s.live_worker.steps, s.live_worker.releases
    start = float(h.value)
    tab.page.mouse.move(px(start), y)
    tab.page.mouse.down()
    for v in np.linspace(start, start - 0.06, 13)[1:]:
        tab.page.mouse.move(px(v), y)
        time.sleep(0.05)
    tab.page.mouse.up()
    time.sleep(EDIT_PAUSE)  # the slider's last message (viser's 50 ms throttle)
    assert s.live_wait(120)
    final = float(track.locator("[role=slider]").get_attribute("aria-valuenow"))
    assert final < start - 0.03, (start, final)
    assert s.live_values["x_cg"] == pytest.approx(final, abs=1e-9)
    assert s.live_worker.steps > steps
    # the page said the user let go (app/live.py RELEASE_JS), naming the final value
    assert s.live_worker.releases == releases + 1
    assert not s.error, s.message
    sec = s.section
    assert s.section_source == f"exact x_cg {final:.6g}"
    cold = compute(live_spec(s.live_base, s.live_values))
    same = (sec["status"] == cold["status"]) & (sec["stability"] == cold["stability"])
    assert np.mean(same) >= 0.995  # issue 18's criterion for a warm-started set
    assert np.sum(sec["stability"] != sec0["stability"]) > 20  # the drag changed classes
    tab.wait_rendered(60)
    after = scene_png(tab)
    assert before.shape != after.shape or np.mean(np.any(before != after, axis=2)) > 0.002
    # the clicked point followed the drag: its table in the page is the engine's at the final value
    assert s.selected == idx
    if cold.attainable[idx]:
        tab.wait_text(s.message)
        got = panel_modes(tab)
        want = list(cold["eigenvalues"][idx])
        assert len(got) == len(want)
        for z in got:  # each shown eigenvalue (4 significant digits) is one of the engine's
            k = int(np.argmin([abs(z - w) for w in want]))
            assert abs(z - want[k]) <= 2e-3 * max(1.0, abs(want[k])), (z, want)
            want.pop(k)


def test_a_live_release_names_the_thumbs_value_at_once_and_the_drag_ends_there(tab):
    """The mouse up names the value the slider's thumb shows at once (app/live.py RELEASE_JS), not
    after viser's 50 ms throttle.  The drag's last two moves and the mouse up come in one task of the
    page, so the throttle still holds the last move's value when the mouse goes up (and the thumb
    may not show it yet): whatever the page named first, the tab ends on the exact section at the
    value the thumb ended on, computed once the throttle let that value go, and a slider message
    that repeats the released value after the release starts no drag step."""
    from aeset.app.live import live_spec
    from aeset.engine.compute import compute

    s = tab.session
    h, track, px, y = live_slider(tab, "x_cg")
    seen, runs, request, step = [], [], s.live_worker.request, s.live_worker._step

    def recorded(target, final=False):
        seen.append((target[0]["x_cg"], final, len(runs)))
        request(target, final)

    def run(target, final):
        runs.append((target[0]["x_cg"], final))
        step(target, final)
    s.live_worker.request, s.live_worker._step = recorded, run
    start = float(h.value)
    tab.page.mouse.move(px(start), y)
    tab.page.mouse.down()
    for v in np.linspace(start, start + 0.04, 5)[1:]:
        tab.page.mouse.move(px(v), y)
        time.sleep(0.05)
    time.sleep(EDIT_PAUSE)
    early = tab.page.evaluate("() => window.__aesetRelease.early")
    tab.page.evaluate("""([x1, x2, y]) => {
      const at = (type, x) => new MouseEvent(type, {clientX: x, clientY: y, bubbles: true, view: window});
      document.dispatchEvent(at("mousemove", x1));
      document.dispatchEvent(at("mousemove", x2));
      window.dispatchEvent(at("mouseup", x2));
    }""", [px(start + 0.06), px(start + 0.08), y])
    time.sleep(4 * EDIT_PAUSE)  # the throttle's held value, and the release it may bring
    assert s.live_wait(120)
    final = float(track.locator("[role=slider]").get_attribute("aria-valuenow"))
    assert final > start + 0.07, (start, final)
    assert tab.page.evaluate("() => window.__aesetRelease.early") == early + 1  # named at the mouse up
    releases = [(v, n) for v, f, n in seen if f]
    assert releases and releases[-1][0] == pytest.approx(final, abs=1e-9), seen
    assert s.live_values["x_cg"] == pytest.approx(final, abs=1e-9)
    assert not s.error, s.message
    assert s.section_source == f"exact x_cg {final:.6g}"
    # the last step run is the exact one at the final value, and no drag step ran after the last release
    assert runs[-1] == (pytest.approx(final, abs=1e-9), True), runs
    assert all(f for _, f in runs[releases[-1][1]:]), (runs, seen)
    cold = compute(live_spec(s.live_base, s.live_values))
    same = (s.section["status"] == cold["status"]) & (s.section["stability"] == cold["stability"])
    assert np.mean(same) >= 0.995  # issue 18's criterion for a warm-started set


def test_alternates_are_marked_in_the_scene_and_listed_at_a_click(tab, two_branch_section):
    """Issue 11.12 on a section with real alternates (tests/test_alternates.py): the F/A-18
    HARV's n_z x n_y section, two trims at most points.  The legend counts them, the canvas
    draws a black square just around exactly the markers of those points, and a click on one
    lists the other equilibrium with its class, trim and spectrum.  Before: the square was drawn
    4.6 marker radii wide (viser draws a dot two point sizes wide), over the neighbours' markers:
    the plain points at the grid's last n_z column were marked too."""
    import html as html_
    from dataclasses import replace

    from aeset.app import scene
    from aeset.app.studio import project
    from aeset.engine.stability import StabilityClass, mode_table

    sec = two_branch_section
    alt_idx = {tuple(int(v) for v in a["index"]) for a in sec.alternates}
    plain = [tuple(int(v) for v in i) for i in np.argwhere(sec.attainable) if tuple(int(v) for v in i) not in alt_idx]
    assert alt_idx and plain  # both kinds of point to tell apart
    # the same section without its alternates, then with them, from the same camera: the marks
    # are the only difference
    with tab.session.lock:
        tab.session.show(replace(sec, alternates=[]), "one branch", sync_form=True)
    tab.session.set_camera("top")  # straight down: a marker's corners are r along both axes on screen
    before = decode_png(tab.wait_rendered(60)).astype(float)
    cam0 = (tuple(tab.session.client.camera.position), tuple(tab.session.client.camera.wxyz))
    with tab.session.lock:
        tab.session.show(sec, "two branches", sync_form=True)
    tab.wait_text(f"another equilibrium found at the point ({len(sec.alternates)})")
    tab.session.set_camera("top")
    # the camera the page reports comes back over the socket after the set: wait for it to be the
    # first render's (seen under load: the stale one read at once), then render from it
    cam = tab.session.client.camera
    wait_until(lambda: np.allclose(np.r_[cam.position, cam.wxyz], np.r_[cam0[0], cam0[1]], atol=1e-9), 30,
               "the page to report the first render's camera")
    after = decode_png(tab.wait_rendered(60)).astype(float)
    np.testing.assert_allclose(np.r_[cam.position, cam.wxyz], np.r_[cam0[0], cam0[1]], atol=1e-9)
    lay = scene.layout_for(sec)
    ox, oy = tab.canvas_origin()

    def marked(idx) -> float:
        """The share of pixels turned black near the four corners of the point's marker (0.9 r out along each
        axis: inside a square mark 2.3 r wide, outside the round marker, and 1.6 r from a
        neighbour's marker, outside its mark)."""
        p = lay.positions(np.array([idx[0]]), np.array([idx[1]]), 0)
        (x, y), (xr, _) = project(cam, np.r_[p, p + [[lay.marker_radius, 0, 0]]])
        r = abs(xr - x)
        h = max(1, int(0.15 * r))
        n, m = 0, 0
        for sx in (-1, 1):
            for sy in (-1, 1):
                xi, yi = int(round(ox + x + sx * 0.9 * r)), int(round(oy + y + sy * 0.9 * r))
                a_, b_ = after[yi - h:yi + h + 1, xi - h:xi + h + 1], before[yi - h:yi + h + 1, xi - h:xi + h + 1]
                n += int(np.sum((a_.max(axis=2) < 60) & (np.abs(a_ - b_).max(axis=2) > 60)))
                m += a_.shape[0] * a_.shape[1]
        return n / m

    for idx in alt_idx:  # the corner windows mostly black
        assert marked(idx) >= 0.75, (idx, marked(idx))
    for idx in plain:
        assert marked(idx) == 0, (idx, marked(idx))
    # a click on a point with an alternate lists it: its class, its angle of attack, its spectrum
    idx = sorted(alt_idx)[len(alt_idx) // 2]
    tab.click_grid(idx)
    assert tab.session.selected == idx
    a = next(a for a in sec.alternates if tuple(int(v) for v in a["index"]) == idx)
    tab.wait_text("1 other equilibrium here")
    text = html_.unescape(tab.page.locator("body").inner_text())
    listed = text[text.index("1 other equilibrium here"):]
    assert StabilityClass(int(a["stability"])).label in listed
    assert f"{a['x'][sec.states.index('alpha')] / DEG:.4g}" in listed
    ev = np.array([complex(re_, im) for re_, im in a["eigenvalues"]])
    assert all(f"{m['eigenvalue'].real:.4g}" in listed for m in mode_table(ev))


# three.js's computeVertexNormals and the page's (app/canvas.py NORMALS_JS) on copies of each mesh
# geometry of the scene: indexed as drawn, the same without an index, and with a stale normal
# attribute to reuse; per case the largest difference and the normals' count
NORMALS_CHECK = """() => { const N = window.__aesetNormals, m = window.__viserMutable;
    if (!N) return null;
    const out = [];
    const run = (g, f) => { f.call(g); return g.getAttribute("normal").array; };
    m.scene.traverse((o) => { const g = o.geometry;
      if (!o.isMesh || !g || !g.getAttribute("position") || g.getAttribute("position").count < 3) return;
      const cases = [["indexed", () => g.clone()]];
      if (g.index) cases.push(["flat", () => g.toNonIndexed()]);
      cases.push(["stale", () => { const c = g.clone(); run(c, N.orig); const a = c.getAttribute("normal").array;
                                   for (let i = 0; i < a.length; i++) a[i] = 0.5 - (i % 7) / 7; return c; }]);
      for (const [kind, make] of cases) {
        const want = run(make(), N.orig), got = run(make(), N.fast);
        let d = want.length === got.length ? 0 : Infinity;
        for (let i = 0; i < want.length && d < Infinity; i++) d = Math.max(d, Math.abs(want[i] - got[i]));
        out.push({name: o.name || o.parent && o.parent.name, kind: kind, n: want.length / 3, diff: d});
      } });
    return out; }"""


def test_the_page_computes_three_s_vertex_normals_exactly(tab):
    """viser computes each mesh's vertex normals on every update (each live step's class meshes);
    the page's own computeVertexNormals (app/canvas.py NORMALS_JS) gives three.js's normals
    exactly, for the scene's meshes indexed, without an index and with a normal attribute to reuse."""
    wait_until(lambda: tab.page.evaluate("() => !!window.__aesetNormals"), 30, "the page's normals")
    rows = tab.page.evaluate(NORMALS_CHECK)
    assert rows and {r["kind"] for r in rows} == {"indexed", "flat", "stale"}, rows
    assert sum(r["n"] for r in rows) > 1000, rows  # the markers' meshes among them
    assert all(r["diff"] == 0 for r in rows), [r for r in rows if r["diff"] != 0]
    # and it is the one the meshes use
    assert tab.page.evaluate("""() => { let g = null; window.__viserMutable.scene.traverse((o) => { if (o.isMesh && o.geometry) g = o.geometry; });
        return g.computeVertexNormals === window.__aesetNormals.fast; }""")


# the page's live script's counters (app/canvas.py LIVE_JS) and the canvas as its drawing buffer
# holds it, with its pixels per CSS pixel
LIVE_STATE = """() => { const st = window.__aesetLive, c = window.__viserMutable.canvas;
    return {dragging: st.dragging, applied: st.applied, shown: st.shown, unshown: st.unshown, retries: st.retries,
            ratio: c.width / c.clientWidth, scaling: getComputedStyle(c).imageRendering, url: c.toDataURL("image/png")}; }"""


# from now on, each frame of the scene: its pixel ratio, the live script's state and how many
# batches it has seen shown (after the page's hooks ran for the frame), and the pixels of each
# frame drawn while a drag's end settles (read right after the render)
FRAMES_JS = """() => { const m = window.__viserMutable, st = window.__aesetLive; window.__aeFrames = [];
    const shown0 = st.shown, prev = m.scene.onBeforeRender;
    m.scene.onBeforeRender = function (r) { const out = prev.apply(this, arguments);
      if (!r.__aeWrapped) { const render = r.render; r.__aeWrapped = true;
        r.render = function () { const o = render.apply(this, arguments); const f = window.__aeNext;
          if (f) { window.__aeNext = null; f.url = r.domElement.toDataURL("image/png"); } return o; }; }
      const f = {ratio: r.getPixelRatio() / (window.devicePixelRatio || 1), settling: !!st.settling, shown: st.shown,
                 shown0: shown0, url: null};
      window.__aeFrames.push(f);
      if (f.settling) window.__aeNext = f;
      return out; }; }"""


def test_a_live_drag_step_is_drawn_in_one_frame_at_half_the_pixels_and_its_end_in_full(tab):
    """Issue 18.3 (app/canvas.py LIVE_JS).  A drag step's scene messages are applied at once and
    the next frame shows them (no frame of the old markers): its markers in their new classes'
    legend colours at their places, drawn at half the pixel ratio (scaled up to the canvas without
    filtering); the exact step that ends the
    drag is first shown the same way, at the drag's ratio (no resize of the drawing buffer), its
    markers in their classes' colours, and then at the full ratio."""
    from aeset.app import scene
    from aeset.app.motion import MOTION_PIXELS

    s = tab.session
    held = {"on": True}
    step = s.live_worker._step

    def step_or_hold(target, final):  # no exact step while held: the page stays in the drag
        if not (final and held["on"]):
            step(target, final)
    s.live_worker._step = step_or_hold
    wait_until(lambda: tab.page.evaluate("() => !!window.__aesetLive"), 30, "the page's live script")
    before = tab.page.evaluate(LIVE_STATE)
    assert before["ratio"] == pytest.approx(1.0) and not before["dragging"]
    sec0 = s.section
    h = s.live_panel.sliders["x_cg"]
    lo = float(h.min)
    s.live_set("x_cg", lo + 2 * float(h.step))  # the drag's first step: the page learns of the drag from it
    assert s.live_wait(120)
    wait_until(lambda: tab.page.evaluate(LIVE_STATE)["dragging"], 30, "the drag in the page")
    before = tab.page.evaluate(LIVE_STATE)
    s.live_set("x_cg", lo)
    assert s.live_wait(120)
    sec = s.section
    assert s.section_source.startswith("live x_cg")
    assert np.sum(sec["stability"] != sec0["stability"]) > 20  # the step changed classes
    wait_until(lambda: tab.page.evaluate(LIVE_STATE)["applied"] > before["applied"], 30, "the step applied")
    # the frame that showed it (the ratio is a drag's from the first step on: it says nothing of this frame)
    wait_until(lambda: tab.page.evaluate(LIVE_STATE)["shown"] > before["shown"], 30, "the step's frame")
    got = tab.page.evaluate(LIVE_STATE)
    assert got["ratio"] == pytest.approx(MOTION_PIXELS)
    assert got["scaling"] == "pixelated", got["scaling"]  # scaled up to the canvas without filtering
    # the batch applied at once and a frame after it showed it (its markers' vertex data, not the old)
    assert got["dragging"] and got["shown"] == before["shown"] + got["applied"] - before["applied"], got | {"url": ""}
    assert got["unshown"] == before["unshown"], got | {"url": ""}
    lay = scene.layout_for(sec)
    err = class_colour_errors(tab, sec, lay, got["url"], got["ratio"])
    assert err and max(err.values()) <= 25, err

    held["on"] = False  # the drag's end: the exact section at the same value
    tab.page.evaluate(FRAMES_JS)
    s.live_set("x_cg", lo)
    assert s.live_wait(120)
    assert s.section_source == f"exact x_cg {lo:.6g}", s.section_source
    wait_until(lambda: not tab.page.evaluate(LIVE_STATE)["dragging"], 30, "the drag's end in the page")
    wait_until(lambda: tab.page.evaluate(LIVE_STATE)["ratio"] == pytest.approx(1.0), 30, "a full frame")
    tab.wait_rendered(30)
    # the exact step's batch was first shown by a frame at the drag's ratio (no resize), its
    # markers in their classes' colours; the full-ratio frames came after it
    frames = tab.page.evaluate("() => window.__aeFrames")
    first = next((i for i, f in enumerate(frames) if f["shown"] > frames[0]["shown0"]), None)
    assert first is not None, [{k: v for k, v in f.items() if k != "url"} for f in frames]
    assert frames[first]["settling"] and frames[first]["ratio"] == pytest.approx(MOTION_PIXELS), frames[first]["ratio"]
    assert frames[first]["url"], "the frame's pixels"
    err = class_colour_errors(tab, s.section, lay, frames[first]["url"], frames[first]["ratio"])
    assert err and max(err.values()) <= 25, err
    full = [i for i, f in enumerate(frames) if f["ratio"] == pytest.approx(1.0)]
    assert full and min(full) > first and not frames[min(full)]["settling"]
    got = tab.page.evaluate(LIVE_STATE)
    assert got["scaling"] == "auto", got["scaling"]
    err = class_colour_errors(tab, s.section, lay, got["url"], got["ratio"])
    assert err and max(err.values()) <= 25, err
