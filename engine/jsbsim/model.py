"""A JSBSim aircraft as an aeset build-up: body-axis forces and moments for N states at once.

Conventions (JSBSim-Team/jsbsim, src/models/FGAerodynamics.cpp, FGAuxiliary.cpp, FGMassBalance.cpp):
DRAG/SIDE/LIFT are wind-axis sums turned to body axes by F_b = Tw2b (-D, Y, -L); X/Y/Z with
frame BODY (or AXIAL/NORMAL: X = -A, Z = -N) pass through; ROLL/PITCH/YAW are body moments
about the aero reference point, moved to the cg with M += r x F, r the body arm from cg to RP.
Thrust acts along each thruster's direction at its location.  At an equilibrium alphadot =
betadot = 0, ``aero/cl-squared`` is the square of the lift coefficient of the same state (the
fixed point of JSBSim's one-pass lag), retractable gear is up (fixed gear down), ground effect off (h/b taken from
the altitude, far beyond every table's last breakpoint).
English units inside (lbf, ft, slug) as the files are written; ``loads`` returns SI.
"""
from __future__ import annotations

import math

import numpy as np

from .fcs import Component, components, declared
from .functions import COMPILED_TABLES, Env, Expr, bank_tables, compile_function
from .mass import mass_properties, structural_to_body
from .propulsion import Engine, Tank, engine_property
from .xml import JSBSimError, Node, include, parse

LBF = 4.4482216152605
FT = 0.3048
SURFACES = ("elevator", "left-aileron", "right-aileron", "rudder", "flap", "speedbrake", "spoiler", "steer")
COMMANDS = ("elevator", "aileron", "rudder", "flap", "speedbrake", "spoiler", "pitch-trim", "roll-trim",
            "yaw-trim", "steer")
FORCE_AXES = {"DRAG": 0, "SIDE": 1, "LIFT": 2, "X": 0, "Y": 1, "Z": 2, "AXIAL": 0, "NORMAL": 2}
MOMENT_AXES = {"ROLL": 0, "PITCH": 1, "YAW": 2}
UNSUPPORTED_INPUTS: dict = {}


def norm(name: str) -> str:
    n = name.strip().lstrip("/")
    return n[:-3] if n.endswith("[0]") else n


