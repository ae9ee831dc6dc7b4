"""A computed section: a labelled dataset over 1, 2 or 3 maneuver-parameter axes.

1 axis is a line, 2 a section, 3 a stack of sections.  Like an xarray Dataset: axes (dims
with coordinate values and units), per-point data variables, and attrs with provenance.
``Section.save`` writes HDF5 that plain h5py reads and that netCDF4 readers (xarray with the
h5netcdf engine) open as it is: the layout is in ``engine/layout.py`` and docs/file-layout.md.
Saving is atomic (temporary file, then rename).  ``to_xarray`` / ``from_xarray`` convert.
"""
from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import layout
from .errors import AesetError
from .layout import VARIABLES
from .safe_io import atomic_write
from .section_checks import USERBLOCK, SectionSchemaError, check_file_shapes, check_section, seal, verify_file
from .stability import CLASS_NAMES, StabilityClass, classify
from .status import LIMITED_STATUSES, STATUS_NAMES, Status, describe, hard_stop

FORMAT = layout.FORMAT
FORMAT_V1 = "aeset-section/1"  # axes under /axes, complex as HDF5 compound: read, never written


def _boundaries_io():
    """The reader/writer of the boundary groups (imported late: it imports the boundary code)."""
    from . import curves

    return curves


class SectionFileError(AesetError):
    """A section file is missing, truncated, corrupted or of another format."""


@dataclass
class Axis:
    name: str
    values: np.ndarray
    units: str

    def __post_init__(self):
        self.values = np.asarray(self.values, dtype=float)


