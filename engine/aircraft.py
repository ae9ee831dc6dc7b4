"""Aircraft as data: ``data/aircraft/<name>/aircraft.json`` plus one build-up function.

The file holds geometry, mass and inertia, control limits, the data's validity (the state
region X) and the coefficient tables, with a ``units`` block; ``model`` names the build-up
in ``aeset.engine.models`` that turns the tables into body-axis coefficients, ``engine`` the
thrust model and its parameters.  docs/aircraft-format.md describes every field; the loader
checks the file against engine/aircraft.schema.json (``check_schema``), then validates shapes,
units and ranges once and converts to SI and radians; an error names the file and the field
in one line.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .aircraft_checks import check_folder_size, check_physical, read_json
from .errors import AircraftDataError, SpecError
from .units import DEG, UNIT_KINDS

FORMAT = "aeset-aircraft/1"
DATA_DIR = Path(os.environ.get("AESET_DATA", Path(__file__).resolve().parent.parent / "data"))
AIRCRAFT_DIR = DATA_DIR / "aircraft"

CONTROL_NAMES = ("elevator", "aileron", "rudder", "throttle")


class DataDoc:
    """A parsed aircraft file with validated accessors; every error names file and field."""

    def __init__(self, path: Path, doc: dict, interpolation: str = "linear"):
        self.path = path
        self.doc = doc
        self.interpolation = interpolation  # how every table built by ``lookup`` is read

    def fail(self, fld: str, problem: str) -> AircraftDataError:
        return AircraftDataError(f"{self.path}: field {fld}: {problem}")

    def get(self, dotted: str) -> Any:
        node: Any = self.doc
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                raise self.fail(dotted, "missing")
            node = node[part]
        return node

    def number(self, dotted: str, *, positive: bool = False) -> float:
        v = self.get(dotted)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(dotted, f"expected a number, got {type(v).__name__}")
        if not math.isfinite(v):
            raise self.fail(dotted, "not finite (NaN or infinity)")
        if positive and v <= 0:
            raise self.fail(dotted, f"must be positive, got {v}")
        return float(v)

    def interval(self, dotted: str) -> tuple[float, float]:
        v = self.get(dotted)
        if not (isinstance(v, list) and len(v) == 2):
            raise self.fail(dotted, "expected [min, max]")
        lo, hi = v
        for x in (lo, hi):
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise self.fail(dotted, "expected two finite numbers [min, max]")
        if not lo < hi:
            raise self.fail(dotted, f"min {lo} is not below max {hi}")
        return float(lo), float(hi)

    def unit(self, kind: str) -> float:
        name = self.get(f"units.{kind}")
        table = UNIT_KINDS[kind]
        if name not in table:
            raise self.fail(f"units.{kind}", f"unknown unit {name!r}; known: {', '.join(table)}")
        return table[name]

    def breakpoints(self, name: str) -> np.ndarray:
        fld = f"breakpoints.{name}"
        v = self.get(fld)
        arr = self._array(fld, v)
        if arr.ndim != 1 or arr.size < 2:
            raise self.fail(fld, "expected a list of at least two numbers")
        if not np.all(np.diff(arr) > 0):
            raise self.fail(fld, "breakpoints are not strictly increasing")
        return arr

    def table(self, name: str, axes: tuple[str, ...]) -> tuple[list[np.ndarray], np.ndarray]:
        """The table ``tables.<name>`` on the named breakpoint axes, shape checked."""
        fld = f"tables.{name}"
        t = self.get(fld)
        got = tuple(self.get(f"{fld}.axes"))
        if got != tuple(axes):
            raise self.fail(f"{fld}.axes", f"expected {list(axes)}, got {list(got)}")
        bps = [self.breakpoints(a) for a in axes]
        data = self._array(f"{fld}.data", t.get("data"))
        shape = tuple(b.size for b in bps)
        if data.shape != shape:
            raise self.fail(f"{fld}.data", f"shape {data.shape} does not match axes {list(axes)} of shape {shape}")
        return bps, data

    def lookup(self, name: str, axes: tuple[str, ...] | str):
        """``tables.<name>`` as a validated table on the named axes (one name or a tuple), read with
        the document's interpolation."""
        from .tables import make_table

        return make_table(*self.table(name, (axes,) if isinstance(axes, str) else tuple(axes)),
                          self.interpolation)

    def _array(self, fld: str, v: Any) -> np.ndarray:
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise self.fail(fld, "not a rectangular array of numbers") from None
        if arr.dtype == object or arr.size == 0:
            raise self.fail(fld, "not a rectangular array of numbers")
        if not np.all(np.isfinite(arr)):
            raise self.fail(fld, "contains NaN or infinity")
        return arr


