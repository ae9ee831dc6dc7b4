"""A JSBSim propeller at a given speed: thrust, power absorbed, induced velocity, torque, P-factor.

Semantics of JSBSim-Team/jsbsim, src/models/propulsion/FGPropeller.cpp (Calculate,
GetPowerRequired) and FGForce.cpp (custom transform, moment about the cg), for N points at once:
    local air velocity  v = T^T (uvw + pqr x r)       r: cg to propeller (body, ft), T: orient
    J = v_x / (n D)  (n = RPS; v_x / D below 0.01 RPS),  M_tip = sqrt((pi n D)^2 + v_x^2) / a
    C_T = C_THRUST(J [, blade angle]) ct_factor CT_MACH(M_tip),  C_P likewise with cp_factor, CP_MACH
    thrust = C_T rho n^2 D^4,  power absorbed = C_P rho n^3 D^5 (n at least 0.01)
    induced velocity (momentum theory): v_i = (-v_x + sgn(s) sqrt|s|) / 2, s = v_x|v_x| + 2 T/(rho A)
    P-factor: the thrust acts off the axis, y += k w, z += k v (structural inches) with
              k = sense p_factor atan2(|v_yz|, v_x + v_i) / |v_yz|
    torque (propeller frame x) = -sense P_engine / max(omega, 0.01), omega = 2 pi n
    gyroscopic moment = pqr x T (I_xx omega sense s_v, 0, 0), s_v = -1 for <propeller version> > 1
The gyroscopic term keeps JSBSim's sign (its rigid-body equation has no rotor term); with the
body rates of an equilibrium it is part of the propulsion moment, like JSBSim's.
"""
from __future__ import annotations

import math

import numpy as np

from .functions import Table, _numbers, _table2d
from .mass import structural_to_body
from .xml import Node


def orientation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """FGForce's custom transform: thruster frame to body (columns: thruster axes in body)."""
    cp, sp, cr, sr, cy, sy = (math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cp * cy, sr * sp * cy - cr * sy, cr * cy * sp + sr * sy],
                     [cp * sy, sr * sp * sy + cr * cy, cr * sy * sp - sr * cy],
                     [-sp, sr * cp, cr * cp]])


def internal_table(node: Node) -> Table:
    """A propeller's or engine's ``<table name=...>`` (1-D pairs or 2-D rows), read as FGTable."""
    data = node.need("tableData")
    rows = [ln for ln in data.text.strip().splitlines() if ln.split()]
    if len(rows) > 1 and len(rows[0].split()) != len(rows[1].split()):
        r, c, d = _table2d(data)
        return Table([r, c], d)
    v = np.array(_numbers(data, data.text))
    if v.size < 2 or v.size % 2:
        raise data.fail("a 1-D table needs pairs of key and value")
    return Table([v[0::2]], v[1::2])


