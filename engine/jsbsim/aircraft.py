"""JSBSim models as aeset ``Aircraft``: ``jsbsim:NAME`` (a model of the installed jsbsim
package) or ``jsbsim:PATH.xml``, their support status and the state region X from the tables.

The cg: aeset's ``x_cg`` is a fraction of cbar; for a JSBSim aircraft the aero reference point
(AERORP) is taken as 0.25 and JSBSim's loaded cg as 0.25 + (x_cg - x_AERORP) / cbar (structural
x, aft positive); ``x_cg_ref`` is that loaded cg, so ``with_x_cg`` moves the cg along body x
from JSBSim's.  No rotor momentum (JSBSim's turbines carry none): h_x = 0.
X: alpha and beta ranges are where every aerodynamic table indexed by them is defined (the
intersection of their breakpoint ranges; JSBSim clamps beyond, so a point outside is
state_outside); Mach tables in JSBSim models are mostly corrections defined over the transonic
range and meant to clamp (the f16's Clb_M spans M 0.6..1.2), so the Mach range is their union;
a variable no table reads gets the default range (beta +-30 deg, Mach 0.05..3).
"""
from __future__ import annotations

import hashlib
import importlib.util
import math
from pathlib import Path

import numpy as np

from ..units import DEG, FT, LBF, SLUG
from .model import JSBSimModel, norm
from .state import state_inputs
from .xml import JSBSimError

PREFIX = "jsbsim:"
KG_PER_LB = 0.45359237
SLUG_FT2 = SLUG * FT * FT
DEFAULT_BETA = (-30 * DEG, 30 * DEG)
DEFAULT_MACH = (0.05, 3.0)
RATE_MAX = 720 * DEG
# products of inertia Ixy, Iyz of a propeller aircraft below this fraction of Ixx, Iyy (a pilot in the
# left seat of a light aircraft) are left out of the equations of motion (they take a symmetric
# airframe); the cg keeps its lateral offset.  Jets: none allowed (1e-9, round-off).
ASYMMETRY = 0.01


def package_root() -> Path | None:
    spec = importlib.util.find_spec("jsbsim")
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def shipped_models() -> dict[str, Path]:
    """name -> XML path of every <fdm_config> model in the installed jsbsim package."""
    root = package_root()
    out = {}
    if root is None:
        return out
    for d in sorted((root / "aircraft").iterdir()):
        f = shipped_model(d.name, root)
        if f is not None:
            out[d.name] = f
    return out


def shipped_model(name: str, root: Path | None = None) -> Path | None:
    """The XML path of the installed jsbsim package's model ``name``, None if it has none."""
    root = package_root() if root is None else root
    f = None if root is None else root / "aircraft" / name / f"{name}.xml"
    return f if f is not None and f.is_file() and b"<fdm_config" in f.read_bytes()[:4000] else None


def resolve(spec: str) -> tuple[str, Path]:
    """``jsbsim:f16`` or ``jsbsim:PATH.xml`` -> (key, path)."""
    rest = spec[len(PREFIX):]
    if rest.endswith(".xml"):
        p = Path(rest).expanduser()
        if not p.is_file():
            raise JSBSimError(f"JSBSim model file {rest} not found")
        return p.stem, p
    f = shipped_model(rest) if rest and "/" not in rest and "\\" not in rest and rest not in (".", "..") else None
    if f is None:   # only then the whole list (reading every model's file), for the message
        models = shipped_models()
        raise JSBSimError(f"unknown JSBSim model {rest!r}; shipped: {', '.join(models) or 'none (jsbsim not installed)'}")
    return rest, f