@dataclass
class Section:
    axes: list[Axis]
    states: tuple[str, ...]
    controls: tuple[str, ...]
    data: dict[str, np.ndarray]
    attrs: dict = field(default_factory=dict)
    # further equilibria found at a grid point besides the stored one: list of dicts
    # {"index": [i, j], "x": [...], "u": [...], "stability": code}
    alternates: list = field(default_factory=list)
    events: list = field(default_factory=list)
    # located boundary curves (2-D sections; boundaries.Curve) and level surfaces (stacks; dicts),
    # in the file's groups /curves and /surfaces (see engine/curves.py)
    curves: list = field(default_factory=list)
    surfaces: list = field(default_factory=list)
    # a line's branch by pseudo-arclength continuation (continuation.Branch; group /branch), or None
    branch: object = None
    # in memory only (never written): every converged solution (x, u), flat in grid order, NaN where
    # the point did not converge; a warm start (engine/warm.py) seeds from it, saturated points too
    seeds: np.ndarray | None = field(default=None, repr=False, compare=False)
    # in memory only, with ``seeds`` for a warm-started section: (P, k, k) the inverse Newton Jacobians
    # the solutions were found with, NaN where none; the next warm start steps with them (engine/reuse.py)
    jacobian_inverses: np.ndarray | None = field(default=None, repr=False, compare=False)
    # in memory only, for a section warm-started from one that differs in one flight-condition or fixed
    # value: how its solutions moved from that one's, with the sections before it (engine/predictor.py);
    # the next warm start extrapolates its seeds along them
    seed_slope: dict | None = field(default=None, repr=False, compare=False)
    # in memory only, for a live drag step: its failed front points and their neighbours' solutions
    # at their last try (engine/front.py); the next drag step leaves out those nothing changed for
    front_tries: dict | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.values.size for a in self.axes)

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "eigenvalues":
            self.complete_eigenvalues()
        return self.data[name]

    def complete_eigenvalues(self, index: tuple[int, ...] | None = None) -> None:
        """A live drag step's section (``attrs["point_analysis"]`` 0) holds the eigenvalues only of the
        points whose class needed them (``engine/inertia.py``); the others, eig of the stored A, are
        computed here when they are first read (all of them, or only the point ``index``: a clicked
        point during a drag), and before the section is written."""
        if self.attrs.get("point_analysis", 1) or "eigenvalues" not in self.data or "A" not in self.data:
            return
        ev, A = self.data["eigenvalues"], self.data["A"]
        if index is not None:
            idx = tuple(int(i) for i in index)
            if bool(self.attainable[idx]) and np.any(np.isnan(ev[idx])) and np.all(np.isfinite(A[idx])):
                ev[idx] = np.linalg.eigvals(A[idx])
            return
        missing = self.attainable & np.any(np.isnan(ev), axis=-1) & np.all(np.isfinite(A), axis=(-2, -1))
        if np.any(missing):
            ev[missing] = np.linalg.eigvals(A[missing])

    def eigenvalues_at(self, index: tuple[int, ...]) -> np.ndarray:
        """The eigenvalues at one grid point (computed there alone if a drag step skipped them)."""
        self.complete_eigenvalues(index)
        return self.data["eigenvalues"][tuple(int(i) for i in index)]

    @property
    def attainable(self) -> np.ndarray:
        return self.data["status"] == Status.ATTAINABLE

    def reason(self, index: tuple[int, ...]) -> str:
        """One line for the grid point: its class if attainable, else why not (``status.describe``)."""
        idx = tuple(int(i) for i in index)
        names = self.states + self.controls
        k, side = int(self.data["limit"][idx]), int(self.data["limit_side"][idx])
        extra = {}
        lo, hi = self.attrs.get("region_lower"), self.attrs.get("region_upper")
        if k >= 0 and lo is not None and hi is not None:
            # the side from the value (files made before trim._mark_limit placed a value exactly on
            # its max on the min side)
            side = 1 if float(self.data["limit_value"][idx]) > 0.5 * (lo[k] + hi[k]) else -1
            tol = float((self.attrs.get("options") or {}).get("residual_tol", 1e-9))
            res = self.data["residual_norm"][idx] if "residual_norm" in self.data else np.nan
            extra = dict(bound=float((hi if side > 0 else lo)[k]), hard=hard_stop(names[k], side),
                         converged=bool(res <= tol) if np.isfinite(res) else None)
        if k >= 0:
            extra["si_unit"] = self.units[k]
        return describe(names, int(self.data["status"][idx]), k, side, float(self.data["limit_value"][idx]),
                        int(self.data["stability"][idx]), **extra)

    def counts(self) -> dict:
        st = self.data["status"]
        cl = self.data["stability"]
        return {
            "points": int(st.size),
            "by_status": {s.key: int(np.sum(st == s)) for s in Status},
            "by_class": {c.label: int(np.sum(cl == c)) for c in StabilityClass.classes()},
            "alternates": len(self.alternates),
            "on_table_kink": int(np.sum(self.data["nonsmooth"] > 0)),
            "class_differs_across_kink": int(np.sum(self.data["nonsmooth"] == 2)),
        }

    def limiting_variable(self) -> np.ndarray:
        """Names of the limiting variable per point ('' where none), as an object array."""
        names = np.array([""] + list(self.states + self.controls), dtype=object)
        return names[self.data["limit"].astype(int) + 1]

    def point(self, index: tuple[int, ...]) -> dict:
        """Everything stored at one grid point, with the axis coordinates."""
        out = {a.name: float(a.values[i]) for a, i in zip(self.axes, index)}
        self.complete_eigenvalues(index)
        for k in VARIABLES:
            out[k] = self.data[k][tuple(index)]
        return out

    # -- files and xarray -------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the section (layout ``aeset-section/2``, see ``engine/layout.py``) atomically."""
        import h5py

        path = Path(path)
        buf = io.BytesIO()  # built in memory: see safe_io for why libhdf5 never writes to the disk
        with h5py.File(buf, "w", userblock_size=USERBLOCK) as f:  # the user block holds the checksum
            self._write(f)
            _boundaries_io().write(f, self)
            f.attrs["complete"] = 1  # written last: a file without it was cut short
        seal(buf.getbuffer())
        return atomic_write(path, buf.getbuffer())

    def _write(self, f) -> None:
        self.complete_eigenvalues()
        for k, v in self._file_attrs().items():
            f.attrs[k] = v
        axes = [(a.name, a.values, a.units, {"long_name": a.name}) for a in self.axes]
        scales = layout.write_coords(f, axes, self.states, self.controls, *self._element_units())
        for name in VARIABLES:
            layout.create_variable(f, name, self.axis_names, self.shape, scales, self.states, self.controls,
                                   data=self.data[name])

    def _element_units(self):
        from .equations import UNITS

        su = self.attrs.get("state_units") or [UNITS.get(s, "1") for s in self.states]
        cu = self.attrs.get("control_units") or [UNITS.get(c, "1") for c in self.controls]
        return su, cu

    @property
    def units(self) -> list[str]:
        """The SI unit of each state, then each control ("1" for a surface given as a normalised
        position: the aircraft's own, ``Aircraft.control_unit``)."""
        su, cu = self._element_units()
        return list(su) + list(cu)

    def unit_of(self, name: str) -> str:
        """The SI unit of a state or control of this section (for ``units.display_value``)."""
        return self.units[(self.states + self.controls).index(name)]

    def _file_attrs(self) -> dict:
        out = {"format": layout.FORMAT, "Conventions": layout.CONVENTIONS,
               "axis_names": json.dumps(list(self.axis_names))}
        out.update({k: layout.encode_attr(v) for k, v in self.attrs.items()})
        out.update({"state_names": json.dumps(list(self.states)), "control_names": json.dumps(list(self.controls)),
                    "class_names": json.dumps(list(CLASS_NAMES)), "status_names": json.dumps(list(STATUS_NAMES)),
                    "alternates": json.dumps(self.alternates), "events": json.dumps(self.events)})
        return out

    @classmethod
    def load(cls, path: str | Path) -> "Section":
        import h5py

        path = Path(path)
        if not path.is_file():
            raise SectionFileError(f"{path}: no such section file")
        try:
            sealed = verify_file(path)  # before HDF5 parses anything
            with h5py.File(path, "r") as f:
                return cls._read(f, path, sealed=sealed)
        except SectionSchemaError as e:
            raise SectionFileError(f"{path}: invalid section file: {e}") from None
        except SectionFileError:
            raise
        except Exception as e:  # h5py raises OSError/KeyError/ValueError on damaged files
            raise SectionFileError(f"{path}: unreadable section file ({type(e).__name__}: {e})") from None

    @classmethod
    def _read(cls, f, path, *, sealed: bool) -> "Section":
        """Validate (section_checks) and read an open file; SectionFileError names the file and the fault."""
        fmt = f.attrs.get("format")
        if fmt not in (layout.FORMAT, FORMAT_V1) or int(f.attrs.get("complete", 0)) != 1:
            raise SectionFileError(f"{path}: not a complete {layout.FORMAT} file")
        where = "axes/" if fmt == FORMAT_V1 else ""
        missing = [k for k in VARIABLES if k not in f]
        if set(missing) - set(layout.POINT_ANALYSIS):
            raise SectionFileError(f"{path}: missing variable {missing[0]!r} (written by an older aeset?)")
        present = [k for k in VARIABLES if k in f]
        if not sealed and any(f[k].fletcher32 for k in present):
            # written with checksums, so it must carry its digest: a flipped bit in the user block's
            # mark must not switch the check off
            raise SectionFileError(f"{path}: checksum missing: the file changed after it was written")
        try:
            names = json.loads(f.attrs["axis_names"])
            check_file_shapes(f, names, VARIABLES, where)  # before anything large is read
            axes = [Axis(n, f[where + n][()], layout.si_units(str(f[where + n].attrs["units"]))) for n in names]
            if fmt == FORMAT_V1:
                data = {k: f[k][()] for k in present}
            else:
                data = {k: layout.from_disk(k, f[k][()]) for k in present}
            sec = cls._from_parts(axes, dict(f.attrs), data)
            check_section(sec)
            _boundaries_io().read(f, sec)
            if missing:
                _derive_point_analysis(sec)
        except SectionSchemaError as e:
            raise SectionFileError(f"{path}: invalid section file: {e}") from None
        return sec

    @classmethod
    def _from_parts(cls, axes, file_attrs: dict, data: dict) -> "Section":
        """A section from its axes, its file attributes (as stored) and its variables."""
        fa = {k: layout.decode_attr(v) for k, v in file_attrs.items()}
        skip = {"format", "Conventions", "axis_names", "state_names", "control_names", "class_names",
                "status_names", "alternates", "events", "complete"}
        return cls(axes=axes, states=tuple(fa["state_names"]), controls=tuple(fa["control_names"]), data=data,
                   attrs={k: v for k, v in fa.items() if k not in skip},
                   alternates=fa["alternates"], events=fa["events"])

    def to_xarray(self):
        """An ``xarray.Dataset`` with the file's dimensions, coordinates and attributes, but with
        eigenvalues and eigenvectors complex (in memory xarray holds complex; files cannot)."""
        import xarray as xr

        self.complete_eigenvalues()
        coords = {a.name: ((a.name,), a.values, {"units": layout.cf_units(a.units), "long_name": a.name})
                  for a in self.axes}
        coords.update(layout.label_coords(self.states, self.controls, *self._element_units()))
        coords.pop("part")
        data_vars = {}
        for name, (trail, dtype, _, _) in VARIABLES.items():
            attrs = layout.variable_attrs(name, self.states, self.controls)
            attrs.pop("coordinates", None)
            data_vars[name] = (self.axis_names + trail, np.asarray(self.data[name], dtype=dtype), attrs)
        return xr.Dataset(data_vars, coords=coords, attrs=self._file_attrs())

    @classmethod
    def from_xarray(cls, ds) -> "Section":
        """A section from ``to_xarray()``'s dataset or from ``xarray.open_dataset(<section file>)``."""
        names = layout.decode_attr(ds.attrs["axis_names"])
        axes = [Axis(n, ds[n].values, layout.si_units(str(ds[n].attrs.get("units", "1")))) for n in names]
        data = {}
        for name, (_, dtype, _, _) in VARIABLES.items():
            v = ds[name]
            arr = v.transpose(*[d for d in layout.variable_dims(name, tuple(names)) if d in v.dims]).values
            if dtype is complex and "part" in v.dims:
                arr = layout.from_disk(name, arr)
            data[name] = np.asarray(arr, dtype=dtype)
        return cls._from_parts(axes, dict(ds.attrs), data)


