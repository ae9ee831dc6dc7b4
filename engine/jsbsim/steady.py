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
root JSBSim's time marching settles on), then paired secant steps in that bracket to 1e-13 relative.
"""
from __future__ import annotations

import numpy as np

HP = 550.0   # ft lbf/s per hp
GRID = 28
ITERATIONS = 60
MEMO = 3           # solves whose steady states seed the next (a Newton step's batch and those between)
SEED_PAIR = 1e-7   # the seed's pair: seed (1 -+ SEED_PAIR)
SEED_WINDOW = 8    # the seeds' candidates each side along a projection of the inputs
PAIR = 0.2   # tau's factor (the error a secant step leaves, relative to its change squared)


def solve_bracketed(f, lo, hi, rtol=1e-13, seed=None):
    """Roots of f in [lo, hi], lo, hi arrays (N,): the highest sign change from f > 0 to f <= 0
    on a geometric grid, then paired secant steps inside that bracket to a width of ``rtol``.

    ``f(x, rows)`` is the function at values ``x`` for the points ``rows`` (indices into the N
    points, one a value): the grid search evaluates every point at all its grid values in one
    call, then each step evaluates the points still live at two values in one call, x -+ tau
    around the current estimate x, tau = PAIR (last change of x)^2 / x (about the error
    left after a superlinear step, at least rtol / 4).  Both values narrow the bracket (their
    signs), the secant through them is the next estimate (inside the bracket, else the bracket's
    own secant, else its middle); once the pair straddles the root the bracket is the pair.
    From the grid's 13 % cells that is 3-4 calls to 1e-13 where Illinois' regula falsi took
    7-35 (it stalled when one end's value was already ~0: the secant then fell on that end and
    the bracket was halved from the other, ~20 halvings).  Where f does not change sign on the
    grid the end with the smaller |f| is returned.

    ``seed`` (N,) (NaN: none): a guess at each root, e.g. the root of a point with nearly the
    same inputs.  The grid call also evaluates x = seed (1 -+ SEED_PAIR); where that pair lies in
    the grid's cell it narrows the bracket and its secant is the first estimate (the root is
    still the one in the grid's cell: the seed only shortens the way to it)."""
    n = np.size(lo)
    t = np.linspace(0.0, 1.0, GRID)[:, None]
    if n and np.all(lo == lo[0]) and np.all(hi == hi[0]):   # one grid for all (the same values)
        xs = np.broadcast_to(lo[0] * (hi[0] / lo[0]) ** t, (GRID, n))
    else:
        xs = lo[None, :] * (hi / lo)[None, :] ** t
    seed = np.full(n, np.nan) if seed is None else np.asarray(seed, dtype=float)
    sp = np.flatnonzero(np.isfinite(seed) & (seed > lo) & (seed < hi))
    sx = np.concatenate([seed[sp] * (1.0 - SEED_PAIR), seed[sp] * (1.0 + SEED_PAIR)])
    v = f(np.concatenate([xs.ravel(), sx]), np.concatenate([np.tile(np.arange(n), GRID), sp, sp]))
    fs = v[:GRID * n].reshape(GRID, n)
    change = (fs[:-1] > 0) & (fs[1:] <= 0)
    idx = np.where(change.any(axis=0), GRID - 2 - np.argmax(change[::-1], axis=0), -1)
    cols = np.arange(n)
    ok = idx >= 0
    i = np.where(ok, idx, 0)
    a, b = xs[i, cols], xs[i + 1, cols]      # a < b, f(a) > 0 >= f(b)
    fa, fb = fs[i, cols], fs[i + 1, cols]
    end = np.where(np.abs(fs[0]) < np.abs(fs[-1]), xs[0], xs[-1])
    x = _inside(_secant(a, fa, b, fb), a, b, rtol)
    dx = 0.5 * (b - a)
    if sp.size:
        k = sp.size
        x1, x2, f1, f2 = sx[:k], sx[k:], v[GRID * n:GRID * n + k], v[GRID * n + k:]
        use = ok[sp] & (x1 > a[sp]) & (x2 < b[sp])
        sp, x1, x2, f1, f2 = sp[use], x1[use], x2[use], f1[use], f2[use]
        a[sp], fa[sp], b[sp], fb[sp], xn = _narrowed(a[sp], fa[sp], b[sp], fb[sp], x1, f1, x2, f2, rtol)
        dx[sp], x[sp] = np.abs(xn - 0.5 * (x1 + x2)), xn
    live = np.flatnonzero(ok)
    for _ in range(ITERATIONS):
        if live.size == 0:
            break
        xl, al, bl, fal, fbl = x[live], a[live], b[live], fa[live], fb[live]
        eps = 0.25 * rtol * bl
        tau = np.minimum(np.maximum(PAIR * dx[live] ** 2 / xl, eps), 0.25 * (bl - al))
        x1, x2 = np.maximum(xl - tau, al + eps), np.minimum(xl + tau, bl - eps)
        v = f(np.concatenate([x1, x2]), np.concatenate([live, live]))
        f1, f2 = v[:live.size], v[live.size:]
        al, fal, bl, fbl, xn = _narrowed(al, fal, bl, fbl, x1, f1, x2, f2, rtol)
        xn = np.where(f1 == 0, x1, np.where(f2 == 0, x2, xn))
        a[live], b[live], fa[live], fb[live] = al, bl, fal, fbl
        dx[live], x[live] = np.abs(xn - xl), xn
        live = live[~((bl - al <= rtol * np.abs(bl)) | (f1 == 0) | (f2 == 0))]
    return np.where(ok, x, end)


