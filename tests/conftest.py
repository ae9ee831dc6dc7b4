import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeset.engine.aircraft import AIRCRAFT_DIR
from aeset.engine.section import check_invariants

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
    t0 = time.monotonic()
    while not (set(explorer.sessions) - before):
        assert time.monotonic() - t0 < timeout, "the server built no session for the connection"
        time.sleep(0.02)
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
