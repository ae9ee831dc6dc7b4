"""Every built-in aircraft's preset: its bundled section matches a fresh computation, so the data and the
code that made it are still the product's.  (The JSBSim presets: tests/test_presets_fresh_jsbsim.py, a file of their own so that the two
test processes can run them side by side.)"""
import pytest

from aeset.engine.presets import PRESETS

from conftest import assert_bundled_matches_fresh

NAMES = [n for n in PRESETS if not PRESETS[n].spec.aircraft.startswith("jsbsim:")]


@pytest.mark.parametrize("name", NAMES)
def test_bundled_matches_fresh_computation(name):
    assert_bundled_matches_fresh(name)