def _narrowed(a, fa, b, fb, x1, f1, x2, f2, rtol):
    """The bracket [a, b] (f(a) > 0 >= f(b)) narrowed by the values at x1 < x2 inside it, and the
    next estimate: the secant through them inside the new bracket, else the bracket's secant."""
    for xi, fi in ((x1, f1), (x2, f2)):
        up, down = (fi > 0) & (xi > a), (fi <= 0) & (xi < b)
        a, fa = np.where(up, xi, a), np.where(up, fi, fa)
        b, fb = np.where(down, xi, b), np.where(down, fi, fb)
    xn = _secant(x1, f1, x2, f2)
    return a, fa, b, fb, np.where((xn > a) & (xn < b), xn, _inside(_secant(a, fa, b, fb), a, b, rtol))


def _secant(a, fa, b, fb):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fa != fb, b - fb * (b - a) / (fb - fa), 0.5 * (a + b))


def _inside(x, a, b, rtol):
    """x kept rtol / 4 inside [a, b] (the bracket's secant falls on an end, by rounding, when that
    end's value is ~0: the next pair then straddles the root), the middle where x is not finite."""
    e = np.minimum(0.25 * rtol * np.abs(b), 0.25 * (b - a))
    return np.where(np.isfinite(x), np.minimum(np.maximum(x, a + e), b - e), 0.5 * (a + b))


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
        self._recent = ()   # the last MEMO solves' distinct inputs and steady states: seeds for the next
        self._memo = None   # (inputs, speeds, blade angles) of those, concatenated

    def __getstate__(self):   # the seeds stay in their process
        return {k: v for k, v in self.__dict__.items() if k not in ("_recent", "_memo")} | {"_recent": (), "_memo": None}

    def _sfx(self):
        return f"[{self.index}]" if self.index else ""

    def steady(self, env, throttle, cg_in):
        """The steady state at each point (cached in the batch): dict of arrays (N,)."""
        key = f"__propunit{self.index}"
        if key in env.values:
            return env.values[key]
        n = env.n
        prop = self.prop
        local = prop.local_velocity(env, cg_in)
        vel = local[0]
        rho = env.get("atmosphere/rho-slugs_ft3") * np.ones(n)
        a = env.get("atmosphere/a-fps") * np.ones(n)
        throttle = np.broadcast_to(np.asarray(throttle, dtype=float), (n,))
        extra = self.engine.inputs(env, self._sfx()) if hasattr(self.engine, "inputs") else {}
        power = EnginePower(self.engine, env, throttle, extra)
        governed = prop.variable and prop.constant_speed
        if governed:
            advance = np.broadcast_to(np.asarray(env.get("fcs/advance-pos-norm" + self._sfx()), dtype=float), (n,))
            gov = prop.min_rpm + (prop.max_rpm - prop.min_rpm) * advance
        # the points whose balance has the same inputs (a Jacobian's rows perturbing a surface, or
        # a rate the propeller does not see) are solved once: same inputs, same steady state
        cols = [vel, rho, a, throttle] + ([gov] if governed else []) + power.inputs()
        keys = np.stack([np.broadcast_to(c, (n,)) for c in cols], axis=1)
        first, inverse = _distinct(keys)
        keys, m, g = keys[first], first.size, prop.gear_ratio
        seed_rpm, seed_pitch = self._seeds(keys)

        def balance(rpm, pitch, rows=None):
            """Power surplus (ft lbf/s) at propeller speeds and blade angles given for the
            distinct points ``rows`` (indices into ``first``, one a value; all of them if None)."""
            r = first if rows is None else first[rows]
            return power(rpm * g, r) * HP - prop.power(rpm, pitch, vel[r], rho[r], a[r])

        lo = np.full(m, self.rpm_span[0])
        hi = np.full(m, self.rpm_span[1])
        pitch = np.full(m, prop.min_pitch)
        if governed:
            gov_m = gov[first]
            at_stop = balance(np.tile(gov_m, 2), np.repeat([prop.min_pitch, prop.max_pitch], m),
                              np.tile(np.arange(m), 2))
            at_stop_lo = at_stop[:m] <= 0   # cannot hold gov even at fine pitch
            at_stop_hi = at_stop[m:] >= 0   # over-speeds even at coarse pitch
            free = at_stop_lo | at_stop_hi   # at a pitch stop: the speed is free, else it is gov
            pitch = np.where(at_stop_lo, prop.min_pitch, prop.max_pitch)
            held = np.flatnonzero(~free)     # only the points whose result is kept are solved
            if held.size:
                pitch[held] = self._pitch(balance, gov_m, held, seed_pitch)
            rpm = gov_m.copy()
            spin = np.flatnonzero(free)
            if spin.size:
                rpm[spin] = self._rpm(balance, pitch, lo, hi, seed_rpm, spin)
        else:
            rpm = self._rpm(balance, pitch, lo, hi, seed_rpm)
        fine = np.all(np.isfinite(keys), axis=1) & np.isfinite(rpm) & np.isfinite(pitch)
        cur = (keys[fine], rpm[fine], pitch[fine])
        self._recent = (self._recent + (cur,))[-MEMO:]
        self._memo = tuple(np.concatenate(p) for p in zip(*self._recent))
        rpm, pitch = rpm[inverse], pitch[inverse]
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
        p_eng = EnginePower(self.engine, env, s["throttle"], s["extra"])(rpm * self.prop.gear_ratio) * HP
        rho, a = env.get("atmosphere/rho-slugs_ft3"), env.get("atmosphere/a-fps")
        p_abs = self.prop.power(rpm, s["pitch"], s["local"][0], rho, a)
        return (p_eng - p_abs) / np.maximum(np.abs(p_abs), 1.0)

    def _seeds(self, keys):
        """(propeller speed, blade angle) at the nearest of the last solves' inputs to each row of
        ``keys`` (Euclidean, in units of each input's spread), NaN where there is none.  Newton
        evaluates a point again a step away, its Jacobian's rows a perturbation away: their
        seeds are within ~1e-6 of the root where the solver's grid cells are 13 % wide."""
        memo = self._memo
        none = np.full(keys.shape[0], np.nan)
        if memo is None or memo[0].shape[1] != keys.shape[1] or memo[0].shape[0] == 0:
            return none, none
        old, rpm, pitch = memo
        fine = np.flatnonzero(np.all(np.isfinite(keys), axis=1))
        both = np.concatenate([old, keys[fine]])
        low, scale = both.min(axis=0), np.ptp(both, axis=0)
        scale[scale == 0] = 1.0
        X, Y = (keys[fine] - low) / scale, (old - low) / scale
        # candidates: the memo's rows nearest along one projection (rows a small step apart are
        # near along it too), SEED_WINDOW each side; of those the nearest in all inputs
        w = 1.0 + np.arange(X.shape[1]) / np.pi
        proj = Y @ w
        order = np.argsort(proj, kind="stable")
        at = np.searchsorted(proj[order], X @ w)
        cand = order[np.clip(at[:, None] + np.arange(-SEED_WINDOW, SEED_WINDOW)[None, :], 0, len(order) - 1)]
        j = cand[np.arange(fine.size), np.argmin(((Y[cand] - X[:, None, :]) ** 2).sum(axis=2), axis=1)]
        out_rpm, out_pitch = none.copy(), none.copy()
        out_rpm[fine], out_pitch[fine] = rpm[j], pitch[j]
        return out_rpm, out_pitch

    def _rpm(self, balance, pitch, lo, hi, seed=None, pts=None):
        """Propeller speeds of the distinct points ``pts`` (all if None) at blade angles ``pitch``."""
        if pts is None:
            return solve_bracketed(lambda x, rows: balance(x, pitch[rows], rows), lo, hi, seed=seed)
        return solve_bracketed(lambda x, rows: balance(x, pitch[pts[rows]], pts[rows]), lo[pts], hi[pts],
                               seed=None if seed is None else seed[pts])

    def _pitch(self, balance, gov, pts, seed=None):
        """Blade angles holding the governed speeds ``gov`` of the distinct points ``pts`` (power
        absorbed rises with the angle)."""
        p = self.prop
        lo = np.full(pts.size, p.min_pitch)
        hi = np.full(pts.size, p.max_pitch)
        shift = 1.0 - p.min_pitch   # the solver's grid is geometric: work on angle + shift > 0
        return solve_bracketed(lambda x, rows: balance(gov[pts[rows]], x - shift, pts[rows]),
                               lo + shift, hi + shift, seed=None if seed is None else seed[pts] + shift) - shift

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


