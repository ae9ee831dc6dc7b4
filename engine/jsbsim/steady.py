"""An engine driving a propeller at steady state: power absorbed = power delivered, N points at once.

JSBSim time-marches the propeller speed (FGPropeller::Calculate: d(RPM)/dt from the excess torque;
FGPropulsion::GetSteadyState repeats it until the thrust settles).  Its fixed point is solved here
directly, inside the propulsion evaluation, so the trim's unknowns stay those of the equations
of motion (docs/jsbsim.md says why):
- fixed pitch, or variable pitch without a governor (blade angle at minpitch): the propeller
  speed n with P_engine(n G) = P_absorbed(n), G the gear ratio;
- constant speed: the governor holds n = minrpm + (maxrpm - minrpm) advance and the blade angle
  solves the balance; where the engine cannot hold that speed at the blade angle's stop (or
  over-speeds at the other), the angle stays at the stop and n solves the balance.
Roots: the highest sign change from surplus to deficit on a geometric grid of speeds (the stable
root JSBSim's time marching settles on), then bracketed Illinois iterations to 1e-12 relative.
"""
from __future__ import annotations

import numpy as np

HP = 550.0   # ft lbf/s per hp
GRID = 28
ITERATIONS = 60


def solve_bracketed(f, lo, hi, rtol=1e-13):
    """Roots of f in [lo, hi] by the Illinois method, lo, hi arrays (N,).

    ``f(x, rows)`` is the function at values ``x`` for the points ``rows`` (indices into the N
    points, one a value): the grid search evaluates every point at all its grid values in one
    call, then each iteration evaluates only the points whose bracket is still wider than
    ``rtol`` (a point that has converged costs nothing more).  Where f does not change sign on
    the grid the end with the smaller |f| is returned."""
    n = np.size(lo)
    xs = lo[None, :] * (hi / lo)[None, :] ** np.linspace(0.0, 1.0, GRID)[:, None]
    fs = f(xs.ravel(), np.tile(np.arange(n), GRID)).reshape(GRID, n)
    change = (fs[:-1] > 0) & (fs[1:] <= 0)
    idx = np.where(change.any(axis=0), GRID - 2 - np.argmax(change[::-1], axis=0), -1)
    cols = np.arange(n)
    ok = idx >= 0
    i = np.where(ok, idx, 0)
    a, b = xs[i, cols], xs[i + 1, cols]
    fa, fb = fs[i, cols], fs[i + 1, cols]
    end = np.where(np.abs(fs[0]) < np.abs(fs[-1]), xs[0], xs[-1])
    side = np.zeros(n, dtype=int)
    live = np.flatnonzero(ok)
    for _ in range(ITERATIONS):
        if live.size == 0:
            break
        al, bl, fal, fbl = a[live], b[live], fa[live], fb[live]
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(fal != fbl, bl - fbl * (bl - al) / (fbl - fal), 0.5 * (al + bl))
        c = np.where((c > np.minimum(al, bl)) & (c < np.maximum(al, bl)), c, 0.5 * (al + bl))
        fc = f(c, live)
        left = fc * fal > 0     # root in [c, b]
        sl = side[live]
        a[live] = np.where(left, c, al)
        b[live] = np.where(left, bl, c)
        # Illinois: halve the retained end's value when the same end is kept twice
        fb[live] = np.where(left, np.where(sl == 1, 0.5 * fbl, fbl), fc)
        fa[live] = np.where(left, fc, np.where(sl == -1, 0.5 * fal, fal))
        side[live] = np.where(left, 1, -1)
        done = (np.abs(b[live] - a[live]) <= rtol * np.abs(b[live])) | (fc == 0)
        live = live[~done]
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.where(fa != fb, b - fb * (b - a) / (fb - fa), 0.5 * (a + b))
    root = np.where((root >= np.minimum(a, b)) & (root <= np.maximum(a, b)), root, 0.5 * (a + b))
    return np.where(ok, root, end)


