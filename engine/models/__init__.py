"""Build-up functions: one small module per aerodynamic model form.

Each class is built from a validated ``DataDoc`` and the geometry in SI, and offers
``coefficients(alpha, beta, p, q, r, V, elevator, aileron, rudder, mach, dx_cg)`` (body-axis
CX, CY, CZ, Cl, Cm, Cn about the cg shifted ``dx_cg`` cbar aft of the data's reference) and
``thrust(altitude, mach, throttle)`` in newtons.  No numbers live here: they come from data.
"""
from .f14_afwal import F14Afwal
from .f16_nguyen import F16Nguyen
from .f16_stevens_lewis import F16StevensLewis
from .f18_harv import F18Harv

MODELS = {
    "f16_stevens_lewis": F16StevensLewis,
    "f16_nguyen": F16Nguyen,
    "f18_harv": F18Harv,
    "f14_afwal": F14Afwal,
}
