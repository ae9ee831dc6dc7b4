"""Unit conversions.  Inside aeset everything is SI and radians; these are the edges.

Exact definitions: 1 ft = 0.3048 m (international foot), 1 lbf = 4.4482216152605 N,
1 slug = 1 lbf s^2 / ft.
"""
from __future__ import annotations

import math

FT = 0.3048
LBF = 4.4482216152605
SLUG = LBF / FT  # kg
DEG = math.pi / 180.0
KNOT = 1852.0 / 3600.0
G0 = 9.80665  # standard gravity (3rd CGPM, 1901): a weight given at the edges is mass * G0

# factor from the named unit to SI (or radians); used to read aircraft data files
LENGTH = {"m": 1.0, "ft": FT}
AREA = {"m^2": 1.0, "ft^2": FT * FT}
MASS = {"kg": 1.0, "slug": SLUG}
INERTIA = {"kg*m^2": 1.0, "slug*ft^2": SLUG * FT * FT}
ANGULAR_MOMENTUM = {"kg*m^2/s": 1.0, "slug*ft^2/s": SLUG * FT * FT}
ANGLE = {"rad": 1.0, "deg": DEG}
RATE = {"rad/s": 1.0, "deg/s": DEG}
FORCE = {"N": 1.0, "lbf": LBF}

UNIT_KINDS = {
    "length": LENGTH,
    "area": AREA,
    "mass": MASS,
    "inertia": INERTIA,
    "angular_momentum": ANGULAR_MOMENTUM,
    "angle": ANGLE,
    "rate": RATE,
    "force": FORCE,
}


_DISPLAY = {"rad": (1.0 / DEG, " deg"), "rad/s": (1.0 / DEG, " deg/s"), "m/s": (1.0, " m/s"), "m": (1.0, " m"),
            "1": (1.0, "")}


def display_value(name: str, value: float, unit: str | None = None) -> tuple[float, str]:
    """A value of the named state/control/parameter in display units (degrees, deg/s).  ``unit``:
    its SI unit when it is not the name's usual one (a control given as a normalised position,
    "1": ``Aircraft.control_unit``)."""
    from .equations import UNITS

    factor, shown = _DISPLAY[unit if unit is not None else UNITS.get(name, "1")]
    return value * factor, shown


def display_unit(name: str, unit: str | None = None) -> str:
    from .equations import UNITS

    return _DISPLAY[unit if unit is not None else UNITS.get(name, "1")][1].strip()
