"""The explorer as a real server: an in-process ``Explorer`` (the object ``aeset-serve``
runs) on a free port, driven through a real websocket connection speaking viser's
protocol (app/wsclient.py) and through the session methods the GUI callbacks call."""
import json
import subprocess
import sys
import time

import numpy as np
import pytest

from aeset.app.wsclient import ViserClient
from aeset.app import scene
from aeset.app.chain import point_text
from aeset.engine.units import DEG

from conftest import explorer, free_port, settle, tab  # noqa: F401  (the fixtures are conftest's; re-exported for modules that import them from here)


def _plotly_xy(updates):
    fig = json.loads(updates["_plotly_json_str"])
    tr = fig["data"][0]

    def arr(v):
        if isinstance(v, dict) and "bdata" in v:  # plotly's typed-array encoding
            import base64
            return np.frombuffer(base64.b64decode(v["bdata"]), dtype=np.dtype(v["dtype"]))
        return np.asarray(v, dtype=float)
    return arr(tr["x"]), arr(tr["y"])


def test_a_section_loads_on_connect(tab):
    client, s = tab
    assert s.section is not None and len(s.section.shape) == 2
    # the browser received the class markers (one mesh per class present: all its markers'
    # triangles, see View._markers) and labels
    client.wait_for(lambda m: m["type"] == "MeshMessage" and m["name"].startswith("/aeset/L0/"))
    n_classes = len(np.unique(s.section["stability"][s.section["stability"] >= 0]))
    time.sleep(0.2)
    names = {m["name"] for m in client.find(lambda m: m["type"] == "MeshMessage")}
    assert len([n for n in names if n.startswith("/aeset/L0/")]) == n_classes
    labels = {m["props"]["text"] for m in client.find(lambda m: m["type"] == "LabelMessage")}
    assert any("(deg)" in t for t in labels)


def test_click_in_the_scene_sends_that_points_spectrum(tab):
    client, s = tab
    sec = s.section
    att = np.argwhere(sec.attainable)
    i, j = (int(v) for v in att[len(att) // 3])
    p = scene.layout_for(sec).positions(np.array([i]), np.array([j]))[0]
    uuid = s.panel.h_spectrum._impl.uuid
    n = client.count()
    # an oblique ray through the marker, as a browser click from an orbited camera
    d = np.array([0.2, 0.3, -1.0])
    client.click_scene(p - 10 * d, d)
    _, m = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid
                           and "_plotly_json_str" in m["updates"], since=n)
    x, y = _plotly_xy(m["updates"])
    ev = sec["eigenvalues"][i, j]
    # the figure carries the engine's stored eigenvalues through JSON; JSON floats
    # round-trip exactly (repr), 1e-12 relative allows for a shortest-repr encoder
    np.testing.assert_allclose(x, ev.real, rtol=1e-12, atol=0)
    np.testing.assert_allclose(y, ev.imag, rtol=1e-12, atol=0)
    # and these are eig(A) at that point, independently recomputed (LAPACK rounding)
    w = np.linalg.eigvals(sec["A"][i, j])
    assert np.max(np.min(np.abs(w[:, None] - ev[None, :]), axis=0)) < 1e-9 * max(1, np.abs(ev).max())
    assert s.selected == (i, j)
    # the status line is set after the spectrum is sent: wait for it rather than race it
    deadline = time.monotonic() + 5.0
    while "attainable" not in s.message and time.monotonic() < deadline:
        time.sleep(0.01)
    assert s.message.startswith(f"point {point_text(sec, (i, j))}: attainable, "), s.message


def test_bad_range_is_refused_through_the_websocket(tab):
    client, s = tab
    msg_uuid = s.panel.h_msg._impl.uuid
    client.set_value("Axis 1 start : stop : points", "30 : 5 : 40")
    time.sleep(0.2)  # as a browser would, after its 50 ms input throttle
    n = client.count()
    client.click_button("Compute / show")
    _, m = client.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == msg_uuid, since=n)
    assert "reversed range 30 .. 5" in m["updates"]["content"]
    assert s.error and "\n" not in s.message and "Traceback" not in s.message
    # and the error sits at the field that caused it
    slot = s.panel.errors["axis0"]
    assert slot.visible and "reversed range" in slot.content


