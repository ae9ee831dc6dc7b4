"""The atlas file (format ``aeset-atlas/2``): writing it from the tasks' sections, and reading it.

The layout is that of a section file (``engine/layout.py``) with the swept dimensions first:
``xarray.open_dataset(path, engine="h5netcdf")`` opens it as it is.  Each task is one HDF5 chunk
(split along its largest axis when over 8 MiB).  Like a section file it is sealed
(``engine/section_checks.py``): every variable carries HDF5's Fletcher-32 checksum and the first
``USERBLOCK`` bytes (an HDF5 user block, which HDF5 readers, h5netcdf and xarray included, skip)
hold the SHA-256 of the rest of the file.  ``Atlas`` checks the digest before libhdf5 parses a
byte, and again whenever the file changed on disk since; an ``aeset-atlas/2`` file without a
digest is refused (its mark was hit), and every section read from it passes the section checks.
Atlases of ``aeset-atlas/1`` (written before the seal) are still read.
"""
from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
from pathlib import Path

import numpy as np

from . import layout
from .equations import UNITS
from .errors import AesetError
from .layout import VARIABLES
from .section import Axis, Section, SectionFileError
from .section_checks import USERBLOCK, SectionSchemaError, check_section, seal, seal_on_disk, verify_file

FORMAT = "aeset-atlas/2"  # sealed
FORMATS_READ = ("aeset-atlas/1", FORMAT)


class AtlasFileError(SectionFileError):
    """An atlas file is missing, truncated, damaged or of another format."""


def _task_name(index) -> str:
    """The group of a task's boundary curves, surfaces or branch: /tasks/<i>_<j>..."""
    return "_".join(str(int(i)) for i in index)


def _chunks(leading: int, section_shape: tuple[int, ...], trailing: tuple[int, ...], itemsize: int):
    """One task per chunk, the section split along its largest axis while a chunk is over 8 MiB."""
    sec = list(section_shape)
    while math.prod(sec) * math.prod(trailing) * itemsize > 8 << 20 and max(sec) > 1:
        j = sec.index(max(sec))
        sec[j] = (sec[j] + 1) // 2
    return (1,) * leading + tuple(sec) + tuple(trailing)


IN_MEMORY_BYTES = 1 << 30  # atlases up to this size (uncompressed) are built in memory, as sections are


def write_atlas(path: str | Path, atlas: AtlasSpec, sections) -> Path:
    """Write the atlas file atomically from ``sections``: an iterable of (index, task key, Section)
    covering every task once, read one at a time (memory stays one section).

    Up to ``IN_MEMORY_BYTES`` the file is built in memory and written by ``safe_io.atomic_write``
    (libhdf5 never writes to the disk: see safe_io); a larger one is written by libhdf5 to a
    temporary file next to the target after checking that the disk has room for it uncompressed.
    Either way it is sealed as a section file is: the SHA-256 of the rest in its user block.
    """
    import io
    import shutil

    import h5py

    from .safe_io import WriteError, atomic_write, temp_path

    path = Path(path)
    it = iter(sections)
    try:
        first = next(it)
    except StopIteration:
        raise AesetError(f"atlas {path}: no tasks") from None
    estimate = math.prod(atlas.shape) * sum(np.asarray(v).nbytes for v in first[2].data.values())
    if estimate <= IN_MEMORY_BYTES:
        buf = io.BytesIO()
        with h5py.File(buf, "w", userblock_size=USERBLOCK) as f:  # the user block holds the checksum
            _fill(f, atlas, itertools.chain([first], it), path)
        seal(buf.getbuffer())
        return atomic_write(path, buf.getbuffer())
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        free = shutil.disk_usage(path.parent).free
    except OSError as e:
        raise WriteError(path, e) from None
    if free < estimate:
        raise AesetError(f"cannot write {path}: the atlas needs up to {estimate / 2**30:.1f} GiB, "
                         f"{free / 2**30:.1f} GiB free")
    tmp = temp_path(path)
    try:
        with h5py.File(tmp, "w", userblock_size=USERBLOCK) as f:
            _fill(f, atlas, itertools.chain([first], it), path)
        seal_on_disk(tmp)
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise WriteError(path, e) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _fill(f, atlas: AtlasSpec, sections, path) -> None:
    import h5py

    shape = atlas.shape
    lead = atlas.sweep_names
    datasets, scales, done = None, None, np.zeros(shape, dtype=bool)
    strings = {k: np.empty(shape, dtype=object) for k in ("section_attrs", "alternates", "events", "task_key")}
    for idx, key, sec in sections:
        if datasets is None:
            datasets, scales = _start_file(f, atlas, sec)
        for name, ds in datasets.items():
            ds[idx] = layout.to_disk(name, sec[name])
        strings["section_attrs"][idx] = json.dumps(sec.attrs)
        strings["alternates"][idx] = json.dumps(sec.alternates)
        strings["events"][idx] = json.dumps(sec.events)
        strings["task_key"][idx] = key
        if sec.curves or sec.surfaces or sec.branch is not None:  # boundary groups, as in a section file
            from . import curves

            curves.write(f.require_group(f"tasks/{_task_name(idx)}"), sec)
        done[idx] = True
    if not done.all():
        raise AesetError(f"atlas {path}: {int((~done).sum())} of {done.size} tasks have no section")
    for name, arr in strings.items():
        ds = f.create_dataset(name, data=arr, dtype=h5py.string_dtype())
        ds.attrs["long_name"] = {"section_attrs": "attributes of each task's section (JSON)",
                                 "alternates": "other equilibria found in each task's section (JSON)",
                                 "events": "located events of each task's line (JSON)",
                                 "task_key": "cache key of each task"}[name]
        for d, dim in enumerate(lead):
            ds.dims[d].attach_scale(scales[dim])
    f.attrs["complete"] = 1