class JSBSimBuildup:
    """The model as the equations of motion call it: ``loads`` returns body forces and moments."""

    def __init__(self, model: JSBSimModel, config: dict | None = None):
        self.m = model
        self.config = dict(config or {})   # {JSBSim command property: value} (config.commands)
        # no engine and no airbrake: nothing the throttle moves (trim.TrimProblem: a glide's gamma is a result)
        self.thrustless = not model.engines and not model.bindings.brake

    def env_for(self, alpha, beta, p, q, r, V, controls: dict, condition, dx_cg: float, config=None):
        m = self.m
        n = np.size(alpha)
        air = condition.air
        st = state_inputs(m, alpha, beta, p, q, r, V, condition.altitude,
                          rho=air.rho, a=air.a, T=air.temperature)
        cuts = m.bindings.cuts(controls, self.config if config is None else config)
        env = m.env(n, st, cuts)
        shift = np.array([dx_cg * m.cbar * 12.0, 0.0, 0.0])
        env.values["__cg_in"] = m.mass.cg_in + shift   # where the propellers' local flow is taken
        return env, shift

    def loads(self, alpha, beta, p, q, r, V, elevator, aileron, rudder, throttle, condition, dx_cg):
        """Body-axis force (N) and moment about the cg (N m), aerodynamic plus thrust; each (N,).

        ``throttle`` None: no thrust (the reduced system)."""
        u = {"elevator": elevator, "aileron": aileron, "rudder": rudder,
             "throttle": 0.0 if throttle is None else throttle}
        if throttle is None and np.ndim(V) == 1 and V.size > 1 and np.all(V == V[0]):
            # the reduced system's one airspeed: everything that reads only V and the air (qbar,
            # Mach, the Mach tables, the calibrated airspeed of the flap schedule) is computed
            # once, as one element broadcast over the batch (the same numbers)
            V = V[:1]
        env, shift = self.env_for(alpha, beta, p, q, r, V, u, condition, dx_cg, self.config)
        F, M = self.m.aero_body(env, shift)
        if throttle is not None:
            Ft, Mt = self.m.thrust_body(env, throttle, shift)
            F, M = F + Ft, M + Mt
        F = F * LBF
        M = M * (LBF * FT)
        return F[0], F[1], F[2], M[0], M[1], M[2]

    def coefficients(self, *a, **k):
        raise NotImplementedError("a JSBSim aircraft gives forces through loads(), not coefficients")

    def thrust(self, altitude, mach, throttle):
        """Total steady thrust (N) of the engines at altitude (m), Mach and throttle (arrays),
        in JSBSim's atmosphere (its thrust tables read Mach and density altitude)."""
        from . import atmosphere as jatm

        m = self.m
        mach = np.atleast_1d(np.asarray(mach, dtype=float))
        z = np.zeros(mach.size)
        V = mach * jatm.air_english(altitude / FT)["a"] * FT
        st = state_inputs(m, z, z, z, z, z, V, altitude)
        u = {"elevator": z, "aileron": z, "rudder": z, "throttle": np.broadcast_to(throttle, mach.shape)}
        env = m.env(mach.size, st, m.bindings.cuts(u, self.config))
        F, _ = m.thrust_body(env, u["throttle"])
        return np.linalg.norm(F, axis=0) * LBF

    def thrust_at_state(self, problem, x, u) -> float:
        """The engines' total thrust (N) at one equilibrium (x, u of the problem's system)."""
        one = np.ones(1)
        s = dict(zip(problem.system.states, np.asarray(x, dtype=float)))
        c = {k: one * v for k, v in zip(problem.system.controls, np.asarray(u, dtype=float))}
        env, _ = self.env_for(*(one * s[k] for k in ("alpha", "beta", "p", "q", "r")), one * s.get("V", problem.condition.V),
                              c, problem.condition, problem.aircraft.x_cg - problem.aircraft.x_cg_ref)
        return sum(float(np.ravel(env.get("propulsion/engine" + (f"[{e.index}]" if e.index else "") + "/thrust-lbs"))[0])
                   for e in self.m.engines) * LBF


