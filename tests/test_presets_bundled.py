"""Every preset validates and its bundled section is sound (tests/test_presets_fresh*.py: it matches a
fresh computation)."""
import pytest

from aeset.engine.aircraft import DATA_DIR
from aeset.engine.compute import resolve_aircraft, validate_spec
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.section_checks import verify_file

from conftest import assert_section_sound

BUNDLED = DATA_DIR / "sections"


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_validates_and_bundled_file_sound(name):
    p = PRESETS[name]
    validate_spec(p.spec, resolve_aircraft(p.spec))
    sec = Section.load(BUNDLED / f"{name}.h5")
    assert_section_sound(sec)
    assert sec.attrs["spec"] == p.spec.to_dict()  # the file is of this preset, not an older one
    assert sec.attainable.any()


@pytest.mark.parametrize("name", list(PRESETS))
def test_bundled_file_carries_its_checksum(name):
    """Written by the sealing writer (scripts/make_bundled_sections.py): the SHA-256 in its user
    block matches, so a damaged shipped file is refused before libhdf5 reads it."""
    assert verify_file(BUNDLED / f"{name}.h5") is True


def test_bundled_sections_total_size():
    total = sum(f.stat().st_size for f in BUNDLED.glob("*.h5"))
    assert total < 30e6  # the budget for shipped sections