class PropUnit:
    """An engine (piston or turboprop) with its propeller: the steady state and its loads."""

    def __init__(self, engine, propeller, index: int):
        self.engine = engine
        self.prop = propeller
        self.index = index
        self.kind = engine.kind
        self.refs = list(engine.refs)
        e = engine
        lo_engine = 0.5 * getattr(e, "idle_rpm", 0.0) or 0.2 * getattr(e, "max_rpm", 1000.0)
        hi_engine = 3.0 * max(getattr(e, "max_rpm", 0.0), self.prop.max_rpm * self.prop.gear_ratio, 1.0)
        self.rpm_span = (max(lo_engine, 1.0) / self.prop.gear_ratio, hi_engine / self.prop.gear_ratio)

    def _sfx(self):
        return f"[{self.index}]" if self.index else ""

    def steady(self, env, throttle, cg_in):
        """The steady state at each point (cached in the batch): dict of arrays (N,)."""
        key = f"__propunit{self.index}"
        if key in env.values:
            return env.values[key]
        n = env.n
        prop, eng = self.prop, self.engine
        local = prop.local_velocity(env, cg_in)
        vel = local[0]
        rho = env.get("atmosphere/rho-slugs_ft3") * np.ones(n)
        a = env.get("atmosphere/a-fps") * np.ones(n)
        throttle = np.broadcast_to(np.asarray(throttle, dtype=float), (n,))
        extra = eng.inputs(env, self._sfx()) if hasattr(eng, "inputs") else {}

        def balance(rpm, pitch, rows=None):
            """Power surplus (ft lbf/s) at propeller speeds and blade angles given for the
            points ``rows`` (indices, one a value; all N points in order if None)."""
            if rows is None:
                rows = np.arange(n)
            pick = (lambda x: np.broadcast_to(x, (n,))[rows])
            p_eng = engine_power(eng, _Rows(env, rows), rpm * prop.gear_ratio, pick(throttle),
                                 {k: pick(v) for k, v in extra.items()}) * HP
            _, p_abs, _, _ = prop.at(rpm, pitch, pick(vel), pick(rho), pick(a))
            return p_eng - p_abs

        lo = np.full(n, self.rpm_span[0])
        hi = np.full(n, self.rpm_span[1])
        pitch = np.full(n, prop.min_pitch)
        if prop.variable and prop.constant_speed:
            advance = np.broadcast_to(np.asarray(env.get("fcs/advance-pos-norm" + self._sfx()), dtype=float), (n,))
            gov = prop.min_rpm + (prop.max_rpm - prop.min_rpm) * advance
            at_stop_lo = balance(gov, np.full(n, prop.min_pitch)) <= 0   # cannot hold gov even at fine pitch
            at_stop_hi = balance(gov, np.full(n, prop.max_pitch)) >= 0   # over-speeds even at coarse pitch
            pitch = self._pitch(balance, gov, n)
            pitch = np.where(at_stop_lo, prop.min_pitch, np.where(at_stop_hi, prop.max_pitch, pitch))
            free = at_stop_lo | at_stop_hi
            rpm = np.where(free, self._rpm(balance, pitch, lo, hi, n), gov)
        else:
            rpm = self._rpm(balance, pitch, lo, hi, n)
        thrust, p_abs, J, mtip = prop.at(rpm, pitch, vel, rho, a)
        vi = prop.induced_velocity(thrust, vel, rho)
        out = {"ct": thrust / (rho * (rpm / 60.0) ** 2 * prop.D ** 4), "rpm": rpm, "pitch": pitch, "thrust": thrust, "power": p_abs, "J": J, "mtip": mtip,
               "vi": vi, "local": local, "throttle": throttle, "extra": extra}
        env.values[key] = out
        return out

    def surplus(self, env, throttle, cg_in, rpm):
        """Power surplus over power absorbed, relative, at propeller speeds ``rpm`` (N,) with the
        steady blade angle: zero at every steady state (there can be several: a windmilling
        propeller's power curve may fold)."""
        s = self.steady(env, throttle, cg_in)
        p_eng = engine_power(self.engine, env, rpm * self.prop.gear_ratio, s["throttle"], s["extra"]) * HP
        rho, a = env.get("atmosphere/rho-slugs_ft3"), env.get("atmosphere/a-fps")
        _, p_abs, _, _ = self.prop.at(rpm, s["pitch"], s["local"][0], rho, a)
        return (p_eng - p_abs) / np.maximum(np.abs(p_abs), 1.0)

    def _rpm(self, balance, pitch, lo, hi, n):
        return solve_bracketed(lambda x, rows: balance(x, pitch[rows], rows), lo, hi)

    def _pitch(self, balance, gov, n):
        """Blade angle holding the governed speed (power absorbed rises with the angle)."""
        p = self.prop
        lo = np.full(n, p.min_pitch)
        hi = np.full(n, p.max_pitch)
        shift = 1.0 - p.min_pitch   # the solver's grid is geometric: work on angle + shift > 0
        return solve_bracketed(lambda x, rows: balance(gov[rows], x - shift, rows),
                               lo + shift, hi + shift) - shift

    def quantity(self, env, what, throttle, cg_in):
        s = self.steady(env, throttle, cg_in)
        g = self.prop.gear_ratio
        table = {"thrust-lbs": s["thrust"], "engine-rpm": s["rpm"] * g, "propeller-rpm": s["rpm"],
                 "prop-induced-velocity_fps": s["vi"], "advance-ratio": s["J"], "blade-angle": s["pitch"],
                 "helical-tip-Mach": s["mtip"], "thrust-coefficient": s["ct"], "power-hp": s["power"] / HP, "propeller-power-ftlbps": s["power"],
                 "propeller-torque-ftlb": -self.prop.sense * s["power"] / np.maximum(0.01, s["rpm"] / 60 * 2 * np.pi)}
        if what == "mixture":
            return s["extra"].get("mixture")
        if what in table:
            return table[what]
        v = self.engine.quantity(env, what, s["rpm"] * g, s["throttle"])
        if v is None:
            raise KeyError(what)
        return v

    def body_loads(self, env, throttle, cg_in):
        s = self.steady(env, throttle, cg_in)
        return self.prop.loads(env, cg_in, s["local"], s["thrust"], s["rpm"], s["power"], s["vi"])


