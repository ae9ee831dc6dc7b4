import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeset.engine.aircraft import AIRCRAFT_DIR
from aeset.engine.section import check_invariants

# The longest test files first (by `pytest --durations`, 2026-12-19): the README's command runs the
# files in two pytest-xdist processes (--dist loadfile), handed out in collection order, so a long
# file collected last would run on its own at the end while the other process idles.
LONGEST_FIRST = ("test_browser.py", "test_presets_fresh_jsbsim.py", "test_atlas_dask.py", "test_presets_fresh.py",
                 "test_f18_hopf.py", "test_trim.py", "test_jsbsim.py", "test_jsbsim_prop.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))   # stable: the rest keep their order

ROOT = Path(__file__).resolve().parents[1]


def assert_section_sound(sec, residual_tol=1e-9):
    """The invariant checker, run on every section a test computes."""
    lower = np.array(sec.attrs["region_lower"])
    upper = np.array(sec.attrs["region_upper"])
    problems = check_invariants(sec, residual_tol=residual_tol, lower=lower, upper=upper)
    assert problems == [], problems


@pytest.fixture
def aircraft_copy(tmp_path):
    """A writable copy of a bundled aircraft folder: (folder, its parsed json, save function)."""

    def make(name="f16-sl", new_name=None):
        dst_root = tmp_path / "aircraft"
        dst = dst_root / (new_name or name)
        shutil.copytree(AIRCRAFT_DIR / name, dst)
        doc = json.loads((dst / "aircraft.json").read_text())

        def save(d=None, text=None):
            (dst / "aircraft.json").write_text(text if text is not None else json.dumps(d if d is not None else doc))

        return dst, doc, save

    return make


@pytest.fixture
def model_calls(monkeypatch):
    """A one-element list counting the model's evaluations (``Dynamics.f_and_load`` calls) from now on."""
    from aeset.engine import equations

    n = [0]
    f = equations.Dynamics.f_and_load

    def counted(self, *a, **k):
        n[0] += 1
        return f(self, *a, **k)
    monkeypatch.setattr(equations.Dynamics, "f_and_load", counted)
    return n


@pytest.fixture(scope="session")
def ab_section_30x24():
    """A small reduced f16-sl section (alpha -10..45 deg x beta -20..20 deg, Omega_V = 0), shared by
    the figure and scene tests."""
    from aeset.engine.compute import AxisSpec, SectionSpec, compute
    from aeset.engine.units import DEG

    return compute(SectionSpec("f16-sl", "reduced", ("alpha", "beta", "omega_v"),
                               (AxisSpec("alpha", -10 * DEG, 45 * DEG, 30), AxisSpec("beta", -20 * DEG, 20 * DEG, 24)),
                               fixed=(("omega_v", 0.0),)))


# -- a real explorer server and its tabs (the browser's protocol over a real websocket) ----------

def free_port() -> int:
    """A TCP port nothing listens on now (for an in-process Explorer or a spawned server)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(pred, timeout=30.0, what="condition", every=0.02):
    """Poll ``pred`` every ``every`` s until it holds; fail the test, naming ``what``, after ``timeout`` s."""
    import time

    t0 = time.monotonic()
    while not pred():
        assert time.monotonic() - t0 < timeout, f"timed out waiting for {what}"
        time.sleep(every)


def settle(client, quiet=0.2, timeout=10.0):
    """Wait until no message has reached ``client`` for ``quiet`` seconds (at most ``timeout``)."""
    import time

    t0 = time.monotonic()
    last = -1
    while time.monotonic() - t0 < timeout:
        n = client.count()
        if n == last:
            return
        last = n
        time.sleep(quiet)


def open_tab(explorer, timeout=20.0):
    """One browser tab: a websocket client and the session the server built for it, after its
    panel and first section arrived (so message counts a test takes see only what it caused)."""
    import time

    from aeset.app.wsclient import ViserClient

    before = set(explorer.sessions)
    client = ViserClient(explorer.url)
    wait_until(lambda: set(explorer.sessions) - before, timeout, "the server to build a session for the connection")
    session = explorer.sessions[max(set(explorer.sessions) - before)]
    client.wait_for(lambda m: m["type"] == "LabelMessage")
    settle(client)
    return client, session


@pytest.fixture(scope="module")
def explorer(tmp_path_factory):
    """An in-process ``Explorer`` (what ``aeset-serve`` runs) on a free port, one per test module."""
    from aeset.app.serve import Explorer

    ex = Explorer(port=free_port(), cache_dir=tmp_path_factory.mktemp("cache"))
    yield ex
    ex.stop()


@pytest.fixture()
def tab(explorer):
    """One browser tab on the module's explorer; its job cancelled and its socket closed after."""
    client, session = open_tab(explorer)
    yield client, session
    session.cancel()
    session.wait(10)
    client.close()


# -- a section with real alternates: two attainable trims at the same maneuver parameters ---------

def two_branch_specs():
    """The F/A-18 HARV (reduced system, M 0.4, 5 km) pulling n_z = 3.0 .. 3.1 g at n_y = -0.05 .. 0.05,
    Omega_V = 0: its lift curve peaks near alpha 47 deg and falls beyond, so each of these load
    factors is held at two angles of attack, about 37..42 deg (before the lift peak: stable) and
    51..54 deg (past it: an unstable focus).  A cold compute finds the first (continuation from a
    default guess at alpha 5 deg); warm-started from an alpha x beta section at alpha 50..58 deg on
    a grid of the same shape, the Newton seeds land on the second, and the multi-start finds the
    first again at the same grid points: both kept, one on the grid, the other in
    ``Section.alternates``.  Returns (the n_z x n_y spec, the alpha x beta warm-start spec)."""
    from aeset.engine.compute import AxisSpec, SectionSpec
    from aeset.engine.units import DEG

    nz = SectionSpec("f18-harv", "reduced", ("n_z", "n_y", "omega_v"),
                     (AxisSpec("n_z", 3.0, 3.1, 6), AxisSpec("n_y", -0.05, 0.05, 3)), fixed=(("omega_v", 0.0),),
                     title="F/A-18 HARV: n_z x n_y, two trims at each point")
    ab = SectionSpec("f18-harv", "reduced", ("alpha", "beta", "omega_v"),
                     (AxisSpec("alpha", 50 * DEG, 58 * DEG, 6), AxisSpec("beta", -1 * DEG, 1 * DEG, 3)),
                     fixed=(("omega_v", 0.0),))
    return nz, ab


@pytest.fixture(scope="session")
def two_branch_section():
    """The n_z x n_y section of ``two_branch_specs`` warm-started from the post-stall alpha x beta
    section: a computed section whose alternates are other real equilibria."""
    from aeset.engine.compute import compute

    nz, ab = two_branch_specs()
    return compute(nz, warm_start=compute(ab, boundaries=False))


# -- bundled presets -------------------------------------------------------------------------------

def assert_bundled_matches_fresh(name: str) -> None:
    """The bundled section of preset ``name`` equals a fresh computation at 200 random points."""
    from aeset.engine.aircraft import DATA_DIR
    from aeset.engine.compute import compute
    from aeset.engine.lines import compute_line
    from aeset.engine.presets import PRESETS
    from aeset.engine.section import Section

    p = PRESETS[name]
    fresh = compute_line(p.spec) if p.kind == "line" else compute(p.spec)
    old = Section.load(DATA_DIR / "sections" / f"{name}.h5")
    rng = np.random.default_rng(0)
    flat = rng.choice(old["status"].size, size=min(200, old["status"].size), replace=False)
    idx = np.unravel_index(flat, old.shape)
    assert np.array_equal(old["status"][idx], fresh["status"][idx])
    assert np.array_equal(old["stability"][idx], fresh["stability"][idx])
    att = old.attainable[idx]
    # deterministic algorithm, same data: equal to rounding (Newton converged to 1e-10 of ranges)
    assert np.allclose(old["x"][idx][att], fresh["x"][idx][att], atol=1e-8)
    assert np.allclose(old["u"][idx][att], fresh["u"][idx][att], atol=1e-8)
    assert [e["type"] for e in old.events] == [e["type"] for e in fresh.events]
