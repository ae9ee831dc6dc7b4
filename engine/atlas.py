"""Atlases: a section, stack or line spec swept over further dimensions of the flight envelope.

An ``AtlasSpec`` is a base ``SectionSpec`` and sweeps: altitude (m), mach, x_cg (fraction of
cbar), mass (kg; the inertia tensor is kept), h_x (engine rotor momentum, kg m^2/s),
configuration (aircraft data folders of the same airframe, by name) and any maneuver parameter
the base spec holds fixed.  Each grid point of the sweeps is one task: a whole section, stack or
line, computed by ``engine/atlas_run.py`` (serially or on Dask) and cached under its own cache key.

The atlas file (``aeset-atlas/2``, written and read by ``engine/atlas_file.py``, sealed as a
section file is) is the section layout of ``engine/layout.py`` with the swept dimensions first:
``xarray.open_dataset(path, engine="h5netcdf")`` opens it as it is, e.g. ``ds.status.sel(mach=0.4, altitude=5000)`` is one section.  Each task's own attributes,
alternates and events are JSON strings in the variables ``section_attrs``, ``alternates`` and
``events`` over the swept dimensions; ``task_key`` holds its cache key; its boundary curves,
surfaces or line branch are in the group ``/tasks/<i>_<j>...`` as a section file keeps them at its root.  It is written by one
process from the cached per-task files, one chunk per task, so many workers never write one file.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

from .compute import SectionSpec
from .equations import UNITS
from .errors import AesetError, SpecError

# sweepable spec fields: name -> SI units word (configuration is categorical)
CONDITIONS = {"altitude": "m", "mach": "1", "x_cg": "1", "mass": "kg", "h_x": "kg*m^2/s", "configuration": ""}
MAX_TASKS = 100_000


@dataclass(frozen=True)
class Sweep:
    """One swept dimension: its name and its values (SI floats, or aircraft names for configuration)."""

    name: str
    values: tuple

    @property
    def units(self) -> str:
        return CONDITIONS.get(self.name) if self.name in CONDITIONS else UNITS.get(self.name, "1")

    @property
    def categorical(self) -> bool:
        return self.name == "configuration"


@dataclass(frozen=True)
class AtlasSpec:
    base: SectionSpec
    sweeps: tuple[Sweep, ...]
    title: str = ""

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(s.values) for s in self.sweeps)

    @property
    def sweep_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sweeps)

    @property
    def line(self) -> bool:
        """Tasks are lines (with located events) when the base spec has one axis."""
        return len(self.base.axes) == 1

    def task_spec(self, index: tuple[int, ...]) -> SectionSpec:
        """The section spec of the task at ``index`` (one index per sweep); its title is the
        atlas's (or the base's) with the swept values."""
        where = ", ".join(f"{sw.name} {sweep_text(sw.name, sw.values[i])}" for sw, i in zip(self.sweeps, index))
        spec = replace(self.base, title=f"{self.title or self.base.title}; {where}")
        fixed = dict(spec.fixed)
        for sw, i in zip(self.sweeps, index):
            v = sw.values[i]
            if sw.name == "configuration":
                spec = replace(spec, aircraft=v)
            elif sw.name in CONDITIONS:
                spec = replace(spec, **{sw.name: float(v)})
            else:
                fixed[sw.name] = float(v)
        return replace(spec, fixed=tuple(sorted(fixed.items())))

    def tasks(self) -> list[tuple[tuple[int, ...], SectionSpec]]:
        return [(idx, self.task_spec(idx)) for idx in itertools.product(*(range(n) for n in self.shape))]

    def to_dict(self) -> dict:
        return {"base": self.base.to_dict(), "sweeps": [[s.name, list(s.values)] for s in self.sweeps],
                "title": self.title}

    @classmethod
    def from_dict(cls, d: dict) -> "AtlasSpec":
        try:
            sweeps = tuple(Sweep(str(n), tuple(v)) for n, v in d["sweeps"])
            return cls(SectionSpec.from_dict(d["base"]), sweeps, d.get("title", ""))
        except (KeyError, TypeError, ValueError) as e:
            raise SpecError(f"malformed atlas spec ({type(e).__name__}: {e})") from None


def sweep_text(name: str, value) -> str:
    """A swept value in display units: '0.4', '5000 m', '10 deg/s', '9000 kg', an aircraft name."""
    from .units import display_value

    if isinstance(value, str):
        return value
    if name in ("mass", "h_x"):
        return f"{value:.4g} {'kg' if name == 'mass' else 'kg m^2/s'}"
    shown, unit = display_value(name, float(value))
    return f"{shown:.4g}{unit}"


def validate_atlas(atlas: AtlasSpec, extra_dirs=()) -> None:
    """Raise SpecError (one line) for the first fault: in the sweeps, or in any task's spec."""
    from .compute import resolve_aircraft, validate_spec

    if not atlas.sweeps:
        raise SpecError("an atlas needs at least one swept dimension (--over NAME=START:STOP:COUNT)")
    axis_names = {a.name for a in atlas.base.axes}
    fixed = atlas.base.fixed_dict
    seen = set()
    for sw in atlas.sweeps:
        if sw.name in seen:
            raise SpecError(f"swept dimension {sw.name!r} appears twice")
        seen.add(sw.name)
        if sw.name in axis_names:
            raise SpecError(f"{sw.name!r} is already an axis of the section; sweep something else")
        if sw.name not in CONDITIONS and sw.name not in fixed:
            raise SpecError(f"cannot sweep {sw.name!r}: sweepable are {', '.join(CONDITIONS)} and the fixed "
                            f"maneuver parameters ({', '.join(fixed) or 'none'})")
        if not sw.values:
            raise SpecError(f"sweep {sw.name}: no values")
        if len(set(sw.values)) != len(sw.values):
            raise SpecError(f"sweep {sw.name}: values repeat")
        if sw.categorical:
            if not all(isinstance(v, str) and v for v in sw.values):
                raise SpecError("sweep configuration: values are aircraft names")
        elif not all(isinstance(v, (int, float)) and math.isfinite(v) for v in sw.values):
            raise SpecError(f"sweep {sw.name}: values must be finite numbers")
    if "mach" in seen and atlas.base.system == "full" and "V" in set(fixed) | axis_names:
        raise SpecError("sweeping mach changes nothing when V is given: for the full system Mach only sets V")
    n = math.prod(atlas.shape)
    if n > MAX_TASKS:
        raise SpecError(f"{n} tasks is more than the limit of {MAX_TASKS}")
    for idx, spec in atlas.tasks():
        try:
            validate_spec(spec, resolve_aircraft(spec, extra_dirs))
        except AesetError as e:
            where = ", ".join(f"{sw.name} = {sw.values[i]}" for sw, i in zip(atlas.sweeps, idx))
            raise SpecError(f"task at {where}: {e}") from None


# the file: written and read in atlas_file (imported here last, for ``from aeset.engine.atlas import Atlas``)
from .atlas_file import FORMAT, Atlas, AtlasFileError, is_atlas_file, write_atlas  # noqa: E402

__all__ = ["AtlasSpec", "Sweep", "Atlas", "AtlasFileError", "CONDITIONS", "validate_atlas", "write_atlas",
           "is_atlas_file"]
