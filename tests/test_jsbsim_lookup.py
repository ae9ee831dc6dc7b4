"""JSBSim's table lookups (engine/jsbsim/lookup.py): the cell search and the interpolation.

The fine-grid cell search must find searchsorted's cell for every key (on a breakpoint, a float
step either side of it, beyond both ends), and a table must equal multilinear interpolation of
the clamped keys (JSBSim-Team/jsbsim, src/math/FGTable.cpp: linear in each argument, end values
held), here scipy's RegularGridInterpolator, in 1 to 3 dimensions.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from aeset.engine.jsbsim.lookup import Breaks, Table

BREAKPOINTS = [
    np.radians([-10.0, -5, 0, 5, 10, 15, 20, 25, 30, 35, 40, 45]),   # the f16's alpha breakpoints
    np.array([0.0, 0.3, 0.31, 2.0]),                                  # uneven: a narrow interval
    np.array([1.0, 2.0]),                                             # one cell
]


@pytest.mark.parametrize("bp", BREAKPOINTS)
def test_cell_search_is_searchsorteds(bp):
    rng = np.random.default_rng(7)
    b = Breaks(bp)
    assert b.grid is not None   # the fine-grid path is the one tested
    keys = np.concatenate([rng.uniform(bp[0] - 1.0, bp[-1] + 1.0, 20000), bp,
                           np.nextafter(bp, -np.inf), np.nextafter(bp, np.inf)])
    i, t, clamped = b.locate(keys)
    k = np.clip(keys, bp[0], bp[-1])
    ref = np.clip(np.searchsorted(bp, k, side="right") - 1, 0, bp.size - 2)
    assert np.array_equal(i, ref)
    assert np.array_equal(t, (k - bp[ref]) / (bp[ref + 1] - bp[ref]))
    assert clamped
    i1, t1, c1 = b.locate(np.float64(bp[-1]))   # a scalar key on the last breakpoint: last cell, fraction 1
    assert (int(i1), float(t1), c1) == (bp.size - 2, 1.0, False)
    assert not b.locate(np.clip(keys, bp[0], bp[-1]))[2]


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_table_is_multilinear_of_clamped_keys(dims):
    rng = np.random.default_rng(dims)
    bps = [BREAKPOINTS[0], BREAKPOINTS[1], np.array([0.2, 0.6, 0.9, 1.2])][:dims]
    data = rng.normal(size=[b.size for b in bps])
    table = Table(bps, data)
    keys = [rng.uniform(b[0] - 0.3, b[-1] + 0.3, 5000) for b in bps]
    ref = RegularGridInterpolator(bps, data)(np.stack([np.clip(k, b[0], b[-1]) for k, b in zip(keys, bps)], axis=1))
    assert np.max(np.abs(table(*keys) - ref)) <= 1e-12 * np.max(np.abs(data))


def test_a_product_with_a_zero_factor_skips_its_table(tmp_path):
    """A factor exactly 0 over the batch (a retracted speedbrake) gives 0 without its table; any
    other value gives JSBSim's left-to-right product."""
    from aeset.engine.jsbsim.functions import Env, compile_function
    from aeset.engine.jsbsim.xml import parse

    f = tmp_path / "f.xml"
    f.write_text("<function><product><property>aero/qbar-psf</property><property>fcs/speedbrake-pos-rad</property>"
                 "<table><independentVar>aero/alpha-rad</independentVar><tableData> 0 1.5  1 -2.5 </tableData></table>"
                 "</product></function>")
    e = compile_function(parse(f))
    table = e.subs[2].table
    calls = []
    table._interpolate = lambda cells: calls.append(1) or Table._interpolate(table, cells)   # counts its lookups
    alpha, qbar = np.array([0.1, 0.5, 0.9]), np.array([100.0, 200.0, 300.0])
    zero = e(Env(3, {"aero/alpha-rad": alpha, "aero/qbar-psf": qbar, "fcs/speedbrake-pos-rad": 0.0}, {}))
    assert np.array_equal(zero, np.zeros(3)) and not calls
    out = e(Env(3, {"aero/alpha-rad": alpha, "aero/qbar-psf": qbar, "fcs/speedbrake-pos-rad": 0.7}, {}))
    assert calls and np.array_equal(out, qbar * 0.7 * (1.5 + (-2.5 - 1.5) * alpha))


def test_a_shipped_name_resolves_to_its_listed_model_and_others_are_refused():
    """``jsbsim:NAME`` finds the model directly (without reading every shipped model's file), the
    same path the listing has; a name that is not a shipped model is refused in one line."""
    from aeset.engine.jsbsim.aircraft import resolve, shipped_models
    from aeset.engine.jsbsim.xml import JSBSimError

    models = shipped_models()
    assert len(models) > 20
    for name, path in models.items():
        assert resolve("jsbsim:" + name) == (name, path)
    for bad in ("nope", "", "..", "../f16", "f16/f16"):
        with pytest.raises(JSBSimError, match="unknown JSBSim model") as e:
            resolve("jsbsim:" + bad)
        assert "\n" not in str(e.value) and "f16" in str(e.value)
