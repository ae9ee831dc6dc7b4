"""F-14 SUBSTITUTE: AFWAL-TR-80-3141 Part III low-speed tables (clean, 22 deg sweep), as
transcribed in R. Harrison's FlightGear/JSBSim F-14.  NOT the Jahnke & Culick model.

Build-up (f14.json ``build_up`` and F14_NOTES.md; tables indexed in degrees, rate derivatives
per radian of the non-dimensional rate, control derivatives per degree):
  stab(X1, X2) = X1 ds                         for ds >= -10 deg
               = -10 X1 + (ds + 10) X2         below (second slope, trailing edge up)
  CL = ClBAS(a,b) + stab(ClDS1, ClDS2)          (lift, wind/stability axes)
  CD = CdBAS(a,b) + stab(CdDS1, CdDS2)
  Cm = CMBAS(a,b) + DCMB0(a) + CMQ q cbar/2V + stab(CMDS1, CMDS2) - CZ (x_cg - 0.16)
  CY = CyBAS(a,b) + (b/2V)(CyP p + CyR r) + CyDA da + CyDR(a,b) dr
  Cl = CLBAS(a,b) + (b/2V)(CLP p + CLR r) + CLDA(a,b) da + CLDR(a,b) dr
  Cn = CNBAS(a,b) + DCNDS ds sin(8.2 beta_rad) + (b/2V)(CNP p + CNR r) + CNDA da + CNDR(a,b) dr
       + CY (x_cg - 0.16) cbar/b
with ds the symmetric stabilator (elevator), da the differential stabilator (aileron), dr the
rudder.  The AFWAL build-up adds the stabilator lift and drag increments (JSBSim defines but
does not sum them; here they are summed).  CX = CL sin a - CD cos a, CZ = -CL cos a - CD sin a.
Harrison's Mach and sweep factors, CdMach and the CADC control effectivity are left out: the
model is the low-speed AFWAL package (validity M < 0.6, where they are 1 and 0 anyway or
nearly so).  Thrust: the same density-lapse form as the HARV (two TF30 engines).
"""
from __future__ import annotations

import numpy as np

from ..units import DEG
from .f18_harv import density_lapse_thrust

_RAD2DEG = 1.0 / DEG
_T2 = ("ClBAS", "CdBAS", "CyBAS", "CLBAS", "CMBAS", "CNBAS", "CLDA", "CyDR", "CLDR", "CNDR")
_T1 = ("DCMB0", "CMDS1", "CMDS2", "ClDS1", "ClDS2", "CdDS1", "CdDS2", "CMQ", "CyP", "CyR", "CLP",
       "CLR", "CNP", "CNR", "CyDA", "CNDA", "DCNDS")


class F14Afwal:
    def __init__(self, d, geometry):
        self.t2 = {name: d.lookup(name, (f"alpha_deg_{name}", "beta_deg")) for name in _T2}
        self.t1 = {name: d.lookup(name, (f"alpha_deg_{name}",)) for name in _T1}
        self.c = {k: d.number(f"constants.{k}") for k in (
            "stab_break_deg", "dCn_ds_sine_factor", "thrust_max_sl", "thrust_density_exponent",
            "thrust_ceiling_m", "thrust_ceiling_scale_m")}
        self.force_unit = d.unit("force")
        self.b = geometry["b"]
        self.cbar = geometry["cbar"]

    def _stab(self, x1, x2, ds):
        brk = self.c["stab_break_deg"]
        return np.where(ds >= brk, x1 * ds, brk * x1 + (ds - brk) * x2)

    def coefficients(self, alpha, beta, p, q, r, V, elevator, aileron, rudder, mach, dx_cg):
        a = alpha * _RAD2DEG
        bd = beta * _RAD2DEG
        ds = elevator * _RAD2DEG
        da = aileron * _RAD2DEG
        dr = rudder * _RAD2DEG
        T2 = {k: f(a, bd) for k, f in self.t2.items()}
        T1 = {k: f(a) for k, f in self.t1.items()}
        qh = self.cbar * q / (2.0 * V)
        ph = self.b * p / (2.0 * V)
        rh = self.b * r / (2.0 * V)
        CL = T2["ClBAS"] + self._stab(T1["ClDS1"], T1["ClDS2"], ds)
        CD = T2["CdBAS"] + self._stab(T1["CdDS1"], T1["CdDS2"], ds)
        ca, sa = np.cos(alpha), np.sin(alpha)
        CX = CL * sa - CD * ca
        CZ = -CL * ca - CD * sa
        Cm = T2["CMBAS"] + T1["DCMB0"] + T1["CMQ"] * qh + self._stab(T1["CMDS1"], T1["CMDS2"], ds) - CZ * dx_cg
        CY = T2["CyBAS"] + T1["CyP"] * ph + T1["CyR"] * rh + T1["CyDA"] * da + T2["CyDR"] * dr
        Cl = T2["CLBAS"] + T1["CLP"] * ph + T1["CLR"] * rh + T2["CLDA"] * da + T2["CLDR"] * dr
        Cn = (T2["CNBAS"] + T1["DCNDS"] * ds * np.sin(self.c["dCn_ds_sine_factor"] * beta)
              + T1["CNP"] * ph + T1["CNR"] * rh + T1["CNDA"] * da + T2["CNDR"] * dr
              + CY * dx_cg * self.cbar / self.b)
        return CX, CY, CZ, Cl, Cm, Cn

    def thrust(self, altitude, mach, throttle):
        return density_lapse_thrust(self.c, altitude, throttle, self.force_unit)