def table_ranges(model: JSBSimModel) -> dict[str, tuple[float, float]]:
    """The intersection of the breakpoint ranges of every aerodynamic table per input (SI, rad)."""
    ranges: dict[str, list] = {}
    seen = set()

    def walk(e):
        if id(e) in seen:
            return
        seen.add(id(e))
        if e.table is not None:
            for arg, bp in zip(e.args, e.table.bp):
                for name, _ in arg.refs:
                    ranges.setdefault(norm(name), []).append((bp[0], bp[-1]))
        for sub in getattr(e, "subs", ()):
            walk(sub)

    for terms in model.force_terms + model.moment_terms:
        for e in terms:
            walk(e)
    for name in model.needed:
        if name in model.functions:
            walk(model.functions[name])
    out = {}
    conv = {"aero/alpha-rad": ("alpha", 1.0), "aero/alpha-deg": ("alpha", DEG), "aero/beta-rad": ("beta", 1.0),
            "aero/beta-deg": ("beta", DEG), "aero/mag-beta-rad": ("|beta|", 1.0),
            "aero/mag-beta-deg": ("|beta|", DEG), "velocities/mach": ("mach", 1.0)}
    for prop, spans in ranges.items():
        if prop in conv:
            key, f = conv[prop]
            if key == "mach":   # Mach tables are corrections over the transonic range, meant to clamp
                lo, hi = min(s[0] for s in spans) * f, max(s[1] for s in spans) * f
            else:
                lo, hi = max(s[0] for s in spans) * f, min(s[1] for s in spans) * f
            if key in out:
                lo, hi = max(lo, out[key][0]), min(hi, out[key][1])
            out[key] = (lo, hi)
    if "|beta|" in out:
        b = out.pop("|beta|")[1]
        lo, hi = out.get("beta", (-b, b))
        out["beta"] = (max(lo, -b), min(hi, b))
    return out


def _tables(model: JSBSimModel):
    seen, stack = set(), [e for terms in model.force_terms + model.moment_terms for e in terms]
    stack += [model.functions[n] for n in model.needed if n in model.functions]
    while stack:
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        if e.table is not None:
            yield e
        stack += list(e.subs)


def _extend_beyond_limits(model: JSBSimModel, lo, hi, X=None):
    """Tables read directly by alpha, beta or a bound surface continue with their end slope
    beyond the table's ends (alpha, beta: X lies inside them) or beyond the surface's limit."""
    spans = {}
    for k, name in enumerate(("elevator", "aileron", "rudder")):
        spans[model.bindings.bind[name]] = (lo[k], hi[k])
    states = {"aero/alpha-rad", "aero/alpha-deg", "aero/beta-rad", "aero/beta-deg"}
    region = {}   # a table narrower than X (a sidecar's region) holds its ends inside X, as JSBSim
    for key, span in (X or {}).items():
        if key in ("alpha", "beta"):
            region[f"aero/{key}-rad"] = span
            region[f"aero/{key}-deg"] = (math.degrees(span[0]), math.degrees(span[1]))
    for e in _tables(model):
        ext = []
        for arg, bp in zip(e.args, e.table.bp):
            name = norm(arg.refs[0][0]) if len(arg.refs) == 1 and not arg.subs and arg.table is None else None
            negated = name is not None and arg.refs[0][1].text.strip().startswith("-")
            if name in states and not negated:
                r = region.get(name, (bp[0], bp[-1]))
                ext.append((min(bp[0], r[0]), max(bp[-1], r[1])))
            elif name in spans and not negated:
                ext.append((min(bp[0], spans[name][0]), max(bp[-1], spans[name][1])))
            else:
                ext.append(None)
        if any(x is not None for x in ext) and bp.size > 1:
            e.table.ext = tuple(x if b.size > 1 else None for x, b in zip(ext, e.table.bp))


def fingerprint(paths) -> str:
    h = hashlib.sha256()
    for p in sorted(set(paths)):
        h.update(Path(p).name.encode())
        h.update(b"\0")
        h.update(Path(p).read_bytes())
    return h.hexdigest()[:16]


_CACHE: dict = {}


