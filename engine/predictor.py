"""The predictor of a drag along one slider: where each solution of the next section is expected.

A section warm-started from one that differs from it in one drag parameter (Mach, altitude,
x_cg, h_x, mass or a fixed value; everything else in the spec and the aircraft's fingerprint
equal) keeps, in memory, how its solutions moved: ``Section.seed_slope`` (``seed_slope``), with
the sections before it along the same parameter.  The next warm start along that parameter seeds
each grid point on the polynomial through those solutions (``predicted_seeds``, used by
``warm.warm_seeds``):

- the parabola through the last three where its quadratic term is larger than ``CURVATURE`` of a
  range: below that, the term is the solutions' own noise (a drag step solves to ``warm.DRAG_TOL``),
  which the parabola amplifies;
- else the line through the last two (a secant predictor);
- a point some of those sections did not solve keeps the lower order, or its last solution;
- never further than ``MAX_EXTRAPOLATION`` times the last step.

On the 40 x 40 reduced f16-sl section of ``bench/live.py`` an x_cg step of 0.005 moves the
solutions 1e-2 of a range, along a curve: the line misses by 1e-4, the parabola by 1e-6
(``tests/test_live.py``); a Mach step of 0.01 moves them 1.5e-4, and the line misses by 2e-7.
"""
from __future__ import annotations

import json
import math

import numpy as np

from .rowops import row_max, rows_finite

MAX_EXTRAPOLATION = 2.0  # a seed is extrapolated at most this many times the last step's change
ORDER = 2  # the predictor's polynomial degree (the sections it goes through: ORDER + 1)
# a higher order's term smaller than this (of a range) is the solutions' noise: ten times a drag
# step's Newton tolerance (warm.DRAG_TOL)
CURVATURE = 2e-5
# the scalars a drag moves (besides the fixed values); everything else in the spec must be equal
MOVED = ("mach", "altitude", "x_cg", "h_x", "mass")


def _parameters(spec: dict, fixed: dict, values: dict, fingerprint) -> dict:
    """A section's drag parameters (``MOVED``, 'fixed:NAME') and 'other': the rest of its spec."""
    out = {k: float(values[k]) if values.get(k) is not None else None for k in MOVED}
    out.update({f"fixed:{k}": float(v) for k, v in fixed.items()})
    rest = {k: v for k, v in spec.items() if k not in MOVED + ("fixed", "title")}
    out["other"] = json.dumps(rest, sort_keys=True, default=str) + str(fingerprint)
    return out


def grid_parameters(grid) -> dict:
    spec, ac = grid.spec, grid.aircraft
    return _parameters(spec.to_dict(), spec.fixed_dict, {"mach": spec.mach, "altitude": spec.altitude,
                       "x_cg": ac.x_cg, "h_x": ac.h_x, "mass": ac.mass}, ac.fingerprint)


def section_parameters(sec) -> dict | None:
    a = sec.attrs
    if not isinstance(a.get("spec"), dict) or "condition" not in a:
        return None
    return _parameters(a["spec"], dict(a.get("fixed", {})), {**a["condition"], **{k: a.get(k) for k in MOVED[2:]}},
                       a.get("fingerprint"))


def _moved(new: dict, old: dict) -> str | None:
    """The one drag parameter that differs between two sections' parameters (else None)."""
    if new.keys() != old.keys() or new["other"] != old["other"]:
        return None
    keys = [k for k in new if k != "other" and new[k] != old[k]]
    ok = len(keys) == 1 and new[keys[0]] is not None and old[keys[0]] is not None
    return keys[0] if ok else None


def seed_slope(grid, warm, seeds: np.ndarray) -> dict | None:
    """How a warm-started section's solutions ``seeds`` (P, k) moved from ``warm``'s, when the two
    differ in one drag parameter: {"parameters": the new section's, "key", "step": its change,
    "dz": (P, k) the change of each solution, NaN where either did not converge, "history": the
    earlier sections along ``key`` as (value, seeds), oldest first: ``warm``'s and, if ``warm``
    itself came along ``key``, up to ``ORDER`` - 1 of its history}; else None."""
    old = section_parameters(warm)
    if warm.seeds is None or warm.seeds.shape != seeds.shape or old is None:
        return None
    new = grid_parameters(grid)
    key = _moved(new, old)
    if key is None:
        return None
    history = [(old[key], warm.seeds)]
    before = warm.seed_slope
    if before is not None and before["key"] == key and before["parameters"] == old:
        history = before["history"][-(ORDER - 1):] + history if ORDER > 1 else history
    return {"parameters": new, "key": key, "step": new[key] - old[key], "dz": seeds - warm.seeds, "history": history}


def predicted_seeds(grid, warm) -> np.ndarray | None:
    """``warm.seeds`` extrapolated to the new section along ``warm.seed_slope``: the polynomial
    through ``warm``'s solutions and those of its ``history`` at each point (quadratic, or linear
    where the oldest did not converge: a secant predictor), if the new section differs from ``warm``
    in the same one parameter, at most ``MAX_EXTRAPOLATION`` times the last step; seeds without a
    slope stay; None if there is nothing to extrapolate along."""
    slope = warm.seed_slope
    if slope is None or slope["dz"].shape != warm.seeds.shape:
        return None
    new = grid_parameters(grid)
    key = slope["key"]
    if _moved(new, slope["parameters"]) != key:
        return None
    p_new, p_last = new[key], slope["parameters"][key]
    if not abs(p_new - p_last) <= MAX_EXTRAPOLATION * abs(slope["step"]):
        return None
    nodes = ([v for v, _ in slope["history"]] + [p_last])[-(ORDER + 1):]
    values = ([z for _, z in slope["history"]] + [warm.seeds])[-(ORDER + 1):]
    out = warm.seeds.copy()
    ok = rows_finite(warm.seeds)
    for order in range(1, len(nodes)):  # linear, then each higher order where its term shows
        first = len(nodes) - 1 - order
        if _repeats(nodes[first:], slope["step"]):
            break  # the drag came back to a value it had: no polynomial through both, keep the lower order
        ok = ok & rows_finite(values[first])
        w = _lagrange(nodes[first:], p_new)
        z = sum(wj * v[ok] for wj, v in zip(w, values[first:]))
        if order > 1:  # a higher order's term below CURVATURE of a range is the solutions' noise
            shows = row_max(np.abs(z - out[ok]) / grid.range) > CURVATURE
            ok[ok], z = shows, z[shows]
        out[ok] = z
    return out


def _repeats(nodes, step: float) -> bool:
    """Two of ``nodes`` at the same value (within a millionth of the last step): a drag back and
    forth along the slider.  Their Lagrange weights would divide by zero, or by almost zero."""
    return any(abs(a - b) <= 1e-6 * abs(step) for i, a in enumerate(nodes) for b in nodes[i + 1:])


def _lagrange(nodes, p) -> list[float]:
    """The weights of the values at ``nodes`` in the interpolating polynomial's value at ``p``."""
    return [math.prod((p - q) / (pj - q) for i, q in enumerate(nodes) if i != j) for j, pj in enumerate(nodes)]


__all__ = ["CURVATURE", "MAX_EXTRAPOLATION", "MOVED", "ORDER", "grid_parameters", "predicted_seeds",
           "section_parameters", "seed_slope"]
