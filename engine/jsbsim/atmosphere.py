"""JSBSim's standard atmosphere (1976 U.S. Standard Atmosphere at geometric altitude) and
calibrated airspeed, so that aeset's qbar, Mach and density altitude equal JSBSim's.

Constants and layer table from JSBSim-Team/jsbsim, src/models/atmosphere/FGStandardAtmosphere.cpp
and FGAtmosphere.h: R = 8.31432 J/(mol K) / 28.9645 g/mol, gamma 1.4, g0 = 9.80665 m/s^2,
sea level 518.67 R and 2116.228 lbf/ft^2, layers in geopotential ft, geometric altitude
converted with the 1976 Earth radius 6,356,766 m.  Calibrated airspeed: FGAtmosphere's
VcalibratedFromMach (subsonic isentropic pitot, Rayleigh formula above Mach 1).
"""
from __future__ import annotations

import math

FT = 0.3048
R_ENG = 8.31432 / (FT * FT * 1.8) / 28.9645e-3        # ft lbf / (slug R) = 1716.557...
G0_ENG = 9.80665 / FT
GAMMA = 1.4
EARTH_RADIUS_FT = 6356766.0 / FT
P_SL = 2116.228
T_SL = 518.67
_LAYERS_H = (0.0, 36089.2388, 65616.7979, 104986.8766, 154199.4751, 167322.8346, 232939.6325, 278385.8268, 298556.4304)
_LAYERS_T = (518.67, 389.97, 389.97, 411.57, 487.17, 487.17, 386.37, 336.5028, 336.5028)


def _lapse():
    return [(_LAYERS_T[i + 1] - _LAYERS_T[i]) / (_LAYERS_H[i + 1] - _LAYERS_H[i]) for i in range(len(_LAYERS_H) - 1)]


_L = _lapse()


def _pressure_breakpoints():
    p = [P_SL]
    for i in range(len(_L) - 1):
        t0, dh, lapse = _LAYERS_T[i], _LAYERS_H[i + 1] - _LAYERS_H[i], _L[i]
        if lapse != 0.0:
            p.append(p[-1] * (t0 / (t0 + lapse * dh)) ** (G0_ENG / (R_ENG * lapse)))
        else:
            p.append(p[-1] * math.exp(-G0_ENG * dh / (R_ENG * t0)))
    return p


_P = _pressure_breakpoints()


def air_english(h_ft: float) -> dict:
    """Temperature (R), pressure (psf), density (slug/ft^3), speed of sound (ft/s) at geometric h_ft."""
    H = h_ft * EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h_ft)
    b = 0
    while b < len(_L) - 1 and H >= _LAYERS_H[b + 1]:
        b += 1
    t0, lapse, dh = _LAYERS_T[b], _L[b], H - _LAYERS_H[b]
    T = t0 + lapse * dh
    if lapse != 0.0:
        P = _P[b] * (t0 / T) ** (G0_ENG / (R_ENG * lapse))
    else:
        P = _P[b] * math.exp(-G0_ENG * dh / (R_ENG * t0))
    rho = P / (R_ENG * T)
    return {"T": T, "P": P, "rho": rho, "a": math.sqrt(GAMMA * R_ENG * T)}


RHO_SL = P_SL / (R_ENG * T_SL)
A_SL = math.sqrt(GAMMA * R_ENG * T_SL)


def calibrated_airspeed_fps(mach, pressure_psf):
    """Calibrated airspeed (ft/s) from Mach and static pressure, arrays."""
    import numpy as np

    m = np.asarray(mach, dtype=float)
    sub = pressure_psf * ((1.0 + 0.2 * m * m) ** 3.5 - 1.0)
    if np.all(m < 1.0):   # subsonic only: the Rayleigh branch would not be picked
        qc = sub
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            sup = pressure_psf * (166.92158 * m ** 7 / (7.0 * m * m - 1.0) ** 2.5 - 1.0)
        qc = np.where(m < 1.0, sub, sup)
    # invert the pitot relation at sea-level conditions: subsonic form, then Rayleigh above Mach 1
    v_sub = A_SL * np.sqrt(5.0 * ((qc / P_SL + 1.0) ** (1.0 / 3.5) - 1.0))
    m_cal = v_sub / A_SL
    if not np.any(m_cal >= 1.0):
        return v_sub
    for _ in range(20):
        m_cal = np.where(m_cal < 1.0, m_cal,
                         0.88128485 * np.sqrt((qc / P_SL + 1.0) * (1.0 - 1.0 / (7.0 * np.maximum(m_cal, 1.0) ** 2)) ** 2.5))
    return np.where(v_sub / A_SL < 1.0, v_sub, m_cal * A_SL)
