"""Trim status of a point and the one sentence that says why a point is (un)attainable.

A status code is stored per point in trim batches and sections (``status`` variable, names in a
section file's ``status_names``).  ``describe`` is the only place that turns a point's status,
limiting variable and class into words: ``TrimResult.reason``, ``TrimBatch.reason``,
``Section.reason`` and the explorer all call it.
"""
from __future__ import annotations

from enum import IntEnum

import numpy as np

from .stability import StabilityClass
from .units import display_value


class Status(IntEnum):
    """Trim status: code (stored), ``key`` (identifier, as in ``status_names``), ``label``,
    ``description``; ``has_limit`` says whether a limiting variable names the reason."""

    ATTAINABLE = 0, "converged strictly inside X and U"
    CONTROL_SATURATED = 1, "a control needed, or reached, a value beyond its limit"
    STATE_OUTSIDE = 2, "a state needed, or reached, a value outside the region X"
    NOT_CONVERGED = 3, "Newton did not converge, or the equations broke down at an iterate"
    SINGULAR_JACOBIAN = 4, "the trim Jacobian was singular at an iterate"

    def __new__(cls, code: int, description: str):
        obj = int.__new__(cls, code)
        obj._value_ = code
        obj.description = description
        return obj

    @property
    def key(self) -> str:
        return self.name.lower()

    @property
    def label(self) -> str:
        return self.key.replace("_", " ")

    @property
    def has_limit(self) -> bool:
        """True for the statuses whose reason is a limiting variable (saturated, outside)."""
        return self in (Status.CONTROL_SATURATED, Status.STATE_OUTSIDE)


ATTAINABLE, CONTROL_SATURATED, STATE_OUTSIDE, NOT_CONVERGED, SINGULAR_JACOBIAN = Status
STATUS_NAMES = tuple(s.key for s in Status)
LIMITED_STATUSES = tuple(int(s) for s in Status if s.has_limit)


def limit_phrase(name: str, side: int, value: float, bound: float, *, converged: bool | None = None,
                 hard: float | None = None, si_unit: str | None = None) -> str:
    """Which limit stopped a trim and how, with both numbers (display units), e.g.
    'rudder needs 62.02 deg, beyond its max of 30 deg'.

    name: the limiting variable; side -1 its min, +1 its max; value: what it needed (a converged
    trim) or reached (Newton's last iterate), SI; bound: that side of X or U, SI; converged: did
    Newton converge (None: not known); hard: the solver's stop for the variable on that side
    (``trim.HARD_STOPS``; None: none), where it stops following an iterate even inside X because
    the equations or the tables are not trusted beyond it.  Newton stops an iterate past
    ``min(bound + excursion band, hard)``, so a stopped value inside X is past the hard stop.
    """
    v, unit = display_value(name, value, si_unit)
    b, _ = display_value(name, bound, si_unit)
    word = "max" if side > 0 else "min"
    beyond = value > bound if side > 0 else value < bound
    on_edge = abs(value - bound) <= 1e-9 * max(1.0, abs(bound))
    if on_edge:
        return f"{name} is at its {word} of {b:.4g}{unit}, the edge of the region: attainable means strictly inside"
    if hard is not None and not beyond and (value > hard if side > 0 else value < hard):
        h, _ = display_value(name, hard, si_unit)
        return (f"{name} reached {v:.4g}{unit}, past {h:.4g}{unit}, where the solver stops following {name} "
                f"(its {word} in the data is {b:.4g}{unit}): no trim found")
    if converged is False and beyond:
        return (f"{name} reached {v:.4g}{unit} before Newton converged, beyond its {word} of {b:.4g}{unit} by more "
                "than the solver allows: no trim inside the limits found")
    if beyond:
        return f"{name} needs {v:.4g}{unit}, beyond its {word} of {b:.4g}{unit}"
    return f"{name} stopped at {v:.4g}{unit}, inside its {word} of {b:.4g}{unit}: no trim found"


def describe(names: tuple[str, ...], status: int, limit: int, side: int, value: float,
             stability: int = StabilityClass.NOT_CLASSIFIED, *, bound: float | None = None,
             converged: bool | None = None, hard: float | None = None, si_unit: str | None = None) -> str:
    """One line for a point: 'attainable, saddle' or why it is unattainable, e.g.
    'unattainable: control saturated, rudder needs 62.02 deg, beyond its max of 30 deg'.

    names: the system's states + controls (``limit`` indexes it, -1 for none); side -1 min, +1 max;
    value: what the limiting variable needed or reached (SI); stability: class code (attainable).
    With the limiting variable's ``bound`` (its side of X or U), ``converged`` and ``hard`` the
    reason is ``limit_phrase``; without, 'rudder beyond its max (31.2 deg)'.
    """
    st = Status(int(status))
    if st is Status.ATTAINABLE:
        cls = StabilityClass(int(stability))
        return "attainable" if cls is StabilityClass.NOT_CLASSIFIED else f"attainable, {cls.label}"
    if st.has_limit and limit >= 0:
        if bound is not None and np.isfinite(bound):
            return f"unattainable: {st.label}, " + limit_phrase(names[limit], side, value, bound, converged=converged,
                                                                   hard=hard, si_unit=si_unit)
        shown, unit = display_value(names[limit], value, si_unit)
        return (f"unattainable: {st.label}, {names[limit]} beyond its {'max' if side > 0 else 'min'} "
                f"({shown:.4g}{unit})")
    return f"unattainable: {st.label}"


def hard_stop(name: str, side: int) -> float | None:
    """The solver's stop for ``name`` on that side (``HARD_STOPS``), None if it has none."""
    lo, hi = HARD_STOPS.get(name, (None, None))
    v = hi if side > 0 else lo
    return None if v is None or not np.isfinite(v) else float(v)


# where Newton stops following an iterate, whatever X says (SI): sec beta, tan theta and 1/V
# break down near +-pi/2 and 0, and alpha is held inside +-1.5 rad with them
HARD_STOPS: dict[str, tuple[float, float]] = {"beta": (-1.4, 1.4), "theta": (-1.5, 1.5), "V": (1.0, np.inf),
                                              "alpha": (-1.5, 1.5)}
