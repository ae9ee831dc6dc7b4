"""JSBSim aircraft in the explorer: listed apart after the built-in aircraft, with their caveat;
only the models the server was started with can be chosen (never a path a client names)."""
import html
import shutil
import time
from dataclasses import replace

import numpy as np
import pytest

from aeset.app.serve import Explorer
from aeset.app.wsclient import ViserClient
from aeset.engine.jsbsim.aircraft import shipped_models

from conftest import free_port, wait_until


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    own = tmp_path_factory.mktemp("models")
    shutil.copytree(shipped_models()["f16"].parent, own / "myf16")
    (own / "myf16" / "f16.xml").rename(own / "myf16" / "myf16.xml")
    ex = Explorer(port=free_port(), cache_dir=tmp_path_factory.mktemp("cache"), jsbsim_dirs=[own])
    client = ViserClient(ex.url)
    t0 = time.monotonic()
    while not ex.sessions:
        assert time.monotonic() - t0 < 20, "no session"
        time.sleep(0.05)
    session = next(iter(ex.sessions.values()))
    yield ex, session, own
    client.close()
    ex.stop()


def test_jsbsim_models_are_listed_after_the_builtin_aircraft(served):
    ex, session, own = served
    names = list(session.panel.h_aircraft.options)
    first_jsb = next(i for i, n in enumerate(names) if n.startswith("jsbsim:"))
    assert all(not n.startswith("jsbsim:") for n in names[:first_jsb])
    assert all(n.startswith("jsbsim:") for n in names[first_jsb:])
    assert "jsbsim:f16" in names and "jsbsim:737" in names and "f16" in names[:first_jsb]
    assert "jsbsim:p51d" not in names   # listed by `aeset aircraft` as not supported, not offered
    assert "jsbsim:c172p" in names   # a propeller aircraft
    assert f"jsbsim:{(own / 'myf16' / 'myf16.xml').resolve()}" in names   # --jsbsim-dir


def test_picking_a_jsbsim_model_shows_its_caveat(served):
    ex, session, own = served
    session.panel.h_aircraft.value = "jsbsim:f16"
    session._aircraft_changed()
    assert "JSBSim" in session.panel.h_caveat.content and "steady state" in session.panel.h_caveat.content


def test_a_jsbsim_path_the_server_does_not_offer_is_refused(served, tmp_path):
    from aeset.engine.compute import AxisSpec, SectionSpec
    from aeset.engine.errors import SpecError
    from aeset.engine.units import DEG

    other = tmp_path / "f16x" / "f16x.xml"
    shutil.copytree(shipped_models()["f16"].parent, other.parent)
    (other.parent / "f16.xml").rename(other)
    ex, session, own = served
    spec = SectionSpec(f"jsbsim:{other}", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", 0.0, 10 * DEG, 3), AxisSpec("beta", 0.0, 5 * DEG, 3)),
                       fixed=(("omega_v", 0.0),))
    with pytest.raises(SpecError, match="unknown aircraft .*pick one from the list"):
        session.request(spec)


def test_c172p_presets_show_their_bundled_sections(served):
    ex, session, own = served
    for name in ("jsbsim-c172p-vg", "jsbsim-c172p-ab"):
        assert name in session.panel.h_preset.options
        assert session.select_preset(name).startswith("bundled section")
        assert session.panel.h_aircraft.value == "jsbsim:c172p"


# -- a JSBSim aircraft's configuration (flaps, speedbrake, spoilers, gear) in the form ---------

def _spec_737(fixed):
    from aeset.engine.compute import AxisSpec, SectionSpec
    from aeset.engine.units import DEG

    return SectionSpec("jsbsim:737", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", 0.0, 10 * DEG, 4), AxisSpec("beta", -4 * DEG, 4 * DEG, 3)),
                       fixed=tuple(sorted(fixed.items())), altitude=3000.0, mach=0.35)


def test_configuration_is_set_in_the_explorer_like_on_the_command_line(served):
    """A user picks the 737 in the browser: the Configuration field appears with the levers the
    model has; the values typed there reach the computed section exactly as `--set` would
    (same trims as the engine's compute of that spec; different from the clean aircraft)."""
    from aeset.engine.compute import SectionSpec, compute

    from conftest import open_tab

    ex = served[0]
    client, session = open_tab(ex)
    try:
        config_uuid = client.gui_uuid("Configuration")
        client.set_value("Aircraft", "jsbsim:737")
        wait_until(lambda: session.panel.h_config.visible)
        # the browser is told to show the field (not only the server's handle)
        wait_until(lambda: any(m.get("uuid") == config_uuid and m.get("updates", {}).get("visible") is True
                          for m in client.find(lambda m: m["type"] == "GuiUpdateMessage")))
        desc = session.panel.h_config_desc.content
        assert all(w in desc for w in ("flaps_norm 0..1", "speedbrake 0..1", "spoilers 0..1", "gear 0..1"))
        for label, value in (("Altitude (m)", "3000"), ("Mach", "0.35"), ("Axis 1 start : stop : points", "0 : 10 : 4"),
                             ("Axis 2 start : stop : points", "-4 : 4 : 3"),
                             ("Configuration", "flaps_norm = 0.6; gear = 1")):
            client.set_value(label, value)
        wait_until(lambda: session.panel.h_config.value == "flaps_norm = 0.6; gear = 1")
        client.click_button("Compute / show")
        wait_until(lambda: session.section is not None and "flaps_norm" in session.section.attrs["spec"]["fixed"], 120)
        session.wait(60)
        sec = session.section
        spec = SectionSpec.from_dict(sec.attrs["spec"])
        assert dict(spec.fixed) == {"flaps_norm": 0.6, "gear": 1.0, "omega_v": 0.0}
        want = compute(spec, boundaries=False)
        clean = compute(_spec_737({"omega_v": 0.0}), boundaries=False)
        assert want.attainable.sum() >= 6
        np.testing.assert_allclose(sec["u"], want["u"], atol=1e-9, equal_nan=True)
        # flaps and gear move the trim: the elevator of the same points differs by > 0.5 deg
        both = want.attainable & clean.attainable
        assert np.max(np.abs(want["u"][..., 0][both] - clean["u"][..., 0][both])) > np.radians(0.5)
        # another aircraft without levers: the field goes, and the form carries none
        client.set_value("Aircraft", "f16-sl")
        wait_until(lambda: not session.panel.h_config.visible)
        assert session.panel.read().config == {} and session.panel.h_config.value == ""
    finally:
        session.cancel()
        session.wait(10)
        client.close()


