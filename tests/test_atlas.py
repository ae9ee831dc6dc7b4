"""Atlases: sweeps of a section spec over the envelope, their file (xarray opens it), CLI and errors."""
import json
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from aeset.engine.atlas import Atlas, AtlasSpec, Sweep, validate_atlas
from aeset.engine.atlas_run import assemble, run_atlas, task_path
from aeset.engine.cache import SectionCache
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.errors import SpecError
from aeset.engine.layout import VARIABLES
from aeset.engine.lines import compute_line
from aeset.engine.units import DEG

from conftest import assert_section_sound

RED = ("alpha", "beta", "omega_v")
def _stable(attrs):
    """A task's attributes without those that differ between any two runs (creation time, timings)."""
    return {k: v for k, v in attrs.items() if k != "created" and not k.endswith("_seconds")}


def small_base(n_alpha=9, n_beta=7, aircraft="f16-sl"):
    return SectionSpec(aircraft, "reduced", RED, (AxisSpec("alpha", -10 * DEG, 40 * DEG, n_alpha),
                                                  AxisSpec("beta", -20 * DEG, 20 * DEG, n_beta)),
                       fixed=(("omega_v", 30 * DEG),))


def assert_atlases_equal(a_path, b_path):
    """Same sweeps, axes, every variable bit for bit, and every task's attributes but its timings."""
    a, b = Atlas(a_path), Atlas(b_path)
    assert a.spec == b.spec and a.shape == b.shape
    for k in VARIABLES:
        assert np.array_equal(a.read(k), b.read(k), equal_nan=True), k
    for idx in np.ndindex(a.shape):
        sa, sb = a.section(idx), b.section(idx)
        assert _stable(sa.attrs) == _stable(sb.attrs)
        assert sa.alternates == sb.alternates and sa.events == sb.events
        assert [c.label for c in sa.curves] == [c.label for c in sb.curves]
        assert all(np.array_equal(c.points, d.points) for c, d in zip(sa.curves, sb.curves))
        assert (sa.branch is None) == (sb.branch is None)


@pytest.fixture(scope="module")
def serial_atlas(tmp_path_factory):
    d = tmp_path_factory.mktemp("atlas")
    atlas = AtlasSpec(small_base(), (Sweep("mach", (0.3, 0.5)), Sweep("x_cg", (0.30, 0.35, 0.40))))
    cache = SectionCache(d / "cache")
    run = run_atlas(atlas, cache, serial=True)
    assert (run.tasks, run.computed, run.from_cache) == (6, 6, 0)
    return atlas, cache, assemble(atlas, cache, d / "atlas.h5")


def test_each_task_is_the_section_of_its_own_spec(serial_atlas):
    atlas, _, path = serial_atlas
    at = Atlas(path)
    for idx, spec in atlas.tasks():
        assert spec.mach == atlas.sweeps[0].values[idx[0]] and spec.x_cg == atlas.sweeps[1].values[idx[1]]
        sec = at.section(idx)
        assert_section_sound(sec)
        fresh = compute(spec)  # deterministic: the same computation gives the same bits
        for k in VARIABLES:
            assert np.array_equal(sec[k], fresh[k], equal_nan=True), (idx, k)
        assert sec.attrs["spec"] == spec.to_dict() and sec.attrs["x_cg"] == spec.x_cg
        # the boundary curves came through the atlas file as a section file keeps them
        assert [c.label for c in sec.curves] == [c.label for c in fresh.curves] and fresh.curves
        assert all(np.array_equal(c.points, d.points) for c, d in zip(sec.curves, fresh.curves))
    # x_cg moves the trim elevator (the pitching moment changes with the cg): the sweep is real
    u = at.read("u")
    att = np.all(np.isfinite(u[0, :, :, :, 0]), axis=0)
    assert att.sum() > 10 and np.median(np.abs(u[0, 0, :, :, 0][att] - u[0, 2, :, :, 0][att])) > 0.1 * DEG


def test_atlas_file_opens_with_xarray(serial_atlas):
    atlas, _, path = serial_atlas
    at = Atlas(path)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds["status"].dims == ("mach", "x_cg", "alpha", "beta")
        assert ds["A"].dims == ("mach", "x_cg", "alpha", "beta", "state", "wrt_state")
        assert list(ds["x_cg"].values) == [0.30, 0.35, 0.40] and ds["mach"].attrs["units"] == "1"
        one = ds.sel(mach=0.5, x_cg=0.35)
        sec = at.section((1, 1))
        assert np.array_equal(one["x"].values, sec["x"], equal_nan=True)
        ev = one["eigenvalues"].sel(part="real").values + 1j * one["eigenvalues"].sel(part="imag").values
        assert np.array_equal(ev, sec["eigenvalues"], equal_nan=True)
        assert json.loads(str(one["section_attrs"].values))["condition"]["mach"] == 0.5
        assert ds.attrs["format"] == "aeset-atlas/2"