class JSBSimModel:
    """Parsed aircraft: metrics, mass, aerodynamics, propulsion, steady-state FCS."""

    def __init__(self, path, key: str | None = None):
        tables: list = []
        token = COMPILED_TABLES.set(tables)
        try:
            self._build(path, key)
        finally:
            COMPILED_TABLES.reset(token)
        self.banks = bank_tables(tables)   # tables sharing breakpoints and keys, read together
        self.providers = _Providers(self)   # each property's provider resolved once, shared by every Env

    def _build(self, path, key):
        self.path = path
        root = parse(path)
        if root.tag != "fdm_config":
            raise root.fail("not a JSBSim <fdm_config> file")
        self.root = root
        self.name = root.attrs.get("name", path.stem)
        here = path.parent
        from .aircraft import package_root

        pkgs = [here.parent.parent] + ([package_root()] if package_root() else [])
        self.sys_folders = [here, here / "Systems"] + [p / "systems" for p in pkgs]
        self.eng_folders = [here / "Engines", here] + [p / "engine" for p in pkgs]
        self._metrics(root.need("metrics"))
        prop = root.first("propulsion")
        self.tanks = [Tank(t) for t in prop.all("tank")] if prop is not None else []
        engines = [Engine(e, i, self.eng_folders, self.tanks) for i, e in enumerate(prop.all("engine"))] if prop is not None else []
        # a starved rocket (no propellant in the file's load) gives no thrust: the aircraft is unpowered
        self.starved = [e for e in engines if getattr(e.engine, "starved", False)]
        self.engines = [e for e in engines if e not in self.starved]
        self.mass = mass_properties(root.need("mass_balance"), [(t.contents, t.location) for t in self.tanks])
        gr = root.first("ground_reactions")   # fixed gear stays down in flight, retractable gear is up
        self.gear_down = not any(c.child_number("retractable", default=0.0) for c in (gr.all("contact") if gr else []))
        if root.first("buoyant_forces") is not None:
            raise root.first("buoyant_forces").fail("gas cells (buoyant forces) are not supported")
        self._fcs(root)
        self._aero(include(root.need("aerodynamics"), self.sys_folders))
        from .controls import Bindings

        self.key = key or path.stem
        self.needed_raw = self._direct_refs()
        self.bindings = Bindings(self, self.key)
        self._cuts = self.bindings.names
        self._check()

    # -- parts --------------------------------------------------------------------------
    def _metrics(self, m: Node):
        self.S = m.child_number("wingarea", "FT2")
        self.b = m.child_number("wingspan", "FT")
        self.cbar = m.child_number("chord", "FT")
        self.iw = m.child_number("wing_incidence", "RAD", default=0.0)
        self.metrics = {
            "metrics/Sw-sqft": self.S, "metrics/bw-ft": self.b, "metrics/cbarw-ft": self.cbar,
            "metrics/iw-rad": self.iw, "metrics/iw-deg": math.degrees(self.iw),
            "metrics/Sh-sqft": m.child_number("htailarea", "FT2", default=0.0),
            "metrics/lh-ft": m.child_number("htailarm", "FT", default=0.0),
            "metrics/Sv-sqft": m.child_number("vtailarea", "FT2", default=0.0),
            "metrics/lv-ft": m.child_number("vtailarm", "FT", default=0.0),
        }
        mt = self.metrics
        mt["metrics/lh-norm"] = mt["metrics/lh-ft"] / self.cbar
        mt["metrics/lv-norm"] = mt["metrics/lv-ft"] / self.b
        mt["metrics/vbarh-norm"] = mt["metrics/Sh-sqft"] * mt["metrics/lh-ft"] / (self.S * self.cbar)
        mt["metrics/vbarv-norm"] = mt["metrics/Sv-sqft"] * mt["metrics/lv-ft"] / (self.S * self.b)
        self.aero_rp = np.zeros(3)
        for loc in m.all("location"):
            if loc.attrs.get("name") == "AERORP":
                self.aero_rp = np.array(loc.triplet("IN"))

    def _fcs(self, root: Node):
        roots = []
        for tag in ("flight_control", "autopilot", "system"):
            for n in root.all(tag):
                roots.append(include(n, self.sys_folders))
        self.components: list[Component] = components(roots)
        self.declared = {norm(k): v for k, v in declared(roots).items()}
        self.writers: dict[str, Component] = {}
        for c in self.components:   # components run in file order: the last writer's value stands
            for o in c.outputs:
                self.writers[norm(o)] = c

    def _aero(self, aero: Node):
        self.aero_node = aero
        h = aero.first("hysteresis_limits")   # the stall latch on the branch approached from below
        self.hyst_max = h.child_number("max") * (math.pi / 180 if h.attrs.get("unit") == "DEG" else 1.0) if h else math.inf
        for bad in ("aero_ref_pt_shift_x",):
            if aero.first(bad) is not None:
                raise aero.first(bad).fail(f"<{bad}> is not supported")
        self.functions: dict[str, Expr] = {}
        for f in aero.all("function"):
            self.functions[norm(f.attrs.get("name", ""))] = compile_function(f)
        self.force_terms: list[list[Expr]] = [[], [], []]
        self.moment_terms: list[list[Expr]] = [[], [], []]
        names = set()
        self.frame = None
        for ax in aero.all("axis"):
            name = ax.attrs.get("name", "")
            if ax.attrs.get("frame", "BODY" if name in ("X", "Y", "Z", "ROLL", "PITCH", "YAW") else "") not in ("", "BODY"):
                raise ax.fail(f"axis frame {ax.attrs['frame']!r} is not supported (BODY, or DRAG/SIDE/LIFT)")
            for f in ax.all("function"):
                if f.attrs.get("apply_at_cg") == "true":
                    raise f.fail("apply_at_cg functions are not supported")
                e = compile_function(f)
                if f.attrs.get("name"):
                    self.functions[norm(f.attrs["name"])] = e
                if name in MOMENT_AXES:
                    self.moment_terms[MOMENT_AXES[name]].append(e)
                elif name in FORCE_AXES:
                    self.force_terms[FORCE_AXES[name]].append(e)
                else:
                    raise ax.fail(f"unknown axis {name!r}")
            names.add(name)
        if names & {"DRAG", "LIFT"}:
            self.frame = "wind"
        elif names & {"AXIAL", "NORMAL"}:
            self.frame = "axial"
        else:
            self.frame = "body"
        self.force_sign = np.array([-1.0, 1.0, -1.0]) if self.frame in ("wind", "axial") else np.ones(3)

    # -- property resolution --------------------------------------------------------------------
    def provider_refs(self, name: str):
        """The properties the provider of ``name`` reads, or None when ``name`` is a plain input."""
        if name in self.functions:
            return self.functions[name].refs
        if name in self.writers:
            return self.writers[name].refs()
        return None

    def _check(self):
        """Every property the forces read resolves: else refuse naming the element that reads it."""
        seen: set = set()
        stack = [r for terms in self.force_terms + self.moment_terms for e in terms for r in e.refs]
        for e in self.engines:
            stack += e.engine.refs
            stack.append(("fcs/throttle-pos-norm" + (f"[{e.index}]" if e.index else ""), e.node))
        self.needed: list[str] = []
        while stack:
            raw, node = stack.pop()
            name = norm(raw)
            if name in seen:
                continue
            seen.add(name)
            self.needed.append(name)
            if name in UNSUPPORTED_INPUTS:
                raise node.fail(f"property {name} is not supported: {UNSUPPORTED_INPUTS[name]}")
            if name in self.cuts_possible():
                continue
            if name in self.functions:
                stack += self.functions[name].refs
            elif name in self.writers:
                comp = self.writers[name]
                if comp.error:
                    raise comp.node.fail(f"{comp.error} (the aerodynamics reads {name} through it)")
                stack += comp.refs()
            elif not self.is_input(name):
                raise node.fail(f"property {name} is not supported (not a state, control, configuration "
                                "or steady FCS output)")
            else:   # FGFCS links a surface's -pos-rad and -pos-deg, and mag- is |pos|: follow them
                base = name.replace("fcs/mag-", "fcs/")
                stack += [(base[:-3] + t, node) for f, t in (("rad", "deg"), ("deg", "rad")) if base.endswith("-pos-" + f)]
                stack += [(base, node)] if base != name else []

    def _direct_refs(self) -> set:
        """Properties the aerodynamics reads, through named functions but not through the FCS."""
        out, stack = set(), [r for terms in self.force_terms + self.moment_terms for e in terms for r in e.refs]
        while stack:
            name = norm(stack.pop()[0])
            if name not in out:
                out.add(name)
                if name in self.functions:
                    stack += self.functions[name].refs
        return out

    def cuts_possible(self) -> set:
        return getattr(self, "_cuts", set())

    def is_input(self, name: str) -> bool:
        if name in self.metrics or name in INPUTS or name in self.declared:
            return True
        if name.startswith("fcs/throttle-cmd-norm") or name.startswith("fcs/throttle-pos-norm"):
            return True
        if name.startswith("fcs/mixture") or name.startswith("gear/unit"):
            return True
        if name.startswith("propulsion/engine") and name.endswith("/reverser-angle-rad"):
            return True   # thrust reversers stowed: 0
        if self._engine_property(name) is not None:
            return True
        for s in SURFACES:
            if name in (f"fcs/{s}-pos-rad", f"fcs/{s}-pos-deg", f"fcs/{s}-pos-norm", f"fcs/mag-{s}-pos-rad",
                        f"fcs/mag-{s}-pos-deg", f"fcs/mag-{s}-pos-norm"):
                return True
        return any(name == f"fcs/{c}-cmd-norm" for c in COMMANDS)

    def _engine_property(self, name: str):
        return engine_property(self.engines, name)

    def throttle_position(self, env, i: int):
        return env.get("fcs/throttle-pos-norm" + (f"[{i}]" if i else ""))

    # -- evaluation ---------------------------------------------------------------------------------
    def env(self, n: int, state: dict, cuts: dict) -> Env:
        """An evaluation environment for n points: state inputs (English units) plus cut values."""
        values = dict(state)
        values.update(self.metrics)
        if self.gear_down:
            values["gear/gear-pos-norm"] = values["gear/gear-cmd-norm"] = 1.0
        for k, v in cuts.items():
            values[norm(k)] = v
        return Env(n, values, self.providers)

    def aero_body(self, env: Env, cg_shift_in=(0.0, 0.0, 0.0)):
        """Aerodynamic force (lbf, body axes) and moment about the cg (lbf ft), each (3, N)."""
        F = np.zeros((3, env.n))
        for k in (2, 1, 0):       # lift first: cl-squared in drag reads it
            for e in self.force_terms[k]:
                F[k] = F[k] + e.fn(env)
            if k == 2:
                env.values["__lift"] = F[2].copy()
        F = F * self.force_sign[:, None]
        if self.frame == "wind":
            a, b = env.get("aero/alpha-rad"), env.get("aero/beta-rad")
            ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
            Fw = F
            F = np.stack([ca * cb * Fw[0] - ca * sb * Fw[1] - sa * Fw[2],
                          sb * Fw[0] + cb * Fw[1],
                          sa * cb * Fw[0] - sa * sb * Fw[1] + ca * Fw[2]])
        M = np.zeros((3, env.n))
        for k in range(3):
            for e in self.moment_terms[k]:
                M[k] = M[k] + e.fn(env)
        r = structural_to_body(self.aero_rp, self.mass.cg_in + np.asarray(cg_shift_in))
        return F, M + _cross(r, F)

    def thrust_body(self, env: Env, throttle, cg_shift_in=(0.0, 0.0, 0.0)):
        """Thrust force (lbf) and moment about the cg (lbf ft), each (3, N)."""
        F = np.zeros((3, env.n))
        M = np.zeros((3, env.n))
        cg = self.mass.cg_in + np.asarray(cg_shift_in)
        for e in self.engines:
            f, mom = e.body_loads(env, self.throttle_position(env, e.index), cg)
            F, M = F + f, M + mom
        return F, M


