"""Section cache on disk, keyed by (aircraft fingerprint, spec with options, engine version).

Files are written atomically (``Section.save`` writes a temporary file and renames it), so a
run killed mid-write leaves only a ``.tmp`` file that is never served.  A file that is
truncated or corrupted is detected on load, removed with a warning, and recomputed.
Location: ``$AESET_CACHE`` if set, else ``$XDG_CACHE_HOME/aeset`` or ``~/.cache/aeset``.
"""
from __future__ import annotations

import os
import warnings
from pathlib import Path

from .compute import SectionSpec, compute, resolve_aircraft, spec_key, validate_spec
from .section import Section, SectionFileError


def default_cache_dir() -> Path:
    if os.environ.get("AESET_CACHE"):
        return Path(os.environ["AESET_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or (Path.home() / ".cache")
    return Path(base) / "aeset"


class SectionCache:
    def __init__(self, root: str | Path | None = None, *, extra_dirs=()):
        self.root = Path(root) if root is not None else default_cache_dir()
        self.extra_dirs = tuple(extra_dirs)
        self.computed = 0  # how many sections this cache object computed (not served)

    def path_for(self, spec: SectionSpec) -> Path:
        ac = resolve_aircraft(spec, self.extra_dirs)
        return self.root / f"{spec.aircraft}-{spec_key(spec, ac)}.h5"

    def get(self, spec: SectionSpec) -> Section | None:
        path = self.path_for(spec)
        if not path.exists():
            return None
        try:
            return Section.load(path)
        except SectionFileError as e:
            warnings.warn(f"discarding damaged cache file, will recompute: {e}", stacklevel=2)
            path.unlink(missing_ok=True)
            return None

    def get_or_compute(self, spec: SectionSpec, *, progress=None, cancel=None) -> tuple[Section, bool]:
        """(section, served_from_cache)."""
        ac = resolve_aircraft(spec, self.extra_dirs)
        validate_spec(spec, ac)
        hit = self.get(spec)
        if hit is not None:
            return hit, True
        sec = compute(spec, aircraft=ac, progress=progress, cancel=cancel)
        self.computed += 1
        sec.save(self.path_for(spec))
        return sec, False