def _start_file(f, atlas: AtlasSpec, first: Section):
    from .section import CLASS_NAMES, STATUS_NAMES

    attrs = {"format": FORMAT, "Conventions": layout.CONVENTIONS, "title": atlas.title or first.attrs.get("title", ""),
             "sweep_names": json.dumps(list(atlas.sweep_names)), "axis_names": json.dumps(list(first.axis_names)),
             "state_names": json.dumps(list(first.states)), "control_names": json.dumps(list(first.controls)),
             "class_names": json.dumps(list(CLASS_NAMES)), "status_names": json.dumps(list(STATUS_NAMES)),
             "atlas": json.dumps(atlas.to_dict()), "system": atlas.base.system,
             "engine_version": first.attrs.get("engine_version", "")}
    for k, v in attrs.items():
        f.attrs[k] = v
    axes = [(sw.name, np.array(sw.values, dtype=object if sw.categorical else float), sw.units,
             {"long_name": f"swept {sw.name}"}) for sw in atlas.sweeps]
    axes += [(a.name, a.values, a.units, {"long_name": a.name}) for a in first.axes]
    su = first.attrs.get("state_units") or [UNITS[s] for s in first.states]
    cu = first.attrs.get("control_units") or [UNITS[c] for c in first.controls]
    scales = layout.write_coords(f, axes, first.states, first.controls, su, cu)
    datasets = {}
    lead = atlas.sweep_names + first.axis_names
    for name in VARIABLES:
        trailing = np.asarray(layout.to_disk(name, first[name])).shape[len(first.shape):]
        itemsize = 1 if VARIABLES[name][1] is np.int8 else 8
        chunks = _chunks(len(atlas.sweeps), first.shape, trailing, itemsize)
        datasets[name] = layout.create_variable(f, name, lead, atlas.shape + first.shape, scales, first.states,
                                                first.controls, chunks=chunks)
    return datasets, scales