class EnginePower:
    """The engine's shaft power (hp) against its speed at each point's throttle, the parts that do
    not depend on the speed computed once (``engine.curve``).  Throttle positions in [0, 1]; beyond,
    continued with the secant slope of the last 0.1 (the lever stops there: no attainable point
    sees it, but Newton's iterate can come back where a piston's manifold pressure would fall
    again past full throttle)."""

    def __init__(self, eng, env, throttle, extra):
        t = np.clip(throttle, 0.0, 1.0)
        self.curve = eng.curve(env, t, **extra)
        self.excess = np.where(throttle > 1.0, throttle - 1.0, np.where(throttle < 0.0, throttle, 0.0))
        self.ends = None
        if np.any(t != throttle):   # the end interval's two curves, one call: (1, 0.9) above, (0.1, 0) below
            up = throttle > 1.0
            self.ends = eng.curve(env, np.where(up, 1.0, 0.1), **extra).stacked(
                eng.curve(env, np.where(up, 0.9, 0.0), **extra), np.size(throttle))

    def inputs(self) -> list:
        """The per-point values the power depends on besides the speed (arrays or scalars)."""
        return list(self.curve.parts.values())

    def __call__(self, rpm, rows=None):
        """Power (hp) at engine speeds ``rpm`` for the points ``rows`` (indices; all if None)."""
        hp = self.curve(rpm, rows)
        if self.ends is None:
            return hp
        ex = self.excess if rows is None else self.excess[rows]
        out = np.flatnonzero(ex)
        if out.size:
            r = out if rows is None else rows[out]
            x = np.broadcast_to(rpm, ex.shape)[out]
            v = self.ends(np.concatenate([x, x]), np.concatenate([r, r + self.excess.size]))
            hp = np.array(np.broadcast_to(hp, ex.shape), dtype=float)
            hp[out] += (v[:out.size] - v[out.size:]) / 0.1 * ex[out]
        return hp