def test_rerun_is_served_from_the_cache(serial_atlas, tmp_path):
    atlas, cache, path = serial_atlas
    run = run_atlas(atlas, cache, serial=True)
    assert (run.computed, run.from_cache) == (0, 6)
    # a task removed from the cache since (another process's eviction) is computed again when assembling
    victim = task_path(cache, atlas.task_spec((1, 2)), False)
    victim.unlink()
    assert_atlases_equal(assemble(atlas, cache, tmp_path / "again.h5"), path)
    assert victim.is_file()
    # one more x_cg value: only its two tasks are computed
    more = replace(atlas, sweeps=(atlas.sweeps[0], Sweep("x_cg", (0.30, 0.35, 0.40, 0.45))))
    run = run_atlas(more, cache, serial=True)
    assert (run.computed, run.from_cache) == (2, 6)


def test_sweeps_of_mass_rotor_configuration_and_a_fixed_parameter():
    base = SectionSpec("f16-sl", "full", ("V", "turn_rate", "gamma", "beta"),
                       (AxisSpec("turn_rate", -10 * DEG, 10 * DEG, 5), AxisSpec("gamma", -10 * DEG, 10 * DEG, 4)),
                       fixed=(("beta", 0.0),), altitude=3000.0, mach=0.45)
    atlas = AtlasSpec(base, (Sweep("mass", (8000.0, 10000.0)), Sweep("h_x", (0.0, 216.9)),
                             Sweep("configuration", ("f16-sl", "f16")), Sweep("beta", (0.0, 2 * DEG))))
    validate_atlas(atlas)
    idx = (1, 1, 1, 1)
    spec = atlas.task_spec(idx)
    assert (spec.mass, spec.h_x, spec.aircraft, spec.fixed_dict["beta"]) == (10000.0, 216.9, "f16", 2 * DEG)
    # a heavier aircraft needs more lift at the same speed and flight path: |alpha| grows, on the
    # upright branch (alpha > 0) and on the inverted one (alpha < 0) alike
    light, heavy = compute(atlas.task_spec((0, 0, 0, 0))), compute(atlas.task_spec((1, 0, 0, 0)))
    both = light.attainable & heavy.attainable
    assert both.sum() > 5
    assert np.all(np.abs(heavy["x"][..., 3][both]) > np.abs(light["x"][..., 3][both]) + 1e-3)
    assert heavy.attrs["mass"] == 10000.0


def test_line_atlas_keeps_events(tmp_path):
    base = SectionSpec("f16-sl", "reduced", RED, (AxisSpec("omega_v", 0.0, 250 * DEG, 26),),
                       fixed=(("alpha", 10 * DEG), ("beta", 0.0)))
    atlas = AtlasSpec(base, (Sweep("alpha", (8 * DEG, 10 * DEG)),))
    cache = SectionCache(tmp_path / "cache")
    run_atlas(atlas, cache, serial=True)
    at = Atlas(assemble(atlas, cache, tmp_path / "lines.h5"))
    sec = at.section((1,))
    fresh = compute_line(atlas.task_spec((1,)))
    assert sec.events == fresh.events and any(e["type"] == "hopf" for e in sec.events)
    assert sec.branch is not None and np.array_equal(sec.branch.value, fresh.branch.value)


@pytest.mark.parametrize("sweeps,word", [
    ((Sweep("alpha", (0.1, 0.2)),), "already an axis"),
    ((Sweep("gamma", (0.1, 0.2)),), "cannot sweep"),
    ((Sweep("mach", (0.3, 0.3)),), "repeat"),
    ((Sweep("mach", (0.3, 0.9)),), "task at mach = 0.9"),
    ((Sweep("x_cg", (0.3, 1.5)),), "x_cg"),
    ((Sweep("configuration", ("f16-sl", "no-such-plane")),), "unknown aircraft"),
    ((), "at least one swept dimension"),
])
def test_atlas_spec_errors(sweeps, word):
    with pytest.raises(Exception) as e:
        validate_atlas(AtlasSpec(small_base(), sweeps))
    assert word in str(e.value) and "\n" not in str(e.value)


def test_full_system_mach_sweep_with_fixed_speed_is_refused():
    base = SectionSpec("f16-sl", "full", ("V", "turn_rate", "gamma", "beta"),
                       (AxisSpec("turn_rate", -0.1, 0.1, 3), AxisSpec("gamma", -0.1, 0.1, 3)),
                       fixed=(("V", 150.0), ("beta", 0.0)))
    with pytest.raises(SpecError, match="changes nothing"):
        validate_atlas(AtlasSpec(base, (Sweep("mach", (0.3, 0.4)),)))


