"""The JSBSim models a server offers, listed without building each one every start.

Whether aeset supports a model is known only by building it (``load_jsbsim``: the XML read, its
functions, FCS, engines and mass checked), which for the ~35 shipped models took 4.2 s of the
explorer's start at load 6.  The outcome (supported, with the model's label; or the one-line
reason it is not) is stored in ``jsbsim-models.json`` in the section cache's folder, one entry a
model, under a key made of the digest of the model's files (its XML, the files beside it it may
include, its sidecar) and of aeset's own source (``engine/``, whose code decides the support): a
changed model, a new jsbsim package or a changed aeset builds that model again, once.  A model is
otherwise built only when a tab picks it.  A cache that cannot be written costs only the
rebuilding at the next start.
"""
from __future__ import annotations

import hashlib
import json
import logging
import threading
from pathlib import Path

from ..safe_io import WriteError, atomic_write
from .aircraft import PREFIX, _files, fingerprint, load_jsbsim, shipped_models
from .xml import JSBSimError

log = logging.getLogger("aeset.engine")

FILE = "jsbsim-models.json"
_ENGINE = Path(__file__).resolve().parents[1]
_MEMORY: dict[str, tuple[bool, str]] = {}  # key -> (supported, label or reason), for this process
_LOCK = threading.Lock()
_CODE: list[str] = []
builds = 0  # models built to learn their support status (tests count them)


def code_digest() -> str:
    """Digest of aeset's engine source: what decides whether a model is supported."""
    if not _CODE:
        h = hashlib.sha256()
        for p in sorted(_ENGINE.rglob("*.py")):
            h.update(str(p.relative_to(_ENGINE)).encode() + b"\0" + p.read_bytes())
        _CODE.append(h.hexdigest()[:16])
    return _CODE[0]


def _status(spec: str, path: Path) -> tuple[str, bool, str]:
    """(key, supported, label or the one-line reason) of the model ``spec`` at ``path``."""
    global builds
    key = f"{code_digest()}-{fingerprint(_files(path))}"
    if key not in _MEMORY:
        builds += 1
        try:
            _MEMORY[key] = (True, load_jsbsim(spec).label)
        except JSBSimError as e:
            _MEMORY[key] = (False, str(e).split(": ", 1)[-1] if "xml" in str(e) else str(e))
    return (key, *_MEMORY[key])


def _read(cache_dir: Path | None) -> dict:
    if cache_dir is None:
        return {}
    try:
        doc = json.loads((Path(cache_dir) / FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(doc, dict):
        return {}
    return {k: (v[0], v[1]) for k, v in doc.items()
            if isinstance(k, str) and isinstance(v, list) and len(v) == 2 and isinstance(v[0], bool)
            and isinstance(v[1], str)}


def statuses(models: dict[str, tuple[str, Path]], cache_dir: Path | None = None) -> dict[str, tuple[bool, str]]:
    """name -> (supported, label or reason) for ``models`` (name -> (spec, path)), from the
    listing in ``cache_dir`` where its key still matches, else by building the model."""
    with _LOCK:
        stored = _read(cache_dir)
        for k, v in stored.items():
            _MEMORY.setdefault(k, v)
        out, keys = {}, {}
        for name, (spec, path) in models.items():
            try:
                key, ok, text = _status(spec, path)
            except OSError as e:  # a file gone or unreadable: not offered, with its reason
                out[name] = (False, f"cannot be read ({e.strerror or type(e).__name__})")
                continue
            out[name], keys[key] = (ok, text), [ok, text]
        if cache_dir is not None and any(k not in stored for k in keys):
            try:
                kept = {k: v for k, v in stored.items() if k.startswith(code_digest() + "-")}  # this aeset's
                atomic_write(Path(cache_dir) / FILE, json.dumps({**kept, **keys}, indent=0).encode())
            except (WriteError, OSError) as e:
                log.info("JSBSim model listing not stored (%s)", str(e).splitlines()[0])
        return out


def _user_models(dirs) -> dict[str, tuple[str, Path]]:
    out = {}
    for d in dirs:
        d = Path(d)
        for f in sorted(list(d.glob("*.xml")) + list(d.glob("*/*.xml"))):
            if f.parent != d and f.stem != f.parent.name:
                continue
            try:
                if b"<fdm_config" in f.read_bytes()[:4000]:
                    spec = PREFIX + str(f.resolve())
                    out[spec] = (spec, f.resolve())
            except OSError:
                continue
    return out


def support_status(cache_dir: Path | None = None) -> list[tuple[str, bool, str]]:
    """(name, supported, label or the one-line reason) for every shipped model."""
    models = {name: (PREFIX + name, path) for name, path in shipped_models().items()}
    got = statuses(models, cache_dir)
    return [(name, *got[name]) for name in models]


def offered(dirs=(), cache_dir: Path | None = None) -> list[str]:
    """The JSBSim aircraft a server offers: every supported shipped model, then the supported
    models in the given folders (``DIR/*.xml`` and ``DIR/NAME/NAME.xml``), as ``jsbsim:`` names."""
    shipped = [PREFIX + name for name, ok, _ in support_status(cache_dir) if ok]
    user = _user_models(dirs)
    got = statuses(user, cache_dir)
    return shipped + [spec for spec in user if got[spec][0]]


__all__ = ["offered", "support_status", "statuses", "code_digest", "FILE"]
