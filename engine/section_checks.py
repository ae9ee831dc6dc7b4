"""Section files as untrusted input: validated on open, and checksummed.

``check_file_shapes`` runs on the open HDF5 file before any variable is read: the axes are
1-D, finite, strictly increasing and at most ``MAX_POINTS`` points in all, every variable's
shape is the axes' shape followed by its own dimensions (state, control, mode, part) and its
dtype is of the right kind, and the whole content is at most ``MAX_CONTENT_BYTES`` (a 200 KB
file that declared a (20, 20, 250, 250, 10) dataset once made ``aeset info`` take 1.95 GB).
``check_section`` runs on the decoded section: the attributes against ``SCHEMA`` (types,
lists of the right lengths, finite numbers), the state and control names one of the systems'
own, the codes (status, stability, limit, limit_side, nonsmooth) in range, alternates and
events well formed.  Every fault is one ``SectionFileError`` line naming the file and what.

Integrity: every variable is written with HDF5's Fletcher-32 checksum filter, and the file's
first ``USERBLOCK`` bytes (an HDF5 user block, which every HDF5 reader skips) hold the SHA-256 of
the rest of the file.  ``verify_file`` checks it before HDF5 parses a byte: a damaged file is
refused without ever reaching libhdf5 (which, given a flipped bit in a global-heap object's
size, looped for ever reading an attribute).  A file with Fletcher-32 variables but no digest
(its user block's mark was hit) is refused too; files of older aeset (no digest, no filter)
are read as before.  So every flipped bit is detected, or lies in the user block's padding and
is harmless.
"""
from __future__ import annotations

import hashlib
import json
import math

import numpy as np

from .errors import AesetError

MAX_POINTS = 200_000  # the compute limit (compute.MAX_POINTS)
MAX_CONTENT_BYTES = 2**30  # 200,000 points of the full system hold 0.4 GB
MAX_ALTERNATES = 100_000
MAX_EVENTS = 10_000
DIGEST_ATTR = "content_sha256"


class SectionSchemaError(AesetError):
    pass


def _require(ok: bool, problem: str) -> None:
    if not ok:
        raise SectionSchemaError(problem)


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_num_or_none(v) -> bool:
    return v is None or _is_num(v)


def _str_list(v, n=None) -> bool:
    return isinstance(v, list) and all(isinstance(s, str) for s in v) and (n is None or len(v) == n)


def _num_list(v, n=None) -> bool:
    return isinstance(v, list) and all(_is_num(x) for x in v) and (n is None or len(v) == n)


def _dict_of(v, value_ok) -> bool:
    return isinstance(v, dict) and all(isinstance(k, str) and value_ok(x) for k, x in v.items())


# attribute -> (check(value, n, m), what it must be); optional unless listed in REQUIRED
SCHEMA = {
    "aircraft": (lambda v, n, m: isinstance(v, str), "a string"),
    "aircraft_label": (lambda v, n, m: isinstance(v, str), "a string"),
    "aircraft_caveat": (lambda v, n, m: isinstance(v, str), "a string"),
    # older files decoded a fingerprint of digits (and one 'e') as a number: still read
    "fingerprint": (lambda v, n, m: isinstance(v, (str, int, float)) and not isinstance(v, bool), "a string"),
    "system": (lambda v, n, m: v in ("full", "reduced"), "'full' or 'reduced'"),
    "constraints": (lambda v, n, m: _str_list(v, m), "a list of one name per control"),
    "fixed": (lambda v, n, m: _dict_of(v, _is_num), "an object of finite numbers"),
    "condition": (lambda v, n, m: isinstance(v, dict) and _is_num(v.get("altitude")) and _is_num(v.get("mach"))
                  and isinstance(v.get("atmosphere"), str), "an object with altitude, mach and atmosphere"),
    "x_cg": (lambda v, n, m: _is_num(v), "a finite number"),
    "h_x": (lambda v, n, m: _is_num(v), "a finite number"),
    "options": (lambda v, n, m: _dict_of(v, _is_num), "an object of finite numbers"),
    "spec": (lambda v, n, m: isinstance(v, dict), "an object"),
    "engine_version": (lambda v, n, m: isinstance(v, str), "a string"),
    "created": (lambda v, n, m: isinstance(v, str), "a string"),
    "compute_seconds": (lambda v, n, m: _is_num(v) and v >= 0, "a non-negative number"),
    "title": (lambda v, n, m: isinstance(v, str), "a string"),
    "region_lower": (lambda v, n, m: _num_list(v, n + m), "a list of one finite number per state and control"),
    "region_upper": (lambda v, n, m: _num_list(v, n + m), "a list of one finite number per state and control"),
    "state_units": (lambda v, n, m: _str_list(v, n), "a list of one unit per state"),
    "control_units": (lambda v, n, m: _str_list(v, m), "a list of one unit per control"),
}


