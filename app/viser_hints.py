"""Type hints of viser's handle properties looked up once per props class, not once per handle.

viser 1.1 casts every property assigned on a handle by its type hint, and finds the hints with
``typing.get_type_hints`` on the handle's props class, in a ``functools.cached_property`` of each
handle.  So every new handle evaluates its class's annotations afresh (they are strings under
``from __future__ import annotations``: ``compile`` and ``eval`` of each one).  The explorer
makes some 20 scene handles for each section it shows, and at an atlas slider step that lookup
was the largest single cost (typing.get_type_hints 0.81 s of 3.58 s over 12 profiled steps,
bench/app_atlas.py's steps, 2026-12-19, load 7).

The hints depend only on the props class, so ``install()`` replaces the per-handle property by
one that keeps them per class.  The dictionaries are only read by viser (``name in hints``,
``hints[name]``), so handles of one class can share one.  If a viser version has no such
property, ``install()`` leaves it alone and says so by returning False.
"""
from __future__ import annotations

import functools
import threading
from typing import get_type_hints

_lock = threading.Lock()
_by_class: dict[type, dict] = {}


def hints_of(props_class: type) -> dict:
    """The type hints of a viser props class, computed on its first use."""
    found = _by_class.get(props_class)
    if found is None:
        with _lock:
            found = _by_class.setdefault(props_class, get_type_hints(props_class))
    return found


def _prop_hints(self) -> dict:
    return hints_of(type(self._impl.props))


def install() -> bool:
    """Make viser's handles share their props class's hints (idempotent); False if this viser
    version has no per-handle ``_prop_hints`` to replace."""
    try:
        from viser._assignable_props_api import AssignablePropsBase
    except ImportError:
        return False
    current = AssignablePropsBase.__dict__.get("_prop_hints")
    if isinstance(current, property) and current.fget is _prop_hints:
        return True
    if not isinstance(current, functools.cached_property):
        return False
    AssignablePropsBase._prop_hints = property(_prop_hints)
    return True
