"""JSBSim aircraft in the explorer: listed apart after the built-in aircraft, with their caveat;
only the models the server was started with can be chosen (never a path a client names)."""
import shutil
import time

import pytest

from aeset.app.serve import Explorer
from aeset.app.wsclient import ViserClient
from aeset.engine.jsbsim.aircraft import shipped_models

from conftest import free_port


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