def _systems():
    from .equations import SYSTEMS

    return {(s.states, s.controls): s for s in SYSTEMS.values()}


def check_file_shapes(f, names, variables, where: str = "") -> None:
    """Shapes, dtypes and sizes from the file's metadata alone (nothing read but the axes)."""
    from .layout import variable_dims

    _require(_str_list(names) and 1 <= len(names) <= 3 and len(set(names)) == len(names),
             "axis_names must list 1 to 3 distinct names")
    shape = []
    for a in names:
        _require((where + a) in f, f"axis {a!r} has no dataset")
        ds = f[where + a]
        _require(ds.ndim == 1 and 1 <= ds.shape[0] <= MAX_POINTS and ds.dtype.kind == "f",
                 f"axis {a!r} must be 1-D floating point with 1 to {MAX_POINTS} values")
        shape.append(ds.shape[0])
    points = math.prod(shape)
    _require(points <= MAX_POINTS, f"{points} grid points is more than the limit of {MAX_POINTS}")
    try:
        states = json.loads(f.attrs["state_names"])
        controls = json.loads(f.attrs["control_names"])
    except (KeyError, TypeError, ValueError):
        raise SectionSchemaError("state_names and control_names must be JSON lists") from None
    _require(_str_list(states) and _str_list(controls) and (tuple(states), tuple(controls)) in _systems(),
             "state_names and control_names are not those of a known system")
    n, m = len(states), len(controls)
    size = {"state": n, "wrt_state": n, "control": m, "mode": n, "part": 2}
    for name, (trail, dtype, _, _) in variables.items():
        if name not in f:
            continue  # the caller reports missing variables
        ds = f[name]
        own = variable_dims(name, ()) if not where else trail  # v1 stored complex natively
        expect = tuple(shape) + tuple(size[d] for d in own)
        _require(tuple(ds.shape) == expect, f"variable {name!r} has shape {tuple(ds.shape)}, expected {expect} "
                                            "from the axes and the state and control names")
        kind = ds.dtype.kind
        ok = kind in "fc" if dtype in (float, complex) else kind in "iu"
        if where and dtype is complex:
            ok = kind in "cV"  # v1: complex compound
        _require(ok, f"variable {name!r} has dtype {ds.dtype}, expected {'floats' if dtype in (float, complex) else 'integers'}")
    sizes = []  # every dataset of the file (variables, coordinates, curves, surfaces, branch)
    f.visititems(lambda _, obj: sizes.append(int(np.prod(obj.shape, dtype=np.int64)) * obj.dtype.itemsize)
                 if hasattr(obj, "dtype") and obj.shape is not None else None)
    total = sum(sizes)
    _require(total <= MAX_CONTENT_BYTES, f"declares {total / 2**30:.1f} GB of data, more than the limit of "
                                         f"{MAX_CONTENT_BYTES / 2**30:.0f} GB")


def check_section(sec) -> None:
    """The decoded section against the schema and the code ranges."""
    from .stability import StabilityClass
    from .status import Status

    n, m = len(sec.states), len(sec.controls)
    for a in sec.axes:
        v = a.values
        _require(bool(np.all(np.isfinite(v))), f"axis {a.name!r} has non-finite values")
        _require(v.size < 2 or bool(np.all(np.diff(v) > 0)), f"axis {a.name!r} is not strictly increasing")
        _require(isinstance(a.units, str), f"axis {a.name!r} units must be a string")
    for k, v in sec.attrs.items():
        _require(isinstance(k, str), f"attribute name {k!r} is not text")
        if k in SCHEMA:
            ok, what = SCHEMA[k]
            _require(ok(v, n, m), f"attribute {k} must be {what}")
    codes = {
        "status": [int(s) for s in Status],
        "stability": [int(c) for c in StabilityClass],
        "limit": list(range(-1, n + m)),
        "limit_side": [-1, 0, 1],
        "nonsmooth": [0, 1, 2],
    }
    if "mode_name" in sec.data:  # point analysis (absent from older files, derived on load)
        from .handling import LEVEL_NAMES
        from .modes import MODE_NAMES, NO_MODE

        codes["mode_name"] = list(range(NO_MODE, len(MODE_NAMES)))
        codes["hq_short_period"] = codes["hq_dutch_roll"] = list(range(len(LEVEL_NAMES)))
    for name, allowed in codes.items():
        if name not in sec.data:
            continue
        bad = ~np.isin(sec.data[name], allowed)
        if bad.any():
            raise SectionSchemaError(f"variable {name!r} holds code {int(sec.data[name][bad].flat[0])}, "
                                     f"outside {min(allowed)}..{max(allowed)}")
    _require(bool(np.all(sec.data["iterations"] >= 0)), "variable 'iterations' holds negative counts")
    _check_alternates(sec, n, m, codes["stability"])
    _check_events(sec)