def test_a_section_with_configuration_shows_it_in_the_form(served):
    """A section (or preset) whose spec carries configuration parameters writes them into the
    Configuration field, in display units (flaps in deg), and reading the form back gives the
    same spec (so Compute shows that section, not the clean aircraft's)."""
    from aeset.app.form import Form
    from aeset.engine.compute import compute
    from aeset.engine.units import DEG

    ex, session, own = served
    spec = _spec_737({"flaps_norm": 0.25, "speedbrake": 0.5, "omega_v": 0.0})
    sec = compute(spec, boundaries=False)
    session.show(sec, "a file", sync_form=True)
    p = session.panel
    assert p.h_config.visible and p.h_aircraft.value == "jsbsim:737"
    assert Form.from_spec(spec).config == {"flaps_norm": 0.25, "speedbrake": 0.5}
    assert {k.strip(): float(v) for k, v in (x.split("=") for x in p.h_config.value.split(";"))} == \
        {"flaps_norm": 0.25, "speedbrake": 0.5}
    assert "flaps_norm" not in p.h_fixed.value    # levers are not maneuver parameters
    assert p.read().to_spec() == spec
    # an angle: the A320's flaps (its FCS gives degrees) show in degrees
    session._write_form(Form.from_spec(replace(_spec_737({"flaps": 20 * DEG, "omega_v": 0.0}), aircraft="jsbsim:A320")))
    assert p.h_config.value == "flaps = 20" and "flaps 0..40 deg" in p.h_config_desc.content
    assert dict(p.read().to_spec().fixed)["flaps"] == pytest.approx(20 * DEG, rel=1e-12)


def test_bad_configuration_values_are_refused_at_their_field(served):
    from aeset.app.form import Form

    ex, session, own = served
    session._write_form(Form.from_spec(_spec_737({"omega_v": 0.0})))
    for text, words in (("flaps_norm = 1.5", "outside 0 .. 1"), ("flaps = 10", "has no parameter 'flaps'"),
                        ("gear: 1", "cannot read configuration value")):
        msg = session.set_form(config=text)
        assert words in msg and "\n" not in msg, msg
        slot = session.panel.errors["config"]
        assert slot.visible and words in html.unescape(slot.content)


def test_start_up_lists_the_models_from_the_cache_and_builds_one_when_picked(tmp_path, monkeypatch):
    """Seen: every start built all ~35 shipped models just to list them (4.2 s at load 6).  A start
    with the listing in its cache builds none and offers the same names; a model whose file changed
    is built again (its status is never taken from another file); a picked model is built then."""
    from aeset.engine.jsbsim import aircraft as jac
    from aeset.engine.jsbsim import listing

    from conftest import open_tab

    built = []

    class Counting(jac.JSBSimModel):  # the real model, counted
        def __init__(self, path, key=None):
            built.append(key)
            super().__init__(path, key)

    def fresh_process():  # what a new server process starts with: nothing built in memory
        monkeypatch.setattr(jac, "_CACHE", {})
        monkeypatch.setattr(listing, "_MEMORY", {})
        built.clear()

    monkeypatch.setattr(jac, "JSBSimModel", Counting)
    own = tmp_path / "models"
    shutil.copytree(shipped_models()["f16"].parent, own / "myf16")
    mine = own / "myf16" / "myf16.xml"
    (own / "myf16" / "f16.xml").rename(mine)
    cache = tmp_path / "cache"
    fresh_process()
    ex = Explorer(port=free_port(), cache_dir=cache, jsbsim_dirs=[own])  # an empty cache: all built, once
    names, n_models = ex.jsbsim_names, len(shipped_models()) + 1
    ex.stop()
    assert sorted(built) == sorted(list(shipped_models()) + ["myf16"]), "each model built exactly once"
    assert (cache / listing.FILE).is_file()
    fresh_process()
    ex = Explorer(port=free_port(), cache_dir=cache, jsbsim_dirs=[own])
    try:
        assert built == [] and ex.jsbsim_names == names and len(names) < n_models  # unsupported ones left out
        client, session = open_tab(ex)
        assert built == []  # a tab opens on a built-in aircraft
        client.set_value("Aircraft", "jsbsim:c172p")
        t0 = time.monotonic()
        while "JSBSim c172p" not in session.panel.h_caveat.content:
            assert time.monotonic() - t0 < 120, "the picked model's caveat never showed"
            time.sleep(0.05)
        assert built == ["c172p"]
        client.close()
    finally:
        ex.stop()
    mine.write_text(mine.read_text() + "\n<!-- changed -->\n")
    fresh_process()
    ex = Explorer(port=free_port(), cache_dir=cache, jsbsim_dirs=[own])
    try:
        assert built == ["myf16"] and ex.jsbsim_names == names
    finally:
        ex.stop()
