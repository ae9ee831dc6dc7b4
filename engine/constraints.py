"""Maneuver constraints g(x, u) = y by name (paper eq. 15), one per control.

Full system: ``V``, ``gamma``, ``turn_rate`` (Omega, eq. 9), ``radius`` (R, eq. 10), ``beta``,
``phi``; the paper's sets are (V, R or Omega, gamma, beta or phi).  Reduced system:
``alpha``, ``beta``, ``omega_v``, ``n_z``, ``n_y``; the paper's sets are (alpha, beta,
omega_v) and (n_z, n_y, omega_v).  Values are SI and radians; ``radius`` is signed like the
turn rate (positive for a right turn, Omega > 0).
"""
from __future__ import annotations

import math

import numpy as np

from .equations import FULL, REDUCED, System, flight_path_angle, omega_v, turn_rate
from .errors import SpecError

PARAMETERS = {
    "full": ("V", "gamma", "turn_rate", "radius", "beta", "phi"),
    "reduced": ("alpha", "beta", "omega_v", "n_z", "n_y"),
}
PAPER_SETS = {
    "full": [("V", "radius", "gamma", "beta"), ("V", "turn_rate", "gamma", "beta"),
             ("V", "radius", "gamma", "phi"), ("V", "turn_rate", "gamma", "phi")],
    "reduced": [("alpha", "beta", "omega_v"), ("n_z", "n_y", "omega_v")],
}


def validate_names(system: System, names, free: tuple[str, ...] = (), why: str = "") -> tuple[str, ...]:
    """Check a set of constraint names; return them in canonical order.  ``free``: parameters
    that are results, not constraints, for this aircraft (a glider's gamma; ``why`` says so)."""
    known = PARAMETERS[system.name]
    names = list(names)
    given = [k for k in names if k in free]
    if given:
        raise SpecError(f"{given[0]} is not a maneuver parameter here: {why}")
    unknown = [k for k in names if k not in known]
    if unknown:
        raise SpecError(f"unknown maneuver parameter {unknown[0]!r} for the {system.name} system; "
                        f"known: {', '.join(known)}")
    if len(set(names)) != len(names):
        raise SpecError(f"a maneuver parameter is given twice: {', '.join(names)}")
    m = system.m - len(free)
    if len(names) != m:
        raise SpecError(f"the {system.name} system has {m} controls{' here' if free else ''} and needs {m} "
                        f"constraints, got {len(names)} ({', '.join(names) or 'none'})" + (f"; {why}" if free else ""))
    if system is FULL and "turn_rate" in names and "radius" in names:
        raise SpecError("give turn_rate or radius, not both")
    return tuple(k for k in known if k in names)


def validate_constraints(system: System, values: dict[str, float], free: tuple[str, ...] = (),
                         why: str = "") -> tuple[tuple[str, ...], np.ndarray]:
    """Check a constraint set and return (names in a canonical order, values)."""
    names = validate_names(system, values, free, why)
    for k, v in values.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise SpecError(f"maneuver parameter {k} must be a finite number, got {v!r}")
    if "radius" in values and values["radius"] == 0.0:
        raise SpecError("radius must be non-zero (positive for a right turn, negative for a left one)")
    if "V" in values and values["V"] <= 0.0:
        raise SpecError(f"V must be positive, got {values['V']}")
    return names, np.array([float(values[k]) for k in names])


def constraint_residual(system: System, names: tuple[str, ...], x: np.ndarray, load, y: np.ndarray) -> np.ndarray:
    """g(x, u) - y for a batch, (N, k).  ``load`` is (n_z, n_y) from the same f evaluation."""
    cols = []
    if system is FULL:
        p, q, r, alpha, beta, V, theta, phi = x.T
    else:
        p, q, r, alpha, beta = x.T
    for j, name in enumerate(names):
        target = y[:, j]
        if name == "alpha":
            g = alpha - target
        elif name == "beta":
            g = beta - target
        elif name == "V":
            g = V - target
        elif name == "phi":
            g = phi - target
        elif name == "gamma":
            g = flight_path_angle(alpha, beta, theta, phi) - target
        elif name == "turn_rate":
            g = turn_rate(q, r, theta, phi) - target
        elif name == "radius":
            # R Omega = V cos(gamma), written without division so that it stays smooth
            g = target * turn_rate(q, r, theta, phi) - V * np.cos(flight_path_angle(alpha, beta, theta, phi))
        elif name == "omega_v":
            g = omega_v(p, q, r, alpha, beta) - target
        elif name == "n_z":
            g = load[0] - target
        elif name == "n_y":
            g = load[1] - target
        else:  # validated names only reach here
            raise AssertionError(name)
        cols.append(g)
    return np.stack(cols, axis=-1)


__all__ = ["PARAMETERS", "PAPER_SETS", "validate_constraints", "validate_names", "constraint_residual", "FULL", "REDUCED"]