class Propeller:
    """One ``<propeller>`` of a thruster: its data and its steady aerodynamics."""

    def __init__(self, body: Node, thruster: Node):
        self.node = body
        self.ixx = max(body.child_number("ixx", "SLUG*FT2", default=1e-6), 1e-6)
        self.D = max(body.child_number("diameter", "FT"), 0.001)
        self.gear_ratio = max(body.child_number("gearratio", default=1.0), 0.001)
        self.min_pitch = body.child_number("minpitch", default=0.0)
        self.max_pitch = body.child_number("maxpitch", default=0.0)
        self.min_rpm = body.child_number("minrpm", default=0.0)
        self.max_rpm = body.child_number("maxrpm", default=0.0)
        self.constant_speed = int(body.child_number("constspeed", default=1.0 if body.first("maxrpm") is not None else 0.0))
        self.ct_factor = body.child_number("ct_factor", default=1.0)
        self.cp_factor = body.child_number("cp_factor", default=1.0)
        self.sense_multiplier = -1.0 if float(body.attrs.get("version", "1") or 1) > 1.0 else 1.0
        sense = thruster.first("sense")
        self.sense = 1.0 if sense is None or sense.number() >= 0 else -1.0
        pf = thruster.first("p_factor")
        self.p_factor = pf.number() if pf is not None else 0.0
        if self.p_factor < 0:
            raise pf.fail("p_factor must not be negative")
        tables = {t.attrs.get("name"): t for t in body.all("table")}
        for need in ("C_THRUST", "C_POWER"):
            if need not in tables:
                raise body.fail(f"propeller without the {need} table")
        self.ct = internal_table(tables["C_THRUST"])
        self.cp = internal_table(tables["C_POWER"])
        self.ct_mach = internal_table(tables["CT_MACH"]) if "CT_MACH" in tables else None
        self.cp_mach = internal_table(tables["CP_MACH"]) if "CP_MACH" in tables else None
        self.variable = self.max_pitch != self.min_pitch
        if self.variable and len(self.ct.bp) != 2:
            raise tables["C_THRUST"].fail("a variable-pitch propeller needs C_THRUST of J and blade angle")
        loc = thruster.first("location")
        self.location = np.array(loc.triplet("IN")) if loc is not None else np.zeros(3)
        o = thruster.first("orient")
        self.T = orientation(*(o.triplet("RAD", ("roll", "pitch", "yaw")) if o is not None else (0.0, 0.0, 0.0)))
        self.area = 0.25 * math.pi * self.D ** 2

    # -- the flow at the disc ----------------------------------------------------------------
    def local_velocity(self, env, cg_in) -> np.ndarray:
        """Air velocity at the propeller in its own axes (ft/s), (3, N)."""
        r = structural_to_body(self.location, cg_in)
        uvw = np.stack(np.broadcast_arrays(*(env.get(f"velocities/{k}-aero-fps") for k in "uvw"))).astype(float)
        pqr = np.stack(np.broadcast_arrays(*(env.get(f"velocities/{k}-aero-rad_sec") * np.ones(env.n)
                                             for k in "pqr"))).astype(float)
        pqr = np.broadcast_to(pqr, uvw.shape)
        rot = np.stack([pqr[1] * r[2] - pqr[2] * r[1], pqr[2] * r[0] - pqr[0] * r[2], pqr[0] * r[1] - pqr[1] * r[0]])
        return self.T.T @ (uvw + rot)

    def coefficients(self, J, pitch, mtip):
        """(C_T, C_P) with the factors and the tip-Mach corrections."""
        return self._ct(J, pitch, mtip), self._cp(J, pitch, mtip)

    def _ct(self, J, pitch, mtip):
        ct = (self.ct(J, pitch) if self.variable else self.ct(J)) * self.ct_factor
        return ct * self.ct_mach(mtip) if self.ct_mach is not None else ct

    def _cp(self, J, pitch, mtip):
        cp = (self.cp(J, pitch) if self.variable else self.cp(J)) * self.cp_factor
        return cp * self.cp_mach(mtip) if self.cp_mach is not None else cp

    def _flow(self, rpm, vel, a):
        """(revolutions per second, J, tip Mach) at propeller speed ``rpm``."""
        rps = rpm / 60.0
        with np.errstate(divide="ignore", invalid="ignore"):
            J = np.where(rps > 0.01, vel / (self.D * np.where(rps > 0.01, rps, 1.0)), vel / self.D)
        return rps, J, np.sqrt((rps * self.D * math.pi) ** 2 + vel * vel) / a

    def at(self, rpm, pitch, vel, rho, a):
        """Thrust (lbf), power absorbed (ft lbf/s), J and tip Mach at propeller speed ``rpm``."""
        rps, J, mtip = self._flow(rpm, vel, a)
        ct, cp = self.coefficients(J, pitch, mtip)
        n = np.maximum(rps, 0.01)
        return ct * rps * rps * self.D ** 4 * rho, cp * n ** 3 * self.D ** 5 * rho, J, mtip

    def power(self, rpm, pitch, vel, rho, a):
        """Power absorbed (ft lbf/s) alone, as ``at`` gives it (the speed solver's balance)."""
        rps, J, mtip = self._flow(rpm, vel, a)
        return self._cp(J, pitch, mtip) * np.maximum(rps, 0.01) ** 3 * self.D ** 5 * rho

    def induced_velocity(self, thrust, vel, rho):
        s = vel * np.abs(vel) + 2.0 * thrust / (rho * self.area)
        return 0.5 * (-vel + np.sign(s) * np.sqrt(np.abs(s)))

    # -- forces and moments ------------------------------------------------------------------
    def loads(self, env, cg_in, local, thrust, rpm, power, vi):
        """Body force (lbf) and moment about the cg (lbf ft), each (3, N): thrust at the acting
        point (P-factor), engine torque, gyroscopic moment."""
        axis = self.T[:, 0]
        F = axis[:, None] * thrust
        acting = np.broadcast_to(self.location[:, None], (3, np.size(thrust))).copy()
        if self.p_factor > 0.0001:
            tang = np.hypot(local[1], local[2])
            ok = tang > 0.0001
            with np.errstate(divide="ignore", invalid="ignore"):
                k = np.where(ok, self.sense * self.p_factor * np.arctan2(tang, local[0] + vi) / np.where(ok, tang, 1.0), 0.0)
            acting[1] = acting[1] + k * local[2]
            acting[2] = acting[2] + k * local[1]
        cg = np.asarray(cg_in, dtype=float)
        r = np.stack([cg[0] - acting[0], acting[1] - cg[1], cg[2] - acting[2]]) / 12.0
        M = np.stack([r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2], r[0] * F[1] - r[1] * F[0]])
        omega = rpm / 60.0 * 2.0 * math.pi
        M = M + axis[:, None] * (-self.sense * power / np.maximum(0.01, omega))
        h = axis[:, None] * (self.ixx * omega * self.sense * self.sense_multiplier)
        pqr = np.stack([env.get(f"velocities/{k}-rad_sec") * np.ones(np.size(thrust)) for k in "pqr"])
        M = M + np.stack([pqr[1] * h[2] - pqr[2] * h[1], pqr[2] * h[0] - pqr[0] * h[2], pqr[0] * h[1] - pqr[1] * h[0]])
        return F, M
