"""Controls carry their own unit: the T-38's JSBSim FCS defines its surfaces only as normalised
positions (-1..1; data/jsbsim/T38.json), so its elevator, aileron and rudder are shown and stored
as numbers without a unit, never as radians turned into degrees.  The f16's are angles."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from aeset.engine import load_aircraft  # noqa: E402
from aeset.engine.compute import AxisSpec, SectionSpec, compute  # noqa: E402
from aeset.engine.units import DEG  # noqa: E402

T38 = load_aircraft("jsbsim:T38")


def cli(*args):
    out = subprocess.run([sys.executable, "-m", "aeset.engine.cli", "trim", "--aircraft", "jsbsim:T38", "--system",
                          *args], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_the_aircraft_says_which_controls_are_normalised():
    assert T38.normalised_controls == ("elevator", "aileron", "rudder")
    assert [T38.control_unit(c) for c in ("elevator", "aileron", "rudder", "throttle")] == ["1", "1", "1", "1"]
    f16 = load_aircraft("jsbsim:f16")
    assert [f16.control_unit(c) for c in ("elevator", "aileron", "rudder", "throttle")] == ["rad", "rad", "rad", "1"]


def test_cli_prints_normalised_surfaces_without_degrees_and_json_names_the_unit():
    base = ("full", "--altitude-m", "5000", "--atmosphere", "jsbsim", "--mach", "0.6", "--set", "gamma=0",
            "--set", "turn_rate=0", "--set", "beta=0")
    data = json.loads(cli(*base, "--json"))
    assert data["control_units"] == {"elevator": "1", "aileron": "1", "rudder": "1", "throttle": "1"}
    de = data["controls"]["elevator"]
    assert -1.0 < de < 0.583 and de != 0.0
    text = cli(*base)
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("elevator ="))
    assert "deg" not in line
    assert float(line.split("=")[1]) == pytest.approx(de, abs=1e-6)   # the value itself, not x 57.3
    margins = next(ln for ln in text.splitlines() if ln.startswith("control margins"))
    assert "deg" not in margins


def test_a_saturated_normalised_surface_is_reported_without_degrees():
    text = cli("reduced", "--altitude-m", "5000", "--atmosphere", "jsbsim", "--mach", "0.6", "--set", "alpha=5",
               "--set", "beta=20", "--set", "omega_v=0")
    status = next(ln for ln in text.splitlines() if ln.startswith("status"))
    assert "rudder" in status and "beyond its max of 1 " in status and "deg" not in status.split("rudder")[1]


def test_section_stores_the_units_and_the_explorer_shows_them():
    from aeset.app.figures import point_html
    from aeset.app.line_figures import line_controls_figure

    spec = SectionSpec("jsbsim:T38", "reduced", ("alpha", "beta", "omega_v"),
                       (AxisSpec("alpha", 2 * DEG, 12 * DEG, 4), AxisSpec("beta", -4 * DEG, 4 * DEG, 3)),
                       fixed=(("omega_v", 0.0),), altitude=5000.0, mach=0.6, atmosphere="jsbsim")
    sec = compute(spec, boundaries=False)
    assert sec.attrs["control_units"] == ["1", "1", "1"]
    idx = tuple(int(i) for i in np.argwhere(sec.attainable)[0])
    page = point_html(sec, idx)
    de = float(sec["u"][idx][0])
    row = page[page.index("<td>elevator</td>"):]
    row = row[:row.index("</tr>")]
    assert f"{de:.4g}" in row and "deg" not in row and f"{de / DEG:.4g}" not in row
    line_spec = SectionSpec("jsbsim:T38", "reduced", ("alpha", "beta", "omega_v"),
                            (AxisSpec("alpha", 2 * DEG, 12 * DEG, 6),), fixed=(("beta", 0.0), ("omega_v", 0.0)),
                            altitude=5000.0, mach=0.6, atmosphere="jsbsim")
    line = compute(line_spec, boundaries=False)
    fig = line_controls_figure(line)
    titles = [a.title.text for a in (fig.layout.yaxis,)]
    assert titles == ["control (normalised)"]
    elev = next(t for t in fig.data if t.name == "elevator")
    ok = np.isfinite(line["u"][:, 0])
    assert np.allclose(np.asarray(elev.y, dtype=float)[ok], line["u"][ok, 0], rtol=0, atol=1e-12)
    assert math.isfinite(float(np.nanmax(np.abs(line["u"][:, 0])))) and np.nanmax(np.abs(line["u"][:, 0])) < 1.0