def _cross(r, F):
    """r x F for a fixed arm r (3,) and forces F (3, N)."""
    return np.stack([r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2], r[0] * F[1] - r[1] * F[0]])


class _Providers(dict):
    """Lazy property providers of one model (a mapping name -> fn(env)), each resolved once."""

    def __init__(self, model: JSBSimModel):
        super().__init__()
        self.m = model

    def __missing__(self, name):
        self[name] = fn = self._resolve(name)
        return fn

    def _resolve(self, name):
        m = self.m
        if name in m.functions:
            return m.functions[name]
        if name in m.writers:
            return m.writers[name].steady
        if name == "aero/cl-squared":
            return lambda env: (env.get("__lift") / (env.get("aero/qbar-psf") * m.S)) ** 2
        if name == "aero/stall-hyst-norm":
            return lambda env: (env.get("aero/alpha-rad") > m.hyst_max) * 1.0
        if name in INPUTS:
            return INPUTS[name]
        ep = m._engine_property(name)
        if ep is not None:
            eng, what = ep
            return lambda env: eng.quantity(env, what, m.throttle_position(env, eng.index),
                                            env.values.get("__cg_in", m.mass.cg_in))
        if name in m.declared:
            v = m.declared[name]
            return lambda env: v
        return lambda env: _builtin(m, env, name)


