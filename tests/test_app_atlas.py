"""The explorer opens an atlas and scrubs its swept dimensions with sliders: a real in-process
``Explorer`` on a free port, driven through a real websocket client (the browser's protocol).

Every slider step shows the atlas's precomputed section for that index (no computation: no job
runs), with the form set to its flight condition; a clicked point stays selected across steps
with its own spectrum; lines and exports work on an atlas section as on any other.
"""

import numpy as np

from aeset.app.serve import ATLASES_DIR
from aeset.engine.atlas import Atlas
from aeset.engine.units import DEG
from conftest import wait_until

NAME = "f16-envelope"


def test_slider_steps_show_the_precomputed_sections(tab):
    client, s = tab
    assert NAME in s.panel.h_atlas.options
    from viser import _messages

    # as the browser's dropdown does (the folder is labelled "Atlas" too)
    client.send(_messages.GuiUpdateMessage(client.gui_uuid("Atlas", "GuiDropdownMessage"), {"value": NAME}))
    wait_until(lambda: s.atlas is not None and s.section is not None and "atlas" in s.section.attrs)
    at = Atlas(ATLASES_DIR / f"{NAME}.h5")
    wait_until(lambda: all(s.atlas.loaded(idx) for idx in np.ndindex(at.shape)), 60)  # read into memory by a job
    assert s.wait(60)
    assert [h.label for h in s.panel.atlas_sliders] == ["mach", "altitude"]
    assert [h.max for h in s.panel.atlas_sliders] == [4, 2]
    for dim, k in ((0, 1), (0, 4), (1, 2), (0, 2), (1, 0)):
        client.send(_messages.GuiUpdateMessage(client.gui_uuid(["mach", "altitude"][dim], "GuiSliderMessage"),
                                               {"value": k}))
        want = list(s.atlas_index) if s.atlas_index else [0, 0]
        want[dim] = k
        wait_until(lambda: s.atlas_index == tuple(want))
        with s.lock:  # the step runs under the tab's lock: once it is free, the step is fully shown
            pass
        assert not s.busy()  # precomputed: nothing is computed for a step
        fresh = at.section(tuple(want))
        for key in ("status", "stability", "x", "eigenvalues"):
            assert np.array_equal(s.section[key], fresh[key], equal_nan=True), key
        mach, alt = at.sweep_values["mach"][want[0]], at.sweep_values["altitude"][want[1]]
        form = s.panel.read(strict=False)
        assert (form.mach, form.altitude) == (mach, alt)  # the form says which section this is
        assert f"mach = {mach:.4g}" in s.message and f"mach {mach:.4g}" in s.section.attrs["title"]


def test_a_point_follows_the_steps_and_lines_and_exports_work(tab):
    client, s = tab
    s.open_atlas(NAME)
    assert s.wait(60)
    sec = s.section
    i, j = np.argwhere(sec.attainable)[len(np.argwhere(sec.attainable)) // 2]
    s.click_point(int(i), int(j))
    s.step_atlas(0, 3)  # Mach 0.5
    assert s.selected == (i, j)  # the same grid point, in the new section
    ev = s.figure("spectrum")
    assert ev is not None
    new = s.section
    assert new.attrs["condition"]["mach"] == 0.5
    if new.attainable[i, j]:  # its spectrum is the new section's, not the old one's
        xs = np.asarray(ev.data[0].x, dtype=float)
        assert np.allclose(np.sort(xs), np.sort(new["eigenvalues"][i, j].real), atol=1e-9)
    # a line through the point is computed at the atlas section's own flight condition
    s.click_point(int(i), int(j))
    s.compute_line_along("alpha")
    assert s.wait(120)
    line = s.line
    assert line is not None and line.attrs["condition"]["mach"] == 0.5
    assert np.isclose(line.attrs["fixed"]["beta"], float(new.axes[1].values[j]))
    assert np.isclose(line.axes[0].values[0], -20 * DEG)
    msg = s.export_h5()
    assert msg.startswith("sent ") and s.last_download[1] > 10_000
    assert s.open_atlas("(none)") == "atlas closed" and s.panel.atlas_sliders == []
    assert "unknown atlas" in s.open_atlas("no-such-atlas")


def test_stability_map_is_made_on_export_for_the_atlas_point_shown(tab):
    """A slider step no longer builds the stability map (only exports use it); the export builds
    it then, for the section shown at that moment, under that section's identity."""
    from aeset.app import figures

    _, s = tab
    s.open_atlas(NAME)
    assert s.wait(60)
    at = Atlas(ATLASES_DIR / f"{NAME}.h5")
    for (dim, k), idx in (((0, 3), (3, 0)), ((1, 2), (3, 2))):
        s.step_atlas(dim, k)
        from aeset.app.chain import Later

        ident, fig = s.chain._figures["stability map"]
        assert isinstance(fig, Later)  # the step did not build it
        assert s.export_figure("stability map", "html").startswith("sent ")
        name, data = s.last_download[0], s.last_download_data.decode()
        got_ident, got = s.chain.figure("stability map")
        assert got_ident == ident == s.chain.identity("section") and name.endswith(f"_{ident.stem()}.html")
        mach, alt = at.sweep_values["mach"][idx[0]], at.sweep_values["altitude"][idx[1]]
        assert ident.condition == f"H {alt:g} m, M {mach:g}"
        want = figures.stability_map_figure(at.section(idx), 0)
        other = figures.stability_map_figure(at.section((0, 0)), 0)
        assert [(t.name, list(t.x), list(t.y)) for t in got.data] == [(t.name, list(t.x), list(t.y)) for t in want.data]
        assert [(t.name, list(t.x)) for t in got.data] != [(t.name, list(t.x)) for t in other.data]
        assert f"mach {mach:.4g}" in got.layout.title.text and "plotly" in data  # the HTML carries that figure


def test_scene_handles_of_one_class_share_their_type_hints(explorer):
    """The explorer makes viser's handles take their props class's type hints from one per-class
    dictionary (app/viser_hints.py; viser 1.1 evaluated them again for every new handle, the
    largest cost of an atlas step), and the hints still drive viser's casts of assigned values."""
    import typing

    scene = explorer.server.scene
    a = scene.add_point_cloud("/hints/a", points=np.zeros((2, 3)), colors=(255, 0, 0))
    b = scene.add_point_cloud("/hints/b", points=np.ones((3, 3)), colors=(0, 255, 0))
    label = scene.add_label("/hints/label", "x")
    try:
        assert a._prop_hints is b._prop_hints  # one dictionary for the class (a fresh one per handle before)
        assert a._prop_hints == typing.get_type_hints(type(a._impl.props))
        assert label._prop_hints == typing.get_type_hints(type(label._impl.props))
        assert label._prop_hints is not a._prop_hints
        a.colors = np.array([[0.5, 1.0, 0.0], [0.0, 0.2, 1.0]])  # floats in [0, 1] -> uint8 by the colors' hint
        assert a.colors.dtype == np.uint8
        assert np.array_equal(a.colors, [[127, 255, 0], [0, 51, 255]])
        assert np.array_equal(b.colors, [0, 255, 0])  # the other handle's props untouched
    finally:
        for h in (a, b, label):
            h.remove()