@dataclass(frozen=True)
class Aircraft:
    """One airframe, SI and radians throughout.

    Inertia enters as [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]]; ``h_x`` is the engine
    rotor angular momentum along body x (kg m^2/s).  ``x_cg`` and ``x_cg_ref`` are
    fractions of cbar, positive aft.  Controls are (elevator, aileron, rudder, throttle);
    surface limits in radians, throttle 0..1.
    """

    name: str
    label: str
    caveat: str
    path: Path
    fingerprint: str
    S: float
    b: float
    cbar: float
    mass: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    h_x: float
    x_cg_ref: float
    x_cg: float
    control_min: np.ndarray
    control_max: np.ndarray
    alpha_range: tuple[float, float]
    beta_range: tuple[float, float]
    mach_range: tuple[float, float]
    rate_max: float
    model: Any = field(repr=False)
    interpolation: str = "linear"
    choices: tuple[tuple[str, str], ...] = ()  # non-default modelling choices (choices.json)

    normalised_controls: tuple[str, ...] = ()  # controls set as normalised positions (-1..1), not angles

    def control_unit(self, name: str) -> str:
        """The SI unit of a control's values: "rad" for a surface angle, "1" for the throttle and for
        a surface given as a normalised position (the T-38's JSBSim FCS defines no angles)."""
        from .equations import UNITS

        return "1" if name in self.normalised_controls else UNITS[name]

    def units_of(self, names) -> list[str]:
        """The SI unit of each state or control of ``names``."""
        from .equations import UNITS

        return [self.control_unit(n) if n in ("elevator", "aileron", "rudder", "throttle") else UNITS[n] for n in names]

    @property
    def thrustless(self) -> bool:
        """No thrust and nothing else the throttle moves (a glider without airbrake)."""
        return bool(getattr(self.model, "thrustless", False))

    def with_x_cg(self, x_cg: float) -> "Aircraft":
        if not (math.isfinite(x_cg) and 0.0 < x_cg < 1.0):
            raise AircraftDataError(f"x_cg must be a fraction of cbar between 0 and 1, got {x_cg}")
        return dataclasses.replace(self, x_cg=float(x_cg))

    def with_mass(self, mass: float) -> "Aircraft":
        """The same airframe at another mass (kg); the inertia tensor is kept as the data give it."""
        if not (math.isfinite(mass) and mass > 0.0):
            raise AircraftDataError(f"mass must be a positive number of kg, got {mass}")
        return dataclasses.replace(self, mass=float(mass))

    def with_rotor_momentum(self, h_x: float) -> "Aircraft":
        return dataclasses.replace(self, h_x=float(h_x))

    def coefficients(self, alpha, beta, p, q, r, V, elevator, aileron, rudder, mach):
        """Body-axis CX, CY, CZ, Cl, Cm, Cn about the cg at ``x_cg``; arrays (N,), SI inputs."""
        return self.model.coefficients(alpha, beta, p, q, r, V, elevator, aileron, rudder, mach,
                                       self.x_cg - self.x_cg_ref)

    def thrust(self, altitude, mach, throttle):
        """Thrust (N) along body x through the cg, steady state (engine power = commanded)."""
        return self.model.thrust(altitude, mach, throttle)

    def describe(self) -> dict:
        return {"name": self.name, "label": self.label, "caveat": self.caveat,
                "fingerprint": self.fingerprint, "x_cg": self.x_cg, "h_x": self.h_x,
                "interpolation": self.interpolation, "choices": dict(self.choices)}


def aircraft_dirs(extra: list[Path] | tuple[Path, ...] = ()) -> list[Path]:
    """Folders searched for aircraft, user folders first."""
    return [Path(p) for p in extra] + [AIRCRAFT_DIR]


def available_aircraft(extra: list[Path] | tuple[Path, ...] = ()) -> dict[str, Path]:
    found: dict[str, Path] = {}
    for d in aircraft_dirs(extra):
        if d.is_dir():
            for sub in sorted(d.iterdir()):
                if (sub / "aircraft.json").is_file() and sub.name not in found:
                    found[sub.name] = sub
    return found


def fingerprint(folder: Path) -> str:
    """sha256 over the names and bytes of every file in the aircraft folder."""
    h = hashlib.sha256()
    for f in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(f.relative_to(folder)).encode())
        h.update(b"\0")
        with open(f, "rb") as fh:  # in chunks: a huge stray file costs time, not memory
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
        h.update(b"\0")
    return h.hexdigest()[:16]


def aircraft_folder(name_or_path: str | Path, extra_dirs: list[Path] | tuple[Path, ...] = ()) -> Path:
    """The folder of an aircraft given by name (user folders first, then data/aircraft) or by folder path."""
    p = Path(name_or_path)
    if (p / "aircraft.json").is_file():
        folder = p
    else:
        known = available_aircraft(extra_dirs)
        if str(name_or_path) not in known:
            raise AircraftDataError(
                f"unknown aircraft {str(name_or_path)!r}; known: {', '.join(sorted(known)) or 'none'}")
        folder = known[str(name_or_path)]
    return folder