def load_jsbsim(spec: str, interpolation: str = "linear"):
    """The ``Aircraft`` of ``jsbsim:NAME`` or ``jsbsim:PATH.xml``; JSBSimError when unsupported.

    ``interpolation`` is how aeset reads its tables (JSBSim's own is linear, the default)."""
    from ..aircraft import Aircraft
    from .functions import TABLE_INTERPOLATION

    key, path = resolve(spec)
    fp = fingerprint(_files(path))
    if (spec, fp, interpolation) in _CACHE:
        return _CACHE[(spec, fp, interpolation)]
    token = TABLE_INTERPOLATION.set(interpolation)
    try:
        m = JSBSimModel(path, key)
    except JSBSimError:
        raise
    except (ValueError, KeyError, IndexError, AttributeError, TypeError, ZeroDivisionError) as e:
        raise JSBSimError(f"{path}: cannot be read by aeset ({type(e).__name__}: {e})") from None
    finally:
        TABLE_INTERPOLATION.reset(token)
    J = m.mass.J
    allowed = ASYMMETRY if any(e.engine.kind in ("piston", "turboprop") for e in m.engines) else 1e-9
    if abs(J[0, 1]) > allowed * J[0, 0] or abs(J[1, 2]) > allowed * J[1, 1]:
        raise JSBSimError(f"{path}: products of inertia Ixy, Iyz are not zero (aeset's equations take a "
                          "symmetric airframe)")
    lo, hi = m.bindings.limits()
    X = table_ranges(m)
    for var, span in m.bindings.side.get("region", {}).items():   # the sidecar's region (its note says why)
        X[var.removesuffix("_deg")] = (math.radians(span[0]), math.radians(span[1]))
    _extend_beyond_limits(m, lo, hi, X)
    x_cg = 0.25 + (m.mass.cg_in[0] - m.aero_rp[0]) / 12.0 / m.cbar
    ac = Aircraft(
        name=spec, label=f"{m.name} (JSBSim {key})",
        caveat=_caveat(m),
        path=path, fingerprint=fp,
        S=m.S * FT * FT, b=m.b * FT, cbar=m.cbar * FT,
        mass=m.mass.weight_lb * KG_PER_LB,
        Ixx=J[0, 0] * SLUG_FT2, Iyy=J[1, 1] * SLUG_FT2, Izz=J[2, 2] * SLUG_FT2, Ixz=-J[0, 2] * SLUG_FT2,
        h_x=0.0, x_cg_ref=x_cg, x_cg=x_cg,
        control_min=lo, control_max=hi,
        alpha_range=X.get("alpha", (-math.pi / 2, math.pi / 2)),
        beta_range=X.get("beta", DEFAULT_BETA),
        mach_range=(max(X["mach"][0], DEFAULT_MACH[0]), X["mach"][1]) if X.get("mach", (0, 0))[1] > 0.1 else DEFAULT_MACH,
        rate_max=RATE_MAX,
        model=JSBSimBuildup(m),
        interpolation=interpolation,
        normalised_controls=tuple(m.bindings.side.get("normalised", ())),
    )
    _CACHE[(spec, fp, interpolation)] = ac
    return ac


def _caveat(m: JSBSimModel) -> str:
    from .config import describe

    cfg = describe(m)
    base = (f"JSBSim model: {'fixed gear down' if m.gear_down else 'gear up'}, flaps and speedbrake retracted unless set"
            + (f" (configuration: {cfg})" if cfg else "") + ", ground effect off, FCS at steady state with "
            "the surfaces as controls; forces checked against JSBSim 1.3.3")
    if m.bindings.side.get("normalised"):
        base += (f"; its {', '.join(m.bindings.side['normalised'])} are the FCS's normalised positions "
                 "(-1..1, not radians: data/jsbsim/" + m.key + ".json)")
    if any(e.engine.kind == "rocket" for e in m.engines):
        base += ("; rocket: steady thrust along the nozzle above its minimum throttle, mass of the file's "
                 "propellant load held fixed")
    J = m.mass.J
    if J[0, 1] or J[1, 2]:
        base += (f"; products of inertia Ixy, Iyz ({abs(J[0, 1] / J[0, 0]):.1e} Ixx, {abs(J[1, 2] / J[1, 1]):.1e} Iyy) "
                 "left out")
    if m.engines:
        return base
    if m.starved:
        base += "; its rocket is starved (no propellant in the file's load)"
    if m.bindings.brake:
        return base + f"; unpowered: throttle is the airbrake ({m.bindings.brake}, 0..1), steady descents only"
    return base + ("; unpowered, no airbrake: in the full system the throttle is held at 0 and gamma is the "
                   "steady glide's result, not a constraint (give V, turn_rate or radius, beta or phi)")


def _files(path: Path) -> list[Path]:
    """The model file and every file next to it or in its Systems/Engines folders it may include."""
    from .controls import SIDECAR_DIR

    out = [path] + [p for p in (SIDECAR_DIR / f"{path.stem}.json",) if p.is_file()]
    for sub in ("Systems", "Engines"):
        d = path.parent / sub
        if d.is_dir():
            out += [p for p in d.iterdir() if p.suffix == ".xml"]
    return out