def _cli(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "aeset.engine.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def test_cli_atlas_serial_info_and_errors(tmp_path, serial_atlas):
    _, _, reference = serial_atlas
    env = dict(os.environ, AESET_CACHE=str(tmp_path / "cache"))
    out = tmp_path / "cli.h5"
    p = _cli("atlas", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=-10:40:9",
             "--axis", "beta=-20:20:7", "--set", "omega_v=30", "--over", "mach=0.3,0.5",
             "--over", "x_cg=0.30:0.40:3", "--serial", "-o", str(out), "--json", env=env)
    assert p.returncode == 0, p.stderr
    run = json.loads(p.stdout)["run"]
    assert (run["tasks"], run["computed"]) == (6, 6)
    assert_atlases_equal(out, reference)
    other = tmp_path / "other.h5"
    _cli("atlas", "--preset", "f16-fig6a", "--over", "mach=0.3,0.5", "--serial", "-o", str(other), env=env)
    again = _cli("atlas", "--preset", "f16-fig6a", "--over", "mach=0.3,0.4", "--serial", "-o", str(other),
                 "--json", env=env)
    assert json.loads(again.stdout)["run"]["computed"] == 1  # another atlas on that file: not "up to date"
    p = _cli("atlas", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=-10:40:9",
             "--axis", "beta=-20:20:7", "--set", "omega_v=30", "--over", "mach=0.3,0.5",
             "--over", "x_cg=0.30:0.40:3", "--serial", "-o", str(tmp_path / "cli2.h5"), "--json", env=env)
    assert json.loads(p.stdout)["run"]["from_cache"] == 6
    p = _cli("atlas", "--aircraft", "f16-sl", "--system", "reduced", "--axis", "alpha=-10:40:9",
             "--axis", "beta=-20:20:7", "--set", "omega_v=30", "--over", "mach=0.3,0.5",
             "--over", "x_cg=0.30:0.40:3", "--serial", "-o", str(tmp_path / "cli2.h5"), env=env)
    assert "is up to date" in p.stdout
    info = json.loads(_cli("info", str(out), "--json", env=env).stdout)
    assert info["kind"] == "atlas" and [s["name"] for s in info["sweeps"]] == ["mach", "x_cg"]
    assert info["points"] == 6 * 9 * 7 and sum(info["counts"]["by_status"].values()) == info["points"]
    text = _cli("info", str(out), env=env).stdout
    assert "swept x_cg: 0.3, 0.35, 0.4 (3 values)" in text
    for bad, word in ((["--over", "mach=0.3:0.2:3"], "START < STOP"), (["--over", "weight=3"], "cannot sweep"),
                      (["--over", "mach=0.3,0.5", "--serial", "--workers", "2"], "--serial"),
                      (["--over", "altitude_ft=0:80000:3"], "altitude")):
        p = _cli("atlas", "--preset", "f16-fig6a", *bad, "-o", str(tmp_path / "bad.h5"), env=env)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and word in p.stderr, (bad, p.stderr)


def test_atlas_written_before_the_mode_analysis_still_opens(serial_atlas, tmp_path):
    import shutil

    import h5py

    from aeset.engine.layout import POINT_ANALYSIS
    from aeset.engine.section_checks import seal

    _, _, path = serial_atlas
    old = tmp_path / "old.h5"
    shutil.copy(path, old)
    with h5py.File(old, "a") as f:
        for k in POINT_ANALYSIS:
            del f[k]
    image = bytearray(old.read_bytes())
    seal(image)  # edited after it was written: sealed again, as aeset would have written it
    old.write_bytes(image)
    new, back = Atlas(path).section((1, 2)), Atlas(old).section((1, 2))
    # the mode names are derived from the stored eigenvectors by the same rule; the levels need the
    # dynamics, so they are marked not assessed
    assert np.array_equal(back["mode_name"], new["mode_name"])
    assert np.allclose(back["participation"], new["participation"], equal_nan=True)
    assert "recompute" in back.attrs["hq_levels"]
    assert np.array_equal(back["x"], new["x"], equal_nan=True)



def test_prepare_worker_imports_what_a_task_imports_lazily():
    """prepare_worker (run on every Dask worker before its tasks) imports h5py and the boundary and
    curve code, which a task otherwise imports on its first save, and loads each aircraft named."""
    script = ("import json, sys\nfrom aeset.engine.atlas_run import prepare_worker\n"
              "mods = ('h5py', 'aeset.engine.curves', 'aeset.engine.boundaries')\n"
              "before = [m in sys.modules for m in mods]\n"
              "a = prepare_worker(['f16-sl', 'f16'], [])\n"
              "print(json.dumps([before, [m in sys.modules for m in mods], a['fingerprints']]))")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    before, after, fingerprints = json.loads(p.stdout)
    assert before == [False] * 3 and after == [True] * 3
    from aeset.engine.aircraft import load_aircraft

    assert fingerprints == {n: load_aircraft(n).fingerprint for n in ("f16-sl", "f16")}