def load_aircraft(name_or_path: str | Path, *, extra_dirs: list[Path] | tuple[Path, ...] = (),
                  interpolation: str = "linear", choices=None) -> Aircraft:
    """Load and validate an aircraft by name (searched in user folders, then data/aircraft) or folder path.

    ``interpolation`` is how its tables are read (``tables.INTERPOLATIONS``); ``choices`` maps a
    modelling choice of its choices.json to one of its options (``choices.py``).
    ``jsbsim:NAME`` (a model of the installed jsbsim package) and ``jsbsim:PATH.xml`` load JSBSim
    models (their tables clamp at the ends as JSBSim's do; ``interpolation`` reads them in between).
    """
    from .tables import check_interpolation

    if str(name_or_path).startswith("jsbsim:"):
        from .jsbsim.aircraft import load_jsbsim

        if choices:
            raise SpecError(f"{name_or_path}: JSBSim models have no modelling choices (choices.json)")
        return load_jsbsim(str(name_or_path), check_interpolation(interpolation))
    return _load_folder(aircraft_folder(name_or_path, extra_dirs), check_interpolation(interpolation), choices)


def check_schema(d: DataDoc) -> None:
    """The file against the aircraft format (engine/aircraft.schema.json, docs/aircraft-format.md):
    every field present, of its type, no unknown field; one line naming the file and the field."""
    from .schema import first_problem, load_schema

    found = first_problem(d.doc, load_schema())
    if found is not None:
        raise d.fail(found[0] or "(top level)", found[1])


_CACHE: dict[tuple, Aircraft] = {}


def _load_folder(folder: Path, interpolation: str = "linear", choices=None) -> Aircraft:
    from . import choices as choice_files

    check_folder_size(folder)  # before the fingerprint reads it all
    fp = fingerprint(folder)
    menu = choice_files.read_choices(folder)
    selected = choice_files.normalise(menu, choices)
    key = (str(folder.resolve()), fp, interpolation, selected)
    if key in _CACHE:
        return _CACHE[key]
    path = folder / "aircraft.json"
    doc = read_json(path)  # size, encoding, nesting and number bounds: aircraft_checks
    if not isinstance(doc, dict):
        raise AircraftDataError(f"{path}: expected a JSON object at the top level")
    d = DataDoc(path, choice_files.apply(doc, menu, selected, path), interpolation)
    check_schema(d)
    if d.get("format") != FORMAT:
        raise d.fail("format", f"expected {FORMAT!r}")
    from . import models  # the registry of build-up functions

    model_name = d.get("model")
    if model_name not in models.MODELS:
        raise d.fail("model", f"unknown build-up {model_name!r}; known: {', '.join(models.MODELS)}")
    length, area, mass_u = d.unit("length"), d.unit("area"), d.unit("mass")
    inertia, hmom, angle, rate = d.unit("inertia"), d.unit("angular_momentum"), d.unit("angle"), d.unit("rate")
    d.unit("force")
    geometry = {k: d.number(f"geometry.{k}", positive=True) * (area if k == "S" else length)
                for k in ("S", "b", "cbar")}
    lim = []
    for c in CONTROL_NAMES:
        lo, hi = d.interval(f"limits.{c}")
        scale = 1.0 if c == "throttle" else angle
        lim.append((lo * scale, hi * scale))
    a_lo, a_hi = d.interval("validity.alpha")
    b_lo, b_hi = d.interval("validity.beta")
    model = models.MODELS[model_name](d, geometry)
    name = d.get("name")
    if not isinstance(name, str) or not name:
        raise d.fail("name", "expected a non-empty string")
    ac = Aircraft(
        name=name,
        label=str(d.get("label")),
        caveat=str(d.get("caveat")),
        path=folder,
        fingerprint=fp,
        S=geometry["S"], b=geometry["b"], cbar=geometry["cbar"],
        mass=d.number("mass.mass", positive=True) * mass_u,
        Ixx=d.number("mass.Ixx", positive=True) * inertia,
        Iyy=d.number("mass.Iyy", positive=True) * inertia,
        Izz=d.number("mass.Izz", positive=True) * inertia,
        Ixz=d.number("mass.Ixz") * inertia,
        h_x=d.number("mass.h_x") * hmom,
        x_cg_ref=d.number("reference.x_cg_ref"),
        x_cg=d.number("reference.x_cg"),
        control_min=np.array([lo for lo, _ in lim]),
        control_max=np.array([hi for _, hi in lim]),
        alpha_range=(a_lo * angle, a_hi * angle),
        beta_range=(b_lo * angle, b_hi * angle),
        mach_range=d.interval("validity.mach"),
        rate_max=d.number("validity.rate_max", positive=True) * rate,
        model=model,
        interpolation=interpolation,
        choices=selected,
    )
    check_physical(d, ac)
    _CACHE[key] = ac
    return ac


__all__ = ["Aircraft", "CONTROL_NAMES", "DataDoc", "aircraft_folder", "available_aircraft", "load_aircraft",
           "fingerprint", "DEG"]