def _builtin(m: JSBSimModel, env: Env, name: str):
    """JSBSim's FCS properties that exist without a component: positions (rad and deg linked,
    norm separate, mag = absolute value), commands 0, throttle position = command."""
    known = lambda p: p in env.values or p in m.writers  # noqa: E731
    for s in SURFACES:
        if name == f"fcs/{s}-pos-rad" and known(f"fcs/{s}-pos-deg"):
            return env.get(f"fcs/{s}-pos-deg") * (math.pi / 180.0)
        if name == f"fcs/{s}-pos-deg" and known(f"fcs/{s}-pos-rad"):
            return env.get(f"fcs/{s}-pos-rad") * (180.0 / math.pi)
        if name.startswith(f"fcs/mag-{s}-pos-"):
            return np.abs(env.get(name.replace("fcs/mag-", "fcs/")))
    if name.startswith("fcs/throttle-pos-norm"):
        return env.get(name.replace("pos", "cmd"))
    if name.startswith("fcs/mixture-"):   # the lever JSBSim's default (1); a position no FCS writes:
        return 1.0 if "cmd" in name else math.nan   # the piston engine takes its best-power mixture
    if name.startswith("fcs/advance-"):
        return 1.0   # propeller lever forward (governor at maxrpm)
    return 0.0   # commands, unset surfaces, gear WOW, mixture


INPUTS = {
    "aero/alphadot-rad_sec": lambda env: 0.0, "aero/betadot-rad_sec": lambda env: 0.0,
    "aero/alphadot-deg_sec": lambda env: 0.0, "aero/betadot-deg_sec": lambda env: 0.0,
    "gear/gear-pos-norm": lambda env: 0.0, "gear/gear-cmd-norm": lambda env: 0.0, "gear/wow": lambda env: 0.0,
    "aero/mag-beta-rad": lambda env: np.abs(env.get("aero/beta-rad")),
    "aero/mag-beta-deg": lambda env: np.abs(env.get("aero/beta-deg")),
    "aero/cl-squared": None, "aero/stall-hyst-norm": None,
}
STATE_INPUTS = ("aero/alpha-rad", "aero/beta-rad", "aero/alpha-deg", "aero/beta-deg", "aero/qbar-psf",
                "aero/qbarUW-psf", "aero/qbarUV-psf", "aero/bi2vel", "aero/ci2vel", "aero/alpha-wing-rad",
                "aero/h_b-mac-ft", "aero/h_b-cg-ft", "velocities/mach", "velocities/vt-fps",
                "velocities/p-aero-rad_sec", "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec",
                "velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec",
                "velocities/u-aero-fps", "velocities/v-aero-fps", "velocities/w-aero-fps",
                "velocities/u-fps", "velocities/v-fps", "velocities/w-fps",
                "velocities/vc-kts", "velocities/vc-fps", "velocities/ve-kts", "velocities/ve-fps",
                "atmosphere/rho-slugs_ft3", "atmosphere/density-altitude", "atmosphere/T-R", "atmosphere/P-psf",
                "atmosphere/a-fps", "atmosphere/sigma", "position/h-sl-ft", "position/h-agl-ft",
                "inertia/weight-lbs", "inertia/mass-slugs", "aero/Re")
for _k in STATE_INPUTS:
    INPUTS[_k] = None   # given with the state (state.state_inputs)