def _derive_point_analysis(sec: Section) -> None:
    """A file written before aeset stored mode names: name them from the stored eigenvectors (the
    same rule); the levels need the dynamics, so they are marked not assessed and the attrs say so."""
    from .handling import NOT_ASSESSED
    from .modes import name_modes

    codes, P = name_modes(sec.data["eigenvectors"], sec.states, sec.data["x"][..., sec.states.index("alpha")])
    sec.data["mode_name"], sec.data["participation"] = codes, P
    for k in ("hq_short_period", "hq_dutch_roll"):
        sec.data[k] = np.full(sec.shape, NOT_ASSESSED, dtype=np.int8)
    sec.attrs["hq_levels"] = "not in this file (written before aeset stored them): recompute the section"


def check_invariants(sec: Section, *, residual_tol: float = 1e-9, lower=None, upper=None) -> list[str]:
    """Consistency of a section; returns a list of violations (empty when sound).

    Stored class = fresh classification of the stored eigenvalues; eigenvalues = eig(A);
    attainable => residual <= tol and (given the region) x, u strictly inside X and U;
    unattainable => NaN x, u and a reason.
    """
    problems = []
    st = sec["status"]
    att = sec.attainable
    ev = sec["eigenvalues"]
    if np.any(att):
        fresh = classify(ev[att])
        if not np.array_equal(fresh, sec["stability"][att]):
            problems.append(f"{int(np.sum(fresh != sec['stability'][att]))} stored classes differ from a fresh classification")
        A = sec["A"][att]
        w = np.linalg.eigvals(A)
        # every stored eigenvalue has a fresh one nearby and vice versa (same A: rounding only)
        d = np.abs(w[..., :, None] - ev[att][..., None, :])
        scale = np.maximum(1.0, np.abs(ev[att]))
        if not (np.all(d.min(axis=-2) <= 1e-8 * scale) and np.all(d.min(axis=-1) <= 1e-8 * scale)):
            problems.append("stored eigenvalues differ from eig(stored A)")
        if np.any(~(sec["residual_norm"][att] <= residual_tol)):
            problems.append(f"attainable points with residual above {residual_tol}")
        z = np.concatenate([sec["x"][att], sec["u"][att]], axis=-1)
        if lower is not None and not np.all((z > lower) & (z < upper)):
            problems.append("attainable points on or outside the region X x U")
        if np.any(~np.isfinite(z)):
            problems.append("attainable points with non-finite x or u")
    un = ~att
    if np.any(un):
        if not (np.all(np.isnan(sec["x"][un])) and np.all(np.isnan(sec["u"][un]))):
            problems.append("unattainable points with x or u not NaN")
        if np.any(sec["stability"][un] != StabilityClass.NOT_CLASSIFIED):
            problems.append("unattainable points with a stability class")
        reason_ok = ~np.isin(st[un], LIMITED_STATUSES) | (sec["limit"][un] >= 0)
        if not np.all(reason_ok):
            problems.append("unattainable points without a reason (saturated/outside without a limiting variable)")
    return problems