class Atlas:
    """An atlas file opened for reading: sweeps, the section axes, and any task's section on demand."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.is_file():
            raise AtlasFileError(f"{self.path}: no such atlas file")
        meta = self._checked()
        self._stat = meta.pop("stat")
        self.__dict__.update(meta)

    def _checked(self) -> dict:
        """Check the digest, then read the metadata (with the file's identity on disk as checked)."""
        import h5py

        from .atlas import AtlasSpec

        try:
            stat = _identity(self.path)
            sealed = verify_file(self.path, max_bytes=None)  # before HDF5 parses anything
            with h5py.File(self.path, "r") as f:
                fmt = f.attrs.get("format")
                if fmt not in FORMATS_READ or int(f.attrs.get("complete", 0)) != 1:
                    raise AtlasFileError(f"{self.path}: not a complete {FORMAT} file")
                if fmt == FORMAT and not sealed:  # a flipped bit in the mark must not switch the check off
                    raise AtlasFileError(f"{self.path}: checksum missing: the file changed after it was written")
                spec = AtlasSpec.from_dict(json.loads(f.attrs["atlas"]))
                sweep_values = {}
                for sw in spec.sweeps:
                    raw = f[sw.name][()]
                    sweep_values[sw.name] = [v.decode() if isinstance(v, bytes) else float(v) for v in raw]
                names = json.loads(f.attrs["axis_names"])
                return {"stat": stat, "spec": spec, "sweep_values": sweep_values,
                        "axes": [Axis(n, f[n][()], layout.si_units(str(f[n].attrs["units"]))) for n in names],
                        "states": tuple(json.loads(f.attrs["state_names"])),
                        "controls": tuple(json.loads(f.attrs["control_names"])),
                        "attrs": {k: layout.decode_attr(v) for k, v in f.attrs.items()}}
        except AtlasFileError:
            raise
        except SectionSchemaError as e:
            raise AtlasFileError(f"{self.path}: invalid atlas file: {e}") from None
        except Exception as e:
            raise AtlasFileError(f"{self.path}: unreadable atlas file ({type(e).__name__}: {e})") from None

    @contextlib.contextmanager
    def _file(self):
        """The file opened for reading; checked again first if it changed on disk since it was
        checked, when it must still hold the same atlas."""
        import h5py

        try:
            now = _identity(self.path)
        except OSError as e:
            raise AtlasFileError(f"{self.path}: unreadable atlas file ({type(e).__name__}: {e})") from None
        if now != self._stat:
            meta = self._checked()
            axes = [(a.name, a.values.tolist(), a.units) for a in meta["axes"]]
            if (meta["spec"], meta["sweep_values"], meta["states"], meta["controls"], axes) != (
                    self.spec, self.sweep_values, self.states, self.controls,
                    [(a.name, a.values.tolist(), a.units) for a in self.axes]):
                raise AtlasFileError(f"{self.path}: another atlas was written there since it was opened")
            self._stat = meta["stat"]
        try:
            with h5py.File(self.path, "r") as f:
                yield f
        except AesetError:
            raise
        except (OSError, KeyError, ValueError, TypeError) as e:  # libhdf5 on a damaged unsealed file
            raise AtlasFileError(f"{self.path}: unreadable atlas file ({type(e).__name__}: {e})") from None

    @property
    def shape(self) -> tuple[int, ...]:
        return self.spec.shape

    @property
    def sweep_names(self) -> tuple[str, ...]:
        return self.spec.sweep_names

    def section(self, index: tuple[int, ...]) -> Section:
        """The section of the task at ``index`` (one index per sweep), as ``Section.load`` gives it."""
        index = tuple(int(i) for i in index)
        if len(index) != len(self.shape) or not all(0 <= i < n for i, n in zip(index, self.shape)):
            raise AesetError(f"task index {index} is outside the atlas of shape {self.shape}")
        with self._file() as f:
            data = {k: layout.from_disk(k, f[k][index]) for k in VARIABLES if k in f}
            missing = [k for k in VARIABLES if k not in data]
            if set(missing) - set(layout.POINT_ANALYSIS):
                raise AtlasFileError(f"{self.path}: missing variable {missing[0]!r}")
            axes = [Axis(a.name, a.values.copy(), a.units) for a in self.axes]
            sec = Section(axes=axes, states=self.states, controls=self.controls, data=data,
                          attrs=json.loads(f["section_attrs"][index]),
                          alternates=json.loads(f["alternates"][index]), events=json.loads(f["events"][index]))
            group = f.get(f"tasks/{_task_name(index)}")
            if group is not None:
                from . import curves

                curves.read(group, sec)
        try:
            check_section(sec)
        except SectionSchemaError as e:
            raise AtlasFileError(f"{self.path}: invalid atlas file: task {index}: {e}") from None
        if missing:  # written before aeset stored the per-point mode analysis: as Section.load does
            from .section import _derive_point_analysis

            _derive_point_analysis(sec)
        return sec

    def read(self, name: str) -> np.ndarray:
        """One variable over the whole atlas (sweeps, then section axes, then its own dims)."""
        with self._file() as f:
            if name not in f:
                raise AtlasFileError(f"{self.path}: no variable {name!r} (written by an older aeset?)")
            return layout.from_disk(name, f[name][()])

    def task_keys(self) -> np.ndarray:
        """Each task's cache key (strings over the swept dimensions)."""
        with self._file() as f:
            keys = f["task_key"][()]
        return np.vectorize(lambda k: k.decode() if isinstance(k, bytes) else str(k), otypes=[object])(keys)

    def to_xarray(self):
        """The atlas as xarray opens the file (complex values split on ``part``)."""
        import xarray as xr

        return xr.open_dataset(self.path, engine="h5netcdf")


def _identity(path: Path) -> tuple:
    st = path.stat()
    return st.st_ino, st.st_size, st.st_mtime_ns


def is_atlas_file(path: str | Path) -> bool:
    """An atlas file (of any format this aeset reads); a damaged sealed file is not parsed (False)."""
    import h5py

    try:
        verify_file(Path(path), max_bytes=None)
        with h5py.File(path, "r") as f:
            return f.attrs.get("format") in FORMATS_READ
    except Exception:
        return False