class SpeedCurve:
    """An engine's power against its speed at N points: ``parts``, the per-point values that do
    not depend on the speed (arrays (N,) or scalars), computed once (``engine.curve``)."""

    parts: dict

    def taken(self, rows) -> dict:
        """The parts at the points ``rows`` (indices, repeats allowed; all, as they are, if None)."""
        if rows is None:
            return self.parts
        return {k: v[rows] if np.size(v) > 1 else v for k, v in self.parts.items()}

    def stacked(self, other: "SpeedCurve", n: int) -> "SpeedCurve":
        """One curve of this curve's n points followed by ``other``'s (rows n.. are other's)."""
        out = object.__new__(type(self))
        out.__dict__.update(self.__dict__)
        out.parts = {k: np.concatenate([np.broadcast_to(v, (n,)), np.broadcast_to(other.parts[k], (n,))])
                     for k, v in self.parts.items()}
        return out


def _distinct(rows: np.ndarray):
    """(index of each distinct row's first occurrence, index of each row's distinct row): rows
    equal in their bytes (a -0.0 stays apart from 0.0: solved twice, to the same value)."""
    rows = np.ascontiguousarray(rows)
    raw = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
    _, first, inverse = np.unique(raw, return_index=True, return_inverse=True)
    return first, inverse.ravel()
