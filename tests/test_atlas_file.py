"""The atlas file is sealed as a section file is (SHA-256 in the HDF5 user block, Fletcher-32 on
every variable) and checked on open: every flipped bit is refused or harmless, and xarray still
opens the file as it is."""
import shutil

import h5py
import numpy as np
import pytest
import xarray as xr

from aeset.engine import atlas_file
from aeset.engine.atlas import Atlas, AtlasFileError, AtlasSpec, Sweep, is_atlas_file
from aeset.engine.atlas_run import assemble, run_atlas, up_to_date
from aeset.engine.cache import SectionCache
from aeset.engine.compute import AxisSpec, SectionSpec
from aeset.engine.layout import VARIABLES
from aeset.engine.section_checks import MAGIC, USERBLOCK, verify_file
from aeset.engine.units import DEG

RED = ("alpha", "beta", "omega_v")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    d = tmp_path_factory.mktemp("sealed")
    base = SectionSpec("f16-sl", "reduced", RED, (AxisSpec("alpha", -10 * DEG, 40 * DEG, 6),
                                                  AxisSpec("beta", -20 * DEG, 20 * DEG, 5)),
                       fixed=(("omega_v", 30 * DEG),))
    atlas = AtlasSpec(base, (Sweep("mach", (0.3, 0.5)),))
    cache = SectionCache(d / "cache")
    run_atlas(atlas, cache, serial=True)
    return atlas, cache, assemble(atlas, cache, d / "atlas.h5")


def content(at: Atlas):
    """Everything an Atlas gives: spec, sweeps, axes, attributes, every variable, every task."""
    out = [at.spec, at.sweep_values, at.states, at.controls, at.attrs,
           [(a.name, a.values.tolist(), a.units) for a in at.axes], at.task_keys().tolist()]
    out += [at.read(k) for k in VARIABLES]
    for idx in np.ndindex(at.shape):
        s = at.section(idx)
        out += [s.attrs, s.alternates, s.events, [(c.label, c.points) for c in s.curves]]
        out += [s.data[k] for k in VARIABLES]
    return out


def same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and (
            np.array_equal(a, b, equal_nan=a.dtype.kind in "fc") if a.dtype.kind != "O" else a.tolist() == b.tolist())
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def test_atlas_file_is_sealed_and_xarray_opens_it_as_it_is(small):
    atlas, _, path = small
    raw = path.read_bytes()
    assert raw.startswith(MAGIC) and raw[USERBLOCK:USERBLOCK + 8] == b"\x89HDF\r\n\x1a\n"
    assert verify_file(path, max_bytes=None) is True
    at = Atlas(path)
    assert at.attrs["format"] == "aeset-atlas/2" and is_atlas_file(path)
    with h5py.File(path, "r") as f:
        assert all(f[k].fletcher32 for k in VARIABLES)
    with xr.open_dataset(path, engine="h5netcdf") as ds:  # the user block is invisible to HDF5 readers
        assert ds["status"].dims == ("mach", "alpha", "beta")
        assert np.array_equal(ds["status"].values, at.read("status"))
        assert np.array_equal(ds["x"].sel(mach=0.5).values, at.section((1,))["x"], equal_nan=True)


def test_every_single_bit_flip_in_an_atlas_is_detected_or_harmless(small, tmp_path):
    """Each flip is refused (digest, its missing mark, Fletcher-32, the section checks) or leaves
    everything the reader gives unchanged; only the user block's padding after the digest line
    can be harmless, and every flip there is."""
    _, _, path = small
    orig = content(Atlas(path))
    raw = path.read_bytes()
    header = raw.index(b"\n") + 1  # 'aeset-sha256 <64 hex digits>\n'
    rng = np.random.default_rng(20261219)
    flipped = tmp_path / "flip.h5"
    outcome = {"detected": [], "harmless": [], "silent": []}
    positions = [int(p) for p in rng.integers(len(raw), size=300)] + [int(p) for p in rng.integers(USERBLOCK, size=60)]
    for pos in positions:
        b = bytearray(raw)
        b[pos] ^= 1 << int(rng.integers(8))
        flipped.write_bytes(b)
        try:
            got = content(Atlas(flipped))
        except AtlasFileError:
            outcome["detected"].append(pos)
            continue
        outcome["harmless" if same(got, orig) else "silent"].append(pos)
    assert outcome["silent"] == []
    assert all(header <= p < USERBLOCK for p in outcome["harmless"])  # the padding only
    assert all(not header <= p < USERBLOCK for p in outcome["detected"])
    assert len(outcome["detected"]) > 250 and len(outcome["harmless"]) > 20