def test_bad_choices_are_refused_in_one_line(tab):
    _, s = tab
    said = {}
    said["reversed"] = s.set_range(0, 20.0, 10.0, 40)
    said["points must be a whole number from 2 to 100, got 500"] = s.set_range(0, -10.0, 45.0, 500)
    s.select_preset("f16-fig6a")
    said["data validity"] = s.set_range(0, -10.0, 120.0, 40)  # alpha beyond the aircraft's data
    said["cannot read fixed value"] = s.set_form(fixed="omega_v: zero")
    said["unknown preset"] = s.select_preset("no-such-figure")
    said["outside the section"] = s.click_point(999, 0)
    assert "outside" in said["data validity"]
    for words, message in said.items():  # each refusal names its reason, in one line
        assert words in message and "\n" not in message and "Traceback" not in message, message
    # and the server is still serving this tab
    assert s.click_point(10, 10).startswith("point alpha ") and s.selected == (10, 10)


def test_cached_section_shows_at_once_and_new_one_computes_in_background(tab):
    _, s = tab
    msg = s.set_range(0, 0.0, 30.0, 12)
    assert msg == "computing section..." and s.busy()
    assert s.wait(20) and s.message.startswith("computed in")
    assert s.section.shape == (12, 40)
    shown = s.section
    s.set_range(0, 0.0, 30.0, 12)  # same spec again: from memory, no thread
    # shown synchronously (no job started, so not busy right after the call) and the very same
    # object: speed belongs to bench/app_latency.py, not to a timed assertion
    assert s.message.startswith("cached") and not s.busy() and s.section is shown


def test_one_tabs_computation_does_not_block_another_tabs_click(explorer, tab):
    _, a = tab
    other = ViserClient(explorer.url)
    try:
        b = explorer.wait_for_session()
        t0 = time.monotonic()
        while b is a:
            b = explorer.wait_for_session()
            assert time.monotonic() - t0 < 10
        time.sleep(0.3)
        a.set_form(aircraft="f16-sl")  # make sure tab A uses the quick model
        a.wait(20)
        assert a.set_range(0, -10.0, 45.0, 100) == "computing section..."  # ~3 s of work
        assert a.busy()
        t0 = time.perf_counter()
        msg = b.click_point(20, 20)
        dt = time.perf_counter() - t0
        assert msg.startswith("point ") and b.selected == (20, 20)
        # a click is tens of ms alone; the other tab's numpy work shares the GIL: 1 s bound
        assert dt < 1.0, f"click took {dt:.2f} s while the other tab computed"
        assert a.busy(), "the computation should still be running (test would prove nothing)"
        # a new choice supersedes the running job: the 100-point result is never shown
        assert a.set_range(0, -10.0, 45.0, 50) == "computing section..."
        assert a.cancel() == "cancelled"
        assert a.wait(20) and a.message == "cancelled" and a.section.shape[0] not in (50, 100)
    finally:
        other.close()


def test_stack_layers_and_line_through_a_point(tab):
    _, s = tab
    s.set_form(compute=False, aircraft="f16-sl", axis0="alpha", axis1="beta")
    assert s.set_stack("omega_v", 0.0, 60.0, 3) == "stack axis set"
    assert s.panel.h_fixed.value == ""  # omega_v is on the stack axis now
    msg = s.set_range(0, 0.0, 30.0, 12)
    if msg.startswith("computing"):
        assert s.wait(20)
    assert s.section.shape == (12, 40, 3), s.message
    assert s.set_layer(2) == "layer 2 highlighted" and s.layer == 2
    assert s.click_point(5, 20).startswith("point ") and s.selected == (5, 20, 2)
    assert "hidden" in s.toggle_layer(0, False)
    assert "no layer" in s.set_layer(7)
    # a line along beta through the clicked point
    s.click_point(5, 20)
    assert s.compute_line_along("beta").startswith("computing line")
    assert s.wait(20) and s.line is not None, s.message
    assert s.line.axes[0].name == "beta" and s.line.shape == (121,)
    assert dict(s.line.attrs["fixed"])["omega_v"] == pytest.approx(60 * DEG)