def _check_alternates(sec, n, m, classes) -> None:
    alts = sec.alternates
    _require(isinstance(alts, list) and len(alts) <= MAX_ALTERNATES, "alternates must be a list")
    for a in alts:
        _require(isinstance(a, dict) and isinstance(a.get("index"), list) and len(a["index"]) == len(sec.shape)
                 and all(isinstance(i, int) and not isinstance(i, bool) and 0 <= i < s
                         for i, s in zip(a["index"], sec.shape))
                 and _num_list(a.get("x"), n) and _num_list(a.get("u"), m) and a.get("stability") in classes
                 and (a.get("eigenvalues") is None or (isinstance(a["eigenvalues"], list) and len(a["eigenvalues"]) == n
                      and all(_num_list(z, 2) for z in a["eigenvalues"]))),
                 "alternates must be objects with a grid index, x, u, a class code and eigenvalue pairs")


def _check_events(sec) -> None:
    ev = sec.events
    _require(isinstance(ev, list) and len(ev) <= MAX_EVENTS, "events must be a list")
    for e in ev:
        _require(isinstance(e, dict) and isinstance(e.get("type"), str) and isinstance(e.get("label"), str)
                 and _is_num_or_none(e.get("value")) and (e.get("variable") is None or isinstance(e["variable"], str))
                 and (e.get("side") is None or e["side"] in ("min", "max")),
                 "events must be objects with a type, a label and a finite value")



# -- the file's checksum, in the HDF5 user block ----------------------------------------------
USERBLOCK = 512  # bytes HDF5 leaves to the application at the start of the file
MAGIC = b"aeset-sha256 "
MAX_FILE_BYTES = 2 * 2**30


def seal(image) -> None:
    """Write the SHA-256 of everything after the user block into the user block (``image`` is the
    whole file, writable, built with ``userblock_size=USERBLOCK``)."""
    view = memoryview(image)
    if bytes(view[USERBLOCK:USERBLOCK + 8]) != b"\x89HDF\r\n\x1a\n":
        raise ValueError("not an HDF5 file with a user block of USERBLOCK bytes")
    header = MAGIC + hashlib.sha256(view[USERBLOCK:]).hexdigest().encode() + b"\n"
    view[:len(header)] = header


def seal_on_disk(path) -> None:
    """``seal`` for a file libhdf5 wrote to the disk (with ``userblock_size=USERBLOCK``), read in
    pieces: for files too large to build in memory (atlases)."""
    with open(path, "r+b") as fh:
        fh.seek(USERBLOCK)
        if fh.read(8) != b"\x89HDF\r\n\x1a\n":
            raise ValueError("not an HDF5 file with a user block of USERBLOCK bytes")
        fh.seek(USERBLOCK)
        h = hashlib.sha256()
        for chunk in iter(lambda: fh.read(1 << 22), b""):
            h.update(chunk)
        fh.seek(0)
        fh.write(MAGIC + h.hexdigest().encode() + b"\n")


def verify_file(path, max_bytes: int | None = MAX_FILE_BYTES) -> bool:
    """Check a sealed file's digest before HDF5 parses a byte of it; False when it carries none.
    A file over ``max_bytes`` (None: no limit) is refused by its size.

    Reading a damaged file is where libhdf5 fails worst (a flipped bit in a global-heap object's
    size made it loop for ever), so a damaged sealed file never reaches it."""
    size = path.stat().st_size
    _require(max_bytes is None or size <= max_bytes, f"file is {size / 2**30:.1f} GB, more than the limit of "
                                                     f"{(max_bytes or 0) / 2**30:.0f} GB")
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK)
        if not head.startswith(MAGIC):
            return False
        stored = head[len(MAGIC):len(MAGIC) + 64]
        h = hashlib.sha256()
        for chunk in iter(lambda: fh.read(1 << 22), b""):
            h.update(chunk)
    _require(h.hexdigest().encode() == stored, "checksum mismatch: the file changed after it was written")
    return True