def test_mark_hit_digest_changed_or_edited_after_the_seal_is_refused(small, tmp_path):
    atlas, cache, path = small
    raw = bytearray(path.read_bytes())
    p = tmp_path / "a.h5"
    p.write_bytes(b"\0" * len(MAGIC) + raw[len(MAGIC):])  # no mark: an HDF5 reader would still open it
    with pytest.raises(AtlasFileError, match="checksum missing"):
        Atlas(p)
    raw[len(MAGIC) + 3] ^= 0x01  # a digest character
    p.write_bytes(raw)
    with pytest.raises(AtlasFileError, match="checksum mismatch"):
        Atlas(p)
    assert not is_atlas_file(p) and not up_to_date(atlas, cache, p) and up_to_date(atlas, cache, path)
    shutil.copy(path, p)
    with h5py.File(p, "r+") as f:  # edited by plain HDF5 after it was written: the digest no longer holds
        f["x"][0, 0, 0, 0] = 1.0
    with pytest.raises(AtlasFileError, match="checksum mismatch"):
        Atlas(p)


def test_a_file_changed_after_it_was_opened_is_checked_again(small, tmp_path):
    atlas, cache, path = small
    p = tmp_path / "a.h5"
    shutil.copy(path, p)
    at = Atlas(p)
    at.section((0,))
    raw = bytearray(p.read_bytes())
    raw[-100] ^= 0x10
    p.write_bytes(raw)
    with pytest.raises(AtlasFileError, match="checksum mismatch"):
        at.section((1,))
    with pytest.raises(AtlasFileError, match="checksum mismatch"):
        at.read("x")
    # another atlas written over it (a sound file, another spec): refused, not mixed in
    other = AtlasSpec(atlas.base, (Sweep("mach", (0.3, 0.4)),))
    run_atlas(other, cache, serial=True)
    shutil.copy(path, p)
    at = Atlas(p)
    assemble(other, cache, p)
    with pytest.raises(AtlasFileError, match="another atlas"):
        at.section((1,))
    assert same(content(Atlas(p))[:1], [other])


def test_atlas_too_large_for_memory_is_sealed_on_disk(small, tmp_path, monkeypatch):
    atlas, cache, path = small
    monkeypatch.setattr(atlas_file, "IN_MEMORY_BYTES", 0)  # libhdf5 writes a temporary file, sealed after
    out = assemble(atlas, cache, tmp_path / "disk.h5")
    assert verify_file(out, max_bytes=None) is True
    assert same(content(Atlas(out)), content(Atlas(path)))
    assert [q.name for q in tmp_path.iterdir()] == ["disk.h5"]  # no temporary left


def test_unsealed_atlas_of_the_first_format_is_still_read(small, tmp_path):
    """Atlases written before the seal (aeset-atlas/1: Fletcher-32, no digest) open as before."""
    _, _, path = small
    p = tmp_path / "v1.h5"
    shutil.copy(path, p)
    with h5py.File(p, "r+") as f:
        f.attrs["format"] = "aeset-atlas/1"
    raw = bytearray(p.read_bytes())
    raw[:USERBLOCK] = b"\0" * USERBLOCK
    p.write_bytes(raw)
    assert verify_file(p, max_bytes=None) is False and is_atlas_file(p)
    old, new = content(Atlas(p)), content(Atlas(path))
    assert old[4]["format"] == "aeset-atlas/1"
    old[4].pop("format"), new[4].pop("format")
    assert same(old, new)


def test_info_on_a_damaged_atlas_does_not_call_it_a_section(small, tmp_path, capsys):
    """`aeset info` on a sealed file whose digest fails: one line calling it a damaged aeset file (the
    seal does not say which kind it is), not "invalid section file" (seen on a damaged atlas)."""
    from aeset.engine.cli import main

    _, _, path = small
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2] ^= 0x10  # a bit in the HDF5 part: the digest no longer holds
    p = tmp_path / "damaged.h5"
    p.write_bytes(raw)
    assert main(["info", str(p)]) != 0
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "damaged aeset file (a section or an atlas): checksum mismatch" in err and "section file" not in err
    assert main(["info", str(path)]) == 0  # the sound atlas is still described as one
    assert "(atlas)" in capsys.readouterr().out
