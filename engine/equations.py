"""Rigid-body equations of motion, vectorised over a batch of points.

Two systems (``docs/conventions.md`` has every relation written out):

- ``FULL`` (8th order, steady helical flight about a vertical axis):
  x = (p, q, r, alpha, beta, V, theta, phi), u = (elevator, aileron, rudder, throttle).
  Altitude is held at the flight condition's value (density, speed of sound, g fixed).
- ``REDUCED`` (5th order, velocity-vector roll, pseudo-steady):
  x = (p, q, r, alpha, beta), u = (elevator, aileron, rudder); V fixed at the flight
  condition's speed, gravity neglected, and thrust neglected in the alpha and beta
  equations (it acts along body x; the reduced system has no V equation for it to enter).

Force equations are written in body axes and projected exactly onto (V, alpha, beta), which
is the paper's eqs. (2)-(4) without their trigonometric expansion.  Moment equations:
I w' = M - w x (I w + h), h = (h_x, 0, 0) the engine rotor momentum (Stevens & Lewis form;
the paper's eq. (1) as printed writes +h_p r in pitch, i.e. -h_x here: see docs/conventions.md
for why the F-18 data nevertheless take h_x = +h_p).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .aircraft import Aircraft
from .atmosphere import FlightCondition, take_conditions
from .blocks import loads_blocks


@dataclass(frozen=True)
class System:
    name: str
    states: tuple[str, ...]
    controls: tuple[str, ...]

    @property
    def n(self) -> int:
        return len(self.states)

    @property
    def m(self) -> int:
        return len(self.controls)


# what the build-up reads (Aircraft.model.loads): every state but theta and phi, every control
LOADS_STATES = ("p", "q", "r", "alpha", "beta", "V")

FULL = System("full", ("p", "q", "r", "alpha", "beta", "V", "theta", "phi"),
              ("elevator", "aileron", "rudder", "throttle"))
REDUCED = System("reduced", ("p", "q", "r", "alpha", "beta"), ("elevator", "aileron", "rudder"))
SYSTEMS = {"full": FULL, "reduced": REDUCED}

# units of every state, control and maneuver parameter, SI / radians (for files and labels)
UNITS = {
    "p": "rad/s", "q": "rad/s", "r": "rad/s", "alpha": "rad", "beta": "rad", "V": "m/s",
    "theta": "rad", "phi": "rad", "elevator": "rad", "aileron": "rad", "rudder": "rad",
    "throttle": "1", "gamma": "rad", "turn_rate": "rad/s", "radius": "m", "omega_v": "rad/s",
    "n_z": "1", "n_y": "1", "altitude": "m", "mach": "1",
    "flaps": "rad", "flaps_norm": "1", "speedbrake": "1", "spoilers": "1", "gear": "1",   # JSBSim configuration
}


class Dynamics:
    """f(x, u) and the maneuver outputs of one aircraft at one flight condition (or one per row:
    a stacked condition's arrays, ``trim.TrimProblem.over``).

    ``x: (N, n)`` in ``system.states`` order, ``u: (N, m)`` in ``system.controls`` order.
    """

    def __init__(self, aircraft: Aircraft, condition: FlightCondition, system: System):
        self.aircraft = aircraft
        self.condition = condition
        self.system = system
        ac = aircraft
        inertia = np.array([[ac.Ixx, 0.0, -ac.Ixz], [0.0, ac.Iyy, 0.0], [-ac.Ixz, 0.0, ac.Izz]])
        self.inertia = inertia
        self.inertia_inv = np.linalg.inv(inertia)
        self.rho = condition.air.rho
        self.a = condition.air.a
        self.g = condition.air.g
        self.weight = ac.mass * self.g

    # -- pieces -------------------------------------------------------------------
    def _split(self, x, u, condition=None):
        if self.system is FULL:
            p, q, r, alpha, beta, V, theta, phi = x.T
            de, da, dr, thr = u.T
        else:
            p, q, r, alpha, beta = x.T
            V = np.broadcast_to((condition or self.condition).V, p.shape) * 1.0
            theta = phi = None
            de, da, dr = u.T
            thr = None
        return p, q, r, alpha, beta, V, theta, phi, de, da, dr, thr

    def forces(self, x, u, rows=None):
        """Body-axis specific forces (m/s^2) and moments (N m) acting on the airframe.

        Returns (ax, ay, az, L, M, N): aerodynamic plus thrust, gravity not included.  ``rows``:
        which rows of a stacked condition x and u are (None: all, in order).
        """
        ac = self.aircraft
        cond = self.condition
        if rows is not None and np.ndim(cond.altitude) > 0:
            cond = take_conditions(cond, rows)
        p, q, r, alpha, beta, V, theta, phi, de, da, dr, thr = self._split(x, u, cond)
        # the one call into the build-up (its interface: engine/models/base.py)
        X, Y, Z, L, M, N = ac.model.loads(alpha, beta, p, q, r, V, de, da, dr, thr, cond, ac.x_cg - ac.x_cg_ref)
        return X / ac.mass, Y / ac.mass, Z / ac.mass, L, M, N

    def f(self, x: np.ndarray, u: np.ndarray, blocks=None) -> np.ndarray:
        """State derivative xdot, (N, n), SI."""
        return self.f_and_load(x, u, blocks)[0]

    def f_and_load(self, x: np.ndarray, u: np.ndarray, blocks=None):
        """xdot (N, n) and the body-axis load factors (n_z, n_y) of the same evaluation.
        ``blocks`` (B, groups): the rows are point-major blocks of B, and the blocks of each group
        have equal build-up inputs (they differ in theta or phi only): ``blocks.loads_blocks``."""
        x = np.atleast_2d(x)
        u = np.atleast_2d(u)
        p, q, r, alpha, beta, V, theta, phi, *_ = self._split(x, u)
        if blocks is None:
            ax, ay, az, L, M, N = self.forces(x, u)
        else:
            ax, ay, az, L, M, N = loads_blocks(self.forces, x, u, *blocks)
        load = (-az / self.g, ay / self.g)
        ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
        ub, vb, wb = V * ca * cb, V * sb, V * sa * cb
        if theta is not None:
            ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
            ax = ax - self.g * st
            ay = ay + self.g * ct * sp
            az = az + self.g * ct * cp
        udot = r * vb - q * wb + ax
        vdot = p * wb - r * ub + ay
        wdot = q * ub - p * vb + az
        Vdot = (ub * udot + vb * vdot + wb * wdot) / V
        betadot = (V * vdot - vb * Vdot) / (V * V * cb)
        alphadot = (ub * wdot - wb * udot) / (ub * ub + wb * wb)
        # rotational dynamics: I w' = M - w x (I w + h)
        I = self.inertia
        hx = I[0, 0] * p + I[0, 2] * r + self.aircraft.h_x
        hy = I[1, 1] * q
        hz = I[2, 0] * p + I[2, 2] * r
        m1 = L - (q * hz - r * hy)
        m2 = M - (r * hx - p * hz)
        m3 = N - (p * hy - q * hx)
        Ji = self.inertia_inv
        pdot = Ji[0, 0] * m1 + Ji[0, 2] * m3
        qdot = Ji[1, 1] * m2
        rdot = Ji[2, 0] * m1 + Ji[2, 2] * m3
        if theta is None:
            return np.stack([pdot, qdot, rdot, alphadot, betadot], axis=-1), load
        thetadot = q * cp - r * sp
        phidot = p + (q * sp + r * cp) * np.tan(theta)
        return np.stack([pdot, qdot, rdot, alphadot, betadot, Vdot, thetadot, phidot], axis=-1), load

    def outputs(self, x: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """Maneuver parameters of the points: omega_v, n_z, n_y always; gamma, turn_rate,
        radius for the full system.  Each (N,), SI / radians."""
        x = np.atleast_2d(x)
        u = np.atleast_2d(u)
        p, q, r, alpha, beta, V, theta, phi, *_ = self._split(x, u)
        out = {
            "alpha": alpha, "beta": beta, "V": V,
            "omega_v": omega_v(p, q, r, alpha, beta),
        }
        _, ay, az, *_ = self.forces(x, u)
        out["n_z"] = -az / self.g
        out["n_y"] = ay / self.g
        if theta is not None:
            out["phi"] = phi
            out["theta"] = theta
            out["gamma"] = flight_path_angle(alpha, beta, theta, phi)
            out["turn_rate"] = turn_rate(q, r, theta, phi)
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # straight flight: R infinite
                out["radius"] = V * np.cos(out["gamma"]) / out["turn_rate"]
        return out


def omega_v(p, q, r, alpha, beta):
    """Velocity-vector roll rate: body rate projected on the unit velocity vector
    (cos a cos b, sin b, sin a cos b).  The paper prints q cos(alpha) sin(beta) for the middle
    term; the projection gives q sin(beta)."""
    return p * np.cos(alpha) * np.cos(beta) + q * np.sin(beta) + r * np.sin(alpha) * np.cos(beta)


def flight_path_angle(alpha, beta, theta, phi):
    """Paper eq. (8): sin g = ca cb st - sb sp ct - sa cb cp ct."""
    s = (np.cos(alpha) * np.cos(beta) * np.sin(theta) - np.sin(beta) * np.sin(phi) * np.cos(theta)
         - np.sin(alpha) * np.cos(beta) * np.cos(phi) * np.cos(theta))
    return np.arcsin(np.clip(s, -1.0, 1.0))


def turn_rate(q, r, theta, phi):
    """Paper eq. (9): Omega = psidot = (q sin phi + r cos phi) / cos theta."""
    return (q * np.sin(phi) + r * np.cos(phi)) / np.cos(theta)
