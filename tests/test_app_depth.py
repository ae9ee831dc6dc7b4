"""The explorer's point in depth: modes, flight figures, levels, linear model export, simulation
with its flight drawn beside the section, locus branches by mode, colouring by level.
Pure builders first, then a real server (the explorer and tab fixtures of conftest)."""
import io
import time

import numpy as np
import pytest
from scipy.io import loadmat

from aeset.app import depth, line_figures, scene
from aeset.app.style import HQ_COLORS, MODE_COLORS
from aeset.engine import FlightCondition, load_aircraft, trim
from aeset.engine.aircraft import DATA_DIR
from aeset.engine.modes import MODE_KEYS, MODE_NAMES
from aeset.engine.point import result_report, section_report
from aeset.engine.section import Section
from aeset.engine.simulate import Perturbation, simulate_result
from aeset.engine.units import DEG

COND = FlightCondition.from_mach(5000.0, 0.4)


@pytest.fixture(scope="module")
def level_f18():
    return trim(load_aircraft("f18-harv"), COND, "full", {"V": COND.V, "gamma": 0.0, "turn_rate": 0.0, "beta": 0.0})


def test_depth_html_names_modes_and_levels(level_f18):
    rep = result_report(level_f18)
    text = depth.depth_html(rep)
    for m in rep["modes"]:
        assert m["name"] in text
    for k in ("short_period", "dutch_roll"):
        assert rep["handling_qualities"][k]["level_name"] in text
    assert "MIL-F-8785C" in text and "margin to limit" in text


def test_simulation_figure_holds_the_histories(level_f18):
    sim = simulate_result(level_f18, [Perturbation(offsets=(("beta", 1 * DEG),))], duration=3.0, dt=0.05)
    fig = depth.simulation_figure(sim)
    names = [t.name for t in fig.data]
    assert names == ["alpha", "beta", "theta", "phi", "p", "q", "r", "V"] + list(sim.controls)
    beta = next(t for t in fig.data if t.name == "beta")
    assert np.allclose(np.asarray(beta.x), sim.t) and np.allclose(np.asarray(beta.y), sim.state("beta") / DEG)


def test_flight_frames_fit_the_box_and_point_the_nose_at_the_attitude(level_f18):
    """Level flight: the glyph's nose (body x in the scene) is pitched up by theta and heads along
    the path; the path fits the box."""
    from scipy.spatial.transform import Rotation

    sim = simulate_result(level_f18, [Perturbation()], duration=5.0, dt=0.1)
    pos, wxyz, scale = depth.flight_frames(sim, origin=(1.0, 2.0, 3.0), box=4.0)
    assert np.ptp(pos, axis=0).max() == pytest.approx(4.0) and np.allclose(pos.mean(axis=0)[:2], (1.0, 2.0), atol=2.1)
    nose = Rotation.from_quat(np.concatenate([wxyz[:, 1:], wxyz[:, :1]], axis=1)).apply([1.0, 0.0, 0.0])
    theta = level_f18.state["theta"]
    assert np.allclose(nose[:, 2], np.sin(theta), atol=1e-9)  # z up
    along = np.diff(pos, axis=0)
    along /= np.linalg.norm(along, axis=1)[:, None]
    horiz = nose[:-1, :2] / np.linalg.norm(nose[:-1, :2], axis=1)[:, None]
    assert np.allclose(horiz, along[:, :2], atol=1e-6)
    v, f = depth.glyph_mesh()
    assert v.shape[1] == 3 and f.max() < len(v)


def test_locus_branches_are_coloured_by_mode():
    line = Section.load(DATA_DIR / "sections" / "f18-fig5.h5")
    fig = line_figures.eigen_locus_figure(line)
    modes = [t for t in fig.data if t.legendgroup == "mode"]
    assert modes
    att = line.attainable
    total = 0
    for t in modes:
        code = MODE_NAMES.index(t.name)
        assert t.marker.color == f"rgb{MODE_COLORS[MODE_KEYS[code]]}".replace(" ", "")
        want = line["eigenvalues"][att][line["mode_name"][att] == code]
        assert sorted(np.asarray(t.x)) == pytest.approx(sorted(want.real))
        total += len(t.x)
    assert total == int(att.sum()) * line["eigenvalues"].shape[1]


