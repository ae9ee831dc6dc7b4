"""Start guesses of the trim problem: level-ish flight at the given maneuver parameters (alpha
5 deg, beta 0 unless given; the reduced system's body rates from Omega_V; the full system's V from
the flight condition, phi from the turn rate's coordinated bank, throttle 0.5 or a glide's 0)."""
from __future__ import annotations

import math

import numpy as np

from .equations import REDUCED


def default_guess(problem, y: np.ndarray) -> np.ndarray:
    """A start guess for each row of y (N, k): level-ish flight at the given parameters."""
    y = np.atleast_2d(y)
    N = y.shape[0]
    c = dict(zip(problem.constraint_names, y.T))
    n = problem.system.n
    z = np.zeros((N, n + problem.system.m))
    alpha = c.get("alpha", np.full(N, 5.0 * math.pi / 180))
    beta = c.get("beta", np.zeros(N))
    z[:, 3], z[:, 4] = alpha, beta
    if problem.system is REDUCED:
        w = c.get("omega_v", np.zeros(N))
        z[:, 0] = w * np.cos(alpha) * np.cos(beta)
        z[:, 1] = w * np.sin(beta)
        z[:, 2] = w * np.sin(alpha) * np.cos(beta)
        return z
    V = c.get("V", np.broadcast_to(problem.condition.V, (N,)))
    gamma = c.get("gamma", np.full(N, -0.05 if problem.glide else 0.0))   # a glide: about -3 deg
    if "turn_rate" in c:
        omega = c["turn_rate"]
    elif "radius" in c:
        omega = V * np.cos(gamma) / c["radius"]
    else:
        omega = np.zeros(N)
    g = problem.condition.air.g
    phi = c.get("phi", np.arctan(V * omega / g))
    theta = gamma + alpha * np.cos(phi)
    z[:, 5], z[:, 6], z[:, 7] = V, theta, phi
    z[:, 0] = -omega * np.sin(theta)
    z[:, 1] = omega * np.sin(phi) * np.cos(theta)
    z[:, 2] = omega * np.cos(phi) * np.cos(theta)
    z[:, n + 3] = 0.0 if problem.glide else 0.5  # throttle
    return z


__all__ = ["default_guess"]