def engine_power(eng, env, rpm, throttle, extra):
    """The engine's shaft power (hp) for throttle positions in [0, 1]; beyond, continued with the
    secant slope of the last 0.1 (the lever stops there: no attainable point sees it, but Newton's
    iterate can come back where a piston's manifold pressure would fall again past full throttle)."""
    t = np.clip(throttle, 0.0, 1.0)
    hp = eng.power_hp(env, rpm, t, **extra)
    if np.any(t != throttle):
        hi = (eng.power_hp(env, rpm, np.ones_like(t), **extra) - eng.power_hp(env, rpm, np.full_like(t, 0.9), **extra)) / 0.1
        lo = (eng.power_hp(env, rpm, np.full_like(t, 0.1), **extra) - eng.power_hp(env, rpm, np.zeros_like(t), **extra)) / 0.1
        hp = hp + np.where(throttle > 1.0, hi * (throttle - 1.0), np.where(throttle < 0.0, lo * throttle, 0.0))
    return hp


class _Rows:
    """An environment view of some of its points, ``rows`` (indices, repeats allowed: the grid
    search asks for every point at several values at once)."""

    def __init__(self, env, rows):
        self.env = env
        self.rows = rows
        self.n = len(rows)

    def get(self, name):
        v = self.env.get(name)
        if np.ndim(v) == 0 or np.size(v) == 1:
            return v
        return v[..., self.rows]
