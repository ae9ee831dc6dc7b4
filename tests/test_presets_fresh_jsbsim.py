"""Every JSBSim aircraft's preset: its bundled section matches a fresh computation, so the data and the
code that made it are still the product's.  (The built-in aircraft's: tests/test_presets_fresh.py.)"""
import pytest

from aeset.engine.presets import PRESETS

from conftest import assert_bundled_matches_fresh

NAMES = [n for n in PRESETS if PRESETS[n].spec.aircraft.startswith("jsbsim:")]


@pytest.mark.parametrize("name", NAMES)
def test_bundled_matches_fresh_computation(name):
    assert_bundled_matches_fresh(name)