def test_export_sends_files(tab):
    client, s = tab
    n = client.count()
    assert s.export_h5().startswith("sent ")
    name, size = s.last_download
    assert name.endswith(".h5") and size > 10_000
    _, m = client.wait_for(lambda m: m["type"] == "FileTransferStartDownload", since=n)
    assert m["filename"] == name
    s.click_point(*np.argwhere(s.section.attainable)[0])
    assert s.export_figure("spectrum", "html").startswith("sent spectrum_")
    assert s.last_download[0].endswith(".html") and s.section.attrs["aircraft"] in s.last_download[0]
    assert "no line: trim controls figure for what is shown now" in s.export_figure("line: trim controls", "html")


def test_cli_starts_and_prints_the_url(tmp_path):
    port = free_port()
    p = subprocess.Popen([sys.executable, "-m", "aeset.app.serve", "--port", str(port), "--cache", str(tmp_path)],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        t0 = time.monotonic()
        line = ""
        while "aeset explorer:" not in line:
            line = p.stdout.readline()
            assert line or p.poll() is None, "aeset-serve exited"
            assert time.monotonic() - t0 < 120, "aeset-serve printed no URL in 120 s"  # a hang guard, not a speed bound
        assert f"http://127.0.0.1:{port}" in line
        c = ViserClient(f"http://127.0.0.1:{port}")
        c.wait_for(lambda m: m["type"] == "MeshMessage" and m["name"].startswith("/aeset/L0/"), timeout=10)
        c.close()
    finally:
        p.terminate()
        p.wait(10)


def test_png_export_through_kaleido(tab):
    """PNG export renders through kaleido with the system chromium: a real PNG of the spectrum."""
    import os
    import shutil

    if not shutil.which("chromium") and os.environ.get("CI") != "true":
        pytest.skip("PNG export needs chromium (apt-get install chromium)")
    client, s = tab
    s.click_point(*np.argwhere(s.section.attainable)[0])
    n = client.count()
    assert s.export_figure("spectrum", "png").startswith("sent spectrum_")
    name, size = s.last_download
    assert name.startswith("spectrum_") and name.endswith(".png") and size > 5_000
    _, m = client.wait_for(lambda m: m["type"] == "FileTransferStartDownload", since=n)
    assert m["filename"] == name


def test_a_line_is_marked_over_the_section_that_holds_it(tab):
    """A line preset shows its host section (the preset section whose plane holds it) and
    the line's points over it (black dots and a polyline at the line's exact coordinates);
    another section clears the line (the state chain: a new section has no line)."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.section import Section

    client, s = tab
    assert s.select_preset("f16-fig6a").startswith("bundled section")
    assert list(s.panel.h_line_axis.options) == ["along alpha", "along beta"]
    settle(client)
    n = client.count()
    s.select_preset("f16-fig7")
    assert s.wait(60) and s.line is not None, s.message
    assert s.section_source == "bundled section f16-fig6b"  # the host section, not the previous one
    assert s.panel.h_aircraft.value == "f16" and "drawn in black" in s.message
    assert list(s.panel.h_line_axis.options) == ["along alpha", "along omega_v"]
    assert s.panel.h_line_axis.value == "along omega_v"  # the line's direction
    _, pc = client.wait_for(lambda m: m["type"] == "PointCloudMessage" and m["name"] == "/aeset/line/points", since=n)
    _, ls = client.wait_for(lambda m: m["type"] == "LineSegmentsMessage" and m["name"] == "/aeset/line/path", since=n)
    line = Section.load(DATA_DIR / "sections" / "f16-fig7.h5")
    pos, att = scene.line_points(s.section, scene.layout_for(s.section), line)
    assert att.sum() == int(np.sum(line.attainable)) > 0
    # (arrays travel as binary attachments: read them from the server's handles)
    path, cloud = s.view.line_handles
    pts = np.asarray(cloud.points, dtype=float)
    assert len(pts) == att.sum() and len(np.asarray(path.points)) == att.sum() - 1  # one attainable run
    # the points sit on the line alpha = 10 deg, omega_v over the line's range, over the markers
    sec = s.section
    a = sec.axes[0].values
    x_alpha = (10 * DEG - a[0]) / (a[-1] - a[0]) * scene.EXTENT
    np.testing.assert_allclose(pts[:, 0], x_alpha, atol=1e-2)  # viser sends float16
    w = sec.axes[1].values
    om = line.axes[0].values[line.attainable]
    np.testing.assert_allclose(pts[:, 1], (om - w[0]) / (w[-1] - w[0]) * scene.EXTENT, atol=1e-2)
    assert np.all(pts[:, 2] > 0)
    assert np.all(np.asarray(cloud.colors) == 0) and np.all(np.asarray(path.colors) == 0)  # black
    assert s.figure("line: eigenvalue locus") is not None
    # another section: the line, its marks and its figures go
    settle(client)
    n = client.count()
    s.select_preset("f16-fig6a")
    for name in ("/aeset/line/points", "/aeset/line/path"):
        client.wait_for(lambda m: m["type"] == "RemoveSceneNodeMessage" and m["name"] == name, since=n)
    assert s.view.line_handles == [] and s.line is None
    assert s.figure("line: eigenvalue locus") is None and not s.panel.h_line_ev.visible
    assert list(s.panel.h_line_axis.options) == ["along alpha", "along beta"]


def test_interpolation_is_chosen_in_the_panel_with_its_meaning(tab):
    """A user picks 'Tables: pchip' through the websocket: the panel says what it means, the
    section computed is read with pchip (in its spec), and the info line names it."""
    from aeset.engine.tables import INTERPOLATIONS

    client, s = tab
    assert s.panel.h_interp.value == "linear" and "as the data are given" in s.panel.h_interp_desc.content
    client.set_value("Axis 1 start : stop : points", "5 : 15 : 6")
    client.set_value("Axis 2 start : stop : points", "-4 : 4 : 5")
    client.set_value("Tables", "pchip")
    t0 = time.monotonic()
    while "pchip" not in s.panel.h_interp_desc.content:
        assert time.monotonic() - t0 < 5, "the meaning of the choice is not shown"
        time.sleep(0.05)
    assert INTERPOLATIONS["pchip"].split(":")[0] in s.panel.h_interp_desc.content
    client.click_button("Compute / show")
    t0 = time.monotonic()
    while s.section is None or s.section.attrs["spec"].get("interpolation") != "pchip":
        assert time.monotonic() - t0 < 30, s.message
        time.sleep(0.1)
    assert s.wait(30)
    assert "pchip tables" in s.panel.h_info.content
    assert not s.section["nonsmooth"][s.section.attainable].any()  # no point on a kink with pchip
    s.select_preset("f16-fig6a")  # a preset is the data as given
    assert s.panel.h_interp.value == "linear" and "linear tables" in s.panel.h_info.content


def test_ranges_and_fixed_values_follow_the_variable(tab):
    """Issue 11.5: switching f16-sl to the full system made Axis 1 'V' with alpha's -20..90
    and Fixed 'radius = 0' (then 'radius must not be zero'); with V on an axis the title still
    said 'M 0.4'.  Each variable now brings its own default range and fixed value."""
    from aeset.app.chain import condition_text
    from aeset.app.form import DEFAULT_FIXED, DEFAULT_RANGES, axis_text

    _, s = tab
    s.set_form(compute=False, aircraft="f16-sl", system="full")
    name, rng = (h.value for h in s.panel.h_axes[0])
    assert name == "V" and rng == axis_text(*DEFAULT_RANGES["V"], 40)
    assert f"radius = {DEFAULT_FIXED['radius']:g}" in s.panel.h_fixed.value
    msg = s.set_form(range0="120 : 180 : 6", range1="-5 : 5 : 5")
    assert not s.error, msg
    assert s.wait(60) and s.section is not None and s.section.axes[0].name == "V", s.message
    assert "M 0.4" not in s.message and "M " not in condition_text(s.section)
    # the chosen aircraft's data bound the ranges: f16-sl is valid to alpha 45 deg
    s.set_form(compute=False, system="reduced")
    s.set_form(compute=False, range0="-20 : 90 : 40")
    s.set_form(compute=False, aircraft="f16")
    s.set_form(compute=False, aircraft="f16-sl")
    assert s.panel.h_axes[0][1].value == "-10 : 45 : 40"