def test_level_markers_count_each_level():
    sec = Section.load(DATA_DIR / "sections" / "f18-fig4a.h5")
    lay = scene.layout_for(sec)
    sets = scene.level_markers(sec, lay, "hq_dutch_roll")
    assert sum(len(m.positions) for m in sets) == int(sec.attainable.sum())
    for m in sets:
        level = int(m.key.removeprefix("level"))
        assert m.color == HQ_COLORS[level]
        assert np.all(sec["hq_dutch_roll"][tuple(m.indices.T)] == level)
    assert len({m.key for m in sets}) >= 2  # the map shows more than one level


# -- a real server ------------------------------------------------------------------------

def _attainable_point(session):
    sec = session.section
    att = np.argwhere(sec.attainable)
    return sec, tuple(int(a) for a in att[len(att) // 2])


def test_click_shows_modes_flight_figures_and_levels(tab):
    _, s = tab
    sec, idx = _attainable_point(s)
    s.click_point(*idx)
    rep = section_report(sec, idx)
    html = s.panel.h_depth.content
    assert all(m["name"] in html for m in rep["modes"])
    assert rep["handling_qualities"]["dutch_roll"]["level_name"] in html
    assert s.panel.h_lin.visible and s.panel.h_sim_go.visible


def test_export_linear_model_sends_the_points_A_and_B(tab):
    _, s = tab
    sec, idx = _attainable_point(s)
    s.click_point(*idx)
    msg = s.export_linear("mat")
    name, size = s.last_download
    assert name.endswith(".mat") and size > 0, msg
    got = loadmat(io.BytesIO(s.last_download_data))
    assert np.array_equal(got["A"], sec["A"][idx]) and np.array_equal(got["B"], sec["B"][idx])
    assert [str(np.squeeze(n)) for n in np.ravel(got["state_names"])] == list(sec.states)
    assert np.array_equal(got["C"], np.eye(len(sec.states)))


def test_simulate_from_the_point_draws_the_flight_beside_the_intact_section(tab):
    _, s = tab
    sec, idx = _attainable_point(s)
    s.click_point(*idx)
    class_handles = [h for d in s.view.layers for h in d["classes"]]
    s.simulate_point("beta +1 deg", 4.0)
    assert s.wait(60)
    fig = s.figure("simulation")
    assert fig is not None and s.panel.h_sim_fig.visible
    sim = s.last_simulation
    assert np.allclose(np.asarray(next(t for t in fig.data if t.name == "beta").y), sim.state("beta") / DEG)
    assert sim.x[0, 0, sim.states.index("beta")] - sim.x_trim[sim.states.index("beta")] == pytest.approx(1 * DEG)
    t0 = time.monotonic()
    while s.flight.played < 3:
        assert time.monotonic() - t0 < 10, "the glyph did not move"
        time.sleep(0.05)
    assert s.flight.glyph is not None
    # the section's markers are the same handles, still shown
    assert [h for d in s.view.layers for h in d["classes"]] == class_handles
    assert all(h.visible for h in class_handles)
    assert "flight" in s.view_flight()
    # another click drops the flight and the figure with it
    other = tuple(int(a) for a in np.argwhere(sec.attainable)[0])
    s.click_point(*other)
    assert s.figure("simulation") is None and s.flight.glyph is None


def test_simulation_choices_are_refused_in_one_line(tab):
    _, s = tab
    sec, idx = _attainable_point(s)
    s.click_point(*idx)
    assert "duration" in s.simulate_point("beta +1 deg", -1.0) and s.error
    assert "unknown simulation" in s.simulate_point("loop", 5.0) and s.error
    s.panel.h_sim_dur.value = "abc"
    assert "not a number" in s.simulate_point("beta +1 deg") and s.error


def test_colour_by_handling_qualities_level(tab):
    _, s = tab
    assert "coloured by Dutch-roll level" in s.set_colouring("Dutch-roll level")
    levels = s.view.level_handles["hq_dutch_roll"]
    assert levels and all(h.visible for _, h in levels)
    assert not any(h.visible for d in s.view.layers for h in d["classes"])
    assert "Level" in s.panel.h_legend.content
    s.set_colouring("stability class")
    assert all(h.visible for d in s.view.layers for h in d["classes"])
    assert not any(h.visible for _, h in levels)
    assert "colour by one of" in s.set_colouring("rainbow") and s.error
