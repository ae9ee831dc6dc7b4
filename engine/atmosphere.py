"""Atmospheres and the flight condition.

Two atmospheres:
- ``isa``: the International Standard Atmosphere (ICAO Doc 7488), troposphere to 11 km
  (lapse -6.5 K/km) and isothermal stratosphere to 20 km, g0 = 9.80665 m/s^2.
- ``stevens-lewis``: the simple model of Stevens, Lewis & Johnson, Aircraft Control and
  Simulation (Appendix A, subroutine ADC), with g = 32.17 ft/s^2, which the published F-16
  trim tables use: T = 519 (1 - 0.703e-5 h) degR (390 degR above 35,000 ft),
  rho = 2.377e-3 (1 - 0.703e-5 h)^4.14 slug/ft^3, a = sqrt(1.4 * 1716.3 * T) ft/s.
- ``jsbsim``: JSBSim's standard atmosphere (1976 U.S. Standard Atmosphere at *geometric*
  altitude, engine/jsbsim/atmosphere.py), so that JSBSim aircraft see the qbar and Mach JSBSim
  computes; g0 = 9.80665 m/s^2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import AesetError
from .units import FT, SLUG

ATMOSPHERES = ("isa", "stevens-lewis", "jsbsim")
ALTITUDE_MAX = 20000.0  # m; ISA is tabulated here to the top of the isothermal layer

_R_AIR = 287.05287  # J/(kg K), ICAO
_GAMMA = 1.4
_G0 = 9.80665


@dataclass(frozen=True)
class Air:
    """Air at one altitude: density rho (kg/m^3), speed of sound a (m/s), gravity g (m/s^2)."""

    rho: float
    a: float
    g: float
    temperature: float


def isa(altitude: float) -> Air:
    """ISA at geopotential altitude (m), 0..20 km."""
    t0, p0, lapse = 288.15, 101325.0, -0.0065
    if altitude <= 11000.0:
        t = t0 + lapse * altitude
        p = p0 * (t / t0) ** (-_G0 / (lapse * _R_AIR))
    else:
        t11 = t0 + lapse * 11000.0
        p11 = p0 * (t11 / t0) ** (-_G0 / (lapse * _R_AIR))
        t = t11
        p = p11 * math.exp(-_G0 * (altitude - 11000.0) / (_R_AIR * t11))
    rho = p / (_R_AIR * t)
    return Air(rho=rho, a=math.sqrt(_GAMMA * _R_AIR * t), g=_G0, temperature=t)


def stevens_lewis(altitude: float) -> Air:
    """Stevens & Lewis ADC atmosphere at altitude (m)."""
    h_ft = altitude / FT
    tfac = 1.0 - 0.703e-5 * h_ft
    t_rankine = 390.0 if h_ft >= 35000.0 else 519.0 * tfac
    rho = 2.377e-3 * tfac**4.14 * SLUG / FT**3
    a = math.sqrt(1.4 * 1716.3 * t_rankine) * FT
    return Air(rho=rho, a=a, g=32.17 * FT, temperature=t_rankine / 1.8)


@dataclass(frozen=True)
class FlightCondition:
    """Altitude (m) and either Mach or true airspeed V (m/s) in a named atmosphere.

    ``V`` and ``mach`` are both available after construction; exactly one is given.
    """

    altitude: float
    mach: float
    V: float
    atmosphere: str
    air: Air

    @classmethod
    def from_mach(cls, altitude: float, mach: float, atmosphere: str = "isa") -> "FlightCondition":
        air = _air(altitude, atmosphere)
        if not (math.isfinite(mach) and mach > 0.0):
            raise AesetError(f"Mach must be a positive number, got {mach}")
        return cls(altitude=float(altitude), mach=float(mach), V=float(mach * air.a),
                   atmosphere=atmosphere, air=air)

    @classmethod
    def from_speed(cls, altitude: float, V: float, atmosphere: str = "isa") -> "FlightCondition":
        air = _air(altitude, atmosphere)
        if not (math.isfinite(V) and V > 0.0):
            raise AesetError(f"airspeed V must be a positive number of m/s, got {V}")
        return cls(altitude=float(altitude), mach=float(V / air.a), V=float(V),
                   atmosphere=atmosphere, air=air)

    def with_speed(self, V: float) -> "FlightCondition":
        return FlightCondition.from_speed(self.altitude, V, self.atmosphere)

    def as_dict(self) -> dict:
        return {"altitude": self.altitude, "mach": self.mach, "V": self.V,
                "atmosphere": self.atmosphere, "rho": self.air.rho, "a": self.air.a, "g": self.air.g}


def _air(altitude: float, atmosphere: str) -> Air:
    if atmosphere not in ATMOSPHERES:
        raise AesetError(f"unknown atmosphere {atmosphere!r}; known: {', '.join(ATMOSPHERES)}")
    if not (math.isfinite(altitude) and 0.0 <= altitude <= ALTITUDE_MAX):
        raise AesetError(f"altitude {altitude} m is outside 0..{ALTITUDE_MAX:.0f} m")
    if atmosphere == "jsbsim":
        from .jsbsim.atmosphere import air_english

        e = air_english(altitude / FT)
        return Air(rho=e["rho"] * SLUG / FT**3, a=e["a"] * FT, g=_G0, temperature=e["T"] / 1.8)
    return isa(altitude) if atmosphere == "isa" else stevens_lewis(altitude)


def stack_conditions(conditions) -> FlightCondition:
    """Several flight conditions as one whose fields are arrays (P,): point i's altitude, Mach,
    V and air are element i (``TrimProblem.over``).  They share one atmosphere."""
    import numpy as np

    conditions = list(conditions)
    if not conditions:
        raise AesetError("no flight conditions to stack")
    names = {c.atmosphere for c in conditions}
    if len(names) != 1:
        raise AesetError(f"flight conditions in different atmospheres: {', '.join(sorted(names))}")
    col = lambda get: np.array([get(c) for c in conditions], dtype=float)  # noqa: E731
    air = Air(rho=col(lambda c: c.air.rho), a=col(lambda c: c.air.a), g=col(lambda c: c.air.g),
              temperature=col(lambda c: c.air.temperature))
    return FlightCondition(altitude=col(lambda c: c.altitude), mach=col(lambda c: c.mach), V=col(lambda c: c.V),
                           atmosphere=names.pop(), air=air)


def take_conditions(condition: FlightCondition, rows) -> FlightCondition:
    """Rows of a stacked condition (an index array gives arrays, an integer a plain condition)."""
    import numpy as np

    scalar = np.ndim(rows) == 0
    pick = (lambda v: float(v[rows])) if scalar else (lambda v: v[rows])  # noqa: E731
    a = condition.air
    return FlightCondition(altitude=pick(condition.altitude), mach=pick(condition.mach), V=pick(condition.V),
                           atmosphere=condition.atmosphere,
                           air=Air(rho=pick(a.rho), a=pick(a.a), g=pick(a.g), temperature=pick(a.temperature)))
