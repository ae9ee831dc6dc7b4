"""Write docs/jsbsim.md: every shipped JSBSim model with its support status, aeset's force and
moment error against JSBSim, trim agreement with JSBSim's own trim, what is missing; and how
jsbsim:f16 compares with aeset's built-in f16.  Every number is computed here.

    .venv/bin/python scripts/make_jsbsim_doc.py          (about a minute)
"""
from __future__ import annotations

import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from aeset.engine.aircraft import load_aircraft
from aeset.engine.atmosphere import FlightCondition
from aeset.engine.compute import AxisSpec, SectionSpec, compute
from aeset.engine.jsbsim.aircraft import load_jsbsim, shipped_models
from aeset.engine.jsbsim.config import describe
from aeset.engine.jsbsim.crosscheck import compare_turn_trim, equilibrium_check
from aeset.engine.jsbsim.oracle import compare_level_trim, force_check, new_fdm
from aeset.engine.jsbsim.prop_check import compare_governed_trim, governed, prop_force_check
from aeset.engine.jsbsim.xml import JSBSimError
from aeset.engine.stability import CLASS_KEYS
from aeset.engine.status import Status
from aeset.engine.trim import trim
from aeset.engine.units import DEG

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "jsbsim.md"
MACHS = np.linspace(0.3, 0.8, 5)
ALTS = (3000.0, 7500.0)


def jsbsim_loads(path) -> str:
    try:
        fdm = new_fdm(path)
        fdm.run_ic()
        return "yes"
    except Exception as e:  # noqa: BLE001 - JSBSim's own refusal, reported as it is
        return "no: " + str(e).strip().splitlines()[-1][:80]


def trim_rows(ac):
    rows = []
    lo, hi = max(0.3, ac.mach_range[0] + 0.01), min(0.8, ac.mach_range[1] - 0.01)
    for h in ALTS:
        for mach in np.linspace(lo, hi, 5):
            c = compare_level_trim(ac, h, FlightCondition.from_mach(h, mach, "jsbsim").V)
            rows.append((h, mach, c))
    return rows


def trim_summary(rows) -> str:
    done = [c for _, _, c in rows if "d_alpha" in c and c["status"] not in ("state_outside",)]
    jfail = sum(c["jsbsim"] is None for _, _, c in rows)
    if not done:
        return f"JSBSim's trim failed at {jfail} of {len(rows)}" if jfail else "-"
    da = max(abs(c["d_alpha"]) for c in done) / DEG
    de = max(abs(c["d_elevator"]) for c in done) / DEG
    dT = max(abs(c["d_thrust"]) for c in done) * 100
    s = f"{len(done)}/{len(rows)}: alpha {da:.1e} deg, elev. {de:.1e} deg, thrust {dT:.1e} %"
    if jfail:
        s += f" (JSBSim failed at {jfail})"
    return s


def is_prop(ac) -> bool:
    return any(e.engine.kind in ("piston", "turboprop") for e in ac.model.m.engines)


PROP_KT = {"J3Cub": (50.0, 60.0, 70.0), "dr1": (50.0, 60.0, 70.0), "DHC6": (90.0, 110.0, 130.0),
           "pc7": (120.0, 150.0, 180.0), "B17": (130.0, 150.0, 170.0), "fokker50": (150.0, 180.0, 210.0)}
PROP_ALT_FT = 5000.0


def prop_row(ac):
    """A propeller aircraft's row: aero error over qS and thrust/torque relative to JSBSim's
    steady state; level trims at 80, 100, 120 kt and 5,000 ft against do_trim(0)."""
    w = prop_force_check(ac)
    err = (f"aero {max(w['aero_force'], w['aero_moment']):.1e}, thrust {w['thrust']:.1e}, torque {w['torque']:.1e}, "
           f"propulsive moment {w['prop_moment']:.1e} relative ({w['n']} states"
           f"{', JSBSim settled at its own rate' if governed(ac) else ''}")
    if w["unexplained"]:
        err += f"; JSBSim's steady state differs at {w['unexplained']}"
    if w["jsbsim_engine_off"]:
        err += f"; JSBSim's engine did not run up at {w['jsbsim_engine_off']}"
    err += ")"
    rows = []
    compare = compare_governed_trim if governed(ac) else compare_level_trim
    speeds = PROP_KT.get(ac.name.split(":", 1)[1], (80.0, 100.0, 120.0))
    for kt in speeds:
        c = compare(ac, PROP_ALT_FT * 0.3048, kt * 0.514444)
        if "d_alpha" in c:
            c.setdefault("d_throttle", c["aeset"].controls["throttle"] - c["jsbsim"]["throttle_cmd"])
        rows.append((PROP_ALT_FT * 0.3048, kt, c))
    done = [c for _, _, c in rows if "d_alpha" in c and c["status"] == "attainable"]
    jfail = sum(c["jsbsim"] is None for _, _, c in rows)
    if not done:
        ts = f"JSBSim's trim failed at {jfail} of {len(rows)}" if jfail else "-"
    else:
        da = max(abs(c["d_alpha"]) for c in done) / DEG
        de = max(abs(c["d_elevator"]) for c in done) / DEG
        dt = max(abs(c["d_throttle"]) for c in done)
        ts = (f"{len(done)}/{len(rows)} ({speeds[0]:.0f}-{speeds[-1]:.0f} kt{', governor at aeset blade angle' if governed(ac) else ''})"
              f": alpha {da:.1e} deg, elev. {de:.1e} deg, throttle {dt:.1e}")
        if jfail:
            ts += f" (JSBSim failed at {jfail})"
    return err, ts, rows
TURNS = [(h, kt, phi) for h in ALTS for kt in (400.0, 500.0) for phi in (15.0, 30.0, 45.0)]
KNOT = 0.514444


def turn_rows(ac):
    return [(h, kt, phi, compare_turn_trim(ac, h, kt * KNOT, phi * DEG)) for h, kt, phi in TURNS]


def turn_summary(rows) -> str:
    done = [c for *_, c in rows if "d_alpha" in c and c["status"] == "attainable"]
    jfail = sum(c["jsbsim"] is None for *_, c in rows)
    if not done:
        return f"JSBSim's turn trim failed at {jfail} of {len(rows)}" if jfail else "-"
    worst = {k: max(abs(c[k]) for c in done) / DEG for k in ("d_alpha", "d_beta", "d_elevator", "d_aileron", "d_rudder")}
    dT = max(abs(c["d_thrust"]) for c in done) * 100
    return (f"{len(done)}/{len(rows)}: alpha {worst['d_alpha']:.1e}, beta {worst['d_beta']:.1e}, surfaces "
            f"{max(worst['d_elevator'], worst['d_aileron'], worst['d_rudder']):.1e} deg, thrust {dT:.1e} %"
            + (f" (JSBSim failed at {jfail})" if jfail else ""))


def held_summary(ac) -> str:
    """JSBSim's accelerations at aeset's trims of a rocket (climbs) or glider (descents)."""
    rocket = any(e.engine.kind == "rocket" for e in ac.model.m.engines)
    glide = ac.thrustless   # no airbrake either: gamma is the glide's result (trim.TrimProblem.glide)
    if glide and ac.mass < 2000.0:   # a sailplane
        cases = [(300.0, V, None) for V in (20.0, 25.0, 30.0)]
        what = "straight glides 20-30 m/s, 300 m (gamma the result)"
    elif glide:   # an unpowered heavy vehicle (the Shuttle, the X-15 without oxidizer)
        cases = [(10000.0, FlightCondition.from_mach(10000.0, m, "jsbsim").V, None) for m in (0.4, 0.6, 0.8)]
        what = "straight glides M 0.4-0.8, 10 km (gamma the result)"
    elif rocket:
        cases = [(10000.0, FlightCondition.from_mach(10000.0, m, "jsbsim").V, g) for m in (1.2, 1.5, 1.8) for g in (30.0, 45.0, 60.0)]
        what = "rocket climbs M 1.2-1.8, gamma 30-60 deg, 10 km"
    else:
        cases = [(300.0, V, g) for V in (25.0, 30.0, 35.0) for g in (-3.0, -4.0)]
        what = "descents 25-35 m/s, gamma -3, -4 deg, 300 m"
    held, glides = [], []
    for h, V, g in cases:
        c = equilibrium_check(ac, h, {"V": V, "turn_rate": 0.0, "beta": 0.0} | ({} if g is None else {"gamma": g * DEG}))
        if c["status"] == "attainable":
            held.append((c["linear_g"], c["angular"]))
            if glide:
                r = c["result"]
                glides.append(-r.batch.problem.dyn.outputs(r.x[None], r.u[None])["gamma"][0] / DEG)
    if not held:
        return f"JSBSim's trim cannot trim it; no attainable point among {what}"
    angles = f" (glide angles {min(glides):.2f}-{max(glides):.2f} deg)" if glides else ""
    return (f"JSBSim's trim cannot trim it; JSBSim's accelerations at aeset's {len(held)} attainable {what}{angles}: "
            f"max {max(h[0] for h in held):.1e} g, {max(h[1] for h in held):.1e} rad/s^2")


def matrix() -> tuple[list[str], dict]:
    lines = ["| model | JSBSim loads | aeset supports | force/moment error vs JSBSim (max / qS, qSb, qSc) | "
             "level trim vs do_trim(0) (points compared: max difference) | turn trim vs do_trim(5) | "
             "configuration (--set) | missing |",
             "|---|---|---|---|---|---|---|---|"]
    detail = {}
    for name, path in shipped_models().items():
        loads = jsbsim_loads(path)
        try:
            ac = load_jsbsim(f"jsbsim:{name}")
        except JSBSimError as e:
            reason = str(e).split(".xml: ", 1)[-1]
            lines.append(f"| {name} | {loads} | no | - | - | - | - | {reason.replace('|', '/')} |")
            continue
        t = time.perf_counter()
        if is_prop(ac):
            err_s, ts, rows = prop_row(ac)
            detail[name] = rows
            note = "none found" if not ac.model.m.bindings.side else "region from data/jsbsim/" + name + ".json"
            lines.append(f"| {name} | {loads} | yes | {err_s} | {ts} | - | {describe(ac.model.m) or '-'} | {note} |")
            print(f"{name}: {time.perf_counter() - t:.1f} s", file=sys.stderr, flush=True)
            continue
        w = force_check(ac)
        err = max(w[k] for k in ("aero_force", "aero_moment", "thrust_force", "thrust_moment"))
        m = ac.model.m
        rocket = any(e.engine.kind == "rocket" for e in m.engines)
        tt = "-"
        if m.engines and not rocket:
            rows = trim_rows(ac)
            detail[name] = rows
            ts = trim_summary(rows)
            turns = turn_rows(ac)
            detail[name + ":turns"] = turns
            tt = turn_summary(turns)
        elif rocket or m.bindings.brake:
            ts = ("rocket: " if rocket else "glider, airbrake as throttle: ") + held_summary(ac)
        else:
            ts = ("glider without airbrake, throttle held at 0: " + held_summary(ac)
                  + (" (its rocket is starved)" if m.starved else ""))
        note = "none found" if not m.bindings.side else "controls/limits from data/jsbsim/" + name + ".json"
        lines.append(f"| {name} | {loads} | yes | {err:.1e} ({w['n']} states) | {ts} | {tt} | {describe(m) or '-'} | {note} |")
        print(f"{name}: {time.perf_counter() - t:.1f} s", file=sys.stderr, flush=True)
    return lines, detail


def count(sec) -> dict:
    st = sec["status"]
    out = Counter(Status(int(s)).key for s in st.ravel())
    cls = sec["stability"][sec.attainable]
    out.update({f"class:{CLASS_KEYS[int(c)]}": 1 for c in []})
    return dict(out), Counter(CLASS_KEYS[int(c)] for c in cls.ravel())


def f16_comparison() -> list[str]:
    builtin, jsb = load_aircraft("f16"), load_aircraft("jsbsim:f16")
    out = ["## jsbsim:f16 beside aeset's own f16", "",
           "Both come from NASA TP-1538 wind-tunnel data.  Same grids, M 0.4, H 5 km, reduced system, each at "
           "its own cg and in its own atmosphere (ISA for f16, JSBSim's for jsbsim:f16):", ""]
    out += ["| | f16 | jsbsim:f16 |", "|---|---|---|"]
    for k, label, f in (("mass", "mass (kg)", 1.0), ("Ixx", "Ixx (kg m^2)", 1.0), ("Iyy", "Iyy (kg m^2)", 1.0),
                        ("Izz", "Izz (kg m^2)", 1.0), ("Ixz", "Ixz (kg m^2)", 1.0), ("h_x", "engine rotor h_x (kg m^2/s)", 1.0)):
        out.append(f"| {label} | {getattr(builtin, k) * f:.0f} | {getattr(jsb, k) * f:.0f} |")
    out.append(f"| alpha range of the data (deg) | {builtin.alpha_range[0] / DEG:.0f} .. {builtin.alpha_range[1] / DEG:.0f} "
               f"| {jsb.alpha_range[0] / DEG:.1f} .. {jsb.alpha_range[1] / DEG:.1f} |")
    out.append(f"| beta range (deg) | {builtin.beta_range[0] / DEG:.0f} .. {builtin.beta_range[1] / DEG:.0f} "
               f"| {jsb.beta_range[0] / DEG:.0f} .. {jsb.beta_range[1] / DEG:.0f} |")
    lim = " / ".join(f"{v / DEG:.1f}" for v in builtin.control_max[:3])
    limj = " / ".join(f"{v / DEG:.1f}" for v in jsb.control_max[:3])
    out.append(f"| elevator / aileron / rudder limits (deg) | {lim} | {limj} |")
    out.append("")
    grids = {"alpha x beta (Omega_V = 0)": ((AxisSpec("alpha", -10 * DEG, 44.9 * DEG, 40), AxisSpec("beta", -20 * DEG, 20 * DEG, 40)), (("omega_v", 0.0),)),
             "alpha x Omega_V (beta = 0)": ((AxisSpec("alpha", -10 * DEG, 44.9 * DEG, 40), AxisSpec("omega_v", -400 * DEG, 400 * DEG, 40)), (("beta", 0.0),))}
    out += ["| section | aircraft | attainable | control saturated (by control) | other | stable | saddle | unstable focus | other unstable |",
            "|---|---|---|---|---|---|---|---|---|"]
    agreement = []
    for title, (axes, fixed) in grids.items():
        secs = {}
        for name, atm in (("f16", "isa"), ("jsbsim:f16", "jsbsim")):
            secs[name] = compute(SectionSpec(name, "reduced", ("alpha", "beta", "omega_v"), axes, fixed=fixed,
                                             altitude=5000.0, mach=0.4, atmosphere=atm))
            st, cl = count(secs[name])
            att = st.get("attainable", 0)
            other = sum(v for k, v in st.items() if k not in ("attainable", "control_saturated"))
            unst = sum(v for k, v in cl.items() if k not in ("stable", "saddle", "unstable_focus"))
            sec = secs[name]
            names = list(sec.states) + list(sec.controls)
            sat = sec["status"] == int(Status.CONTROL_SATURATED)
            by = Counter(names[int(i)] for i in sec["limit"][sat])
            bys = ", ".join(f"{k} {v}" for k, v in by.most_common())
            out.append(f"| {title} | {name} | {att} | {st.get('control_saturated', 0)} ({bys}) | {other} | {cl.get('stable', 0)} | "
                       f"{cl.get('saddle', 0)} | {cl.get('unstable_focus', 0)} | {unst} |")
        a, b = secs["f16"], secs["jsbsim:f16"]
        both = a.attainable & b.attainable
        same_class = np.sum(a["stability"][both] == b["stability"][both])
        agreement.append(f"- {title}: attainable in both at {both.sum()} of {a.attainable.size} points, in f16 only at "
                         f"{np.sum(a.attainable & ~b.attainable)}, in jsbsim:f16 only at {np.sum(b.attainable & ~a.attainable)}; "
                         f"where both are attainable the stability class agrees at {same_class} of {both.sum()}.")
    out += [""] + agreement + [""]
    r = {}
    for name, atm in (("f16", "isa"), ("jsbsim:f16", "jsbsim")):
        ac = load_aircraft(name)
        r[name] = trim(ac, FlightCondition.from_mach(5000.0, 0.4, atm), "reduced",
                       {"alpha": 10 * DEG, "beta": 0.0, "omega_v": 0.0})
    e = {k: v.controls["elevator"] / DEG for k, v in r.items()}
    ev = {k: np.max(v.eigenvalues.real) for k, v in r.items()}
    out += [f"At alpha = 10 deg, beta = 0, Omega_V = 0 the elevator to trim is {e['f16']:.2f} deg (f16) and "
            f"{e['jsbsim:f16']:.2f} deg (jsbsim:f16); the largest real part of the eigenvalues {ev['f16']:.3f} and "
            f"{ev['jsbsim:f16']:.3f} 1/s.", "",
            "Why they differ: the built-in f16 uses the full TP-1538 tables (alpha to 90 deg) with its leading-edge "
            "flap on the continuous steady-state schedule, the Stevens & Lewis mass and inertia and cg at 0.35 cbar and "
            "the F100 rotor momentum; the JSBSim model uses its own reduction of the data (alpha -10..45 deg, "
            "Mach corrections), its leading-edge flap switch (0, 15 or 25 deg by alpha and Mach, a step, not a "
            "schedule), a flaperon mix of aileron and trailing-edge flap (deployed below 250 kt calibrated), its "
            "loaded mass (pilot and 3,000 lb of fuel in the wings: larger Ixx) and cg, and no rotor momentum.  "
            "Points near alpha = 5 and 15 deg, where the JSBSim flap steps, carry the step's kink.  "
            "Most of the difference in the attainable area is roll and yaw authority: the table counts which "
            "control stops each saturated point.", ""]
    return out


HEADER = """# JSBSim aircraft in aeset

Generated by `scripts/make_jsbsim_doc.py` with jsbsim 1.3.3 (pinned in pyproject.toml); do not edit.

`--aircraft jsbsim:NAME` loads a model of the installed `jsbsim` package, `--aircraft jsbsim:PATH.xml`
your own file (command line only).  `aeset aircraft` lists every shipped model with its status.
The code is `engine/jsbsim/` (xml loader, batched function evaluator, steady-state FCS, turbine,
mass, JSBSim's standard atmosphere); the reference checks are `tests/test_jsbsim.py`.

## Choices (the same for every model)
- Equilibrium: alphadot = betadot = 0; `aero/cl-squared` is the square of the same state's lift
  coefficient (the fixed point of JSBSim's one-pass lag); ground effect off (h/b from the altitude,
  beyond every table's end); thrust reversers stowed.
- Configuration (`engine/jsbsim/config.py`): retractable gear up (fixed gear down, see below),
  flaps, speedbrake and spoilers retracted unless set.  `--set flaps_deg=20` (an angle, for models whose FCS gives the flap in degrees),
  `flaps_norm`, `speedbrake`, `spoilers`, `gear` (0..1) set JSBSim's lever commands
  (fcs/flap-cmd-norm, fcs/speedbrake-cmd-norm, fcs/spoiler-cmd-norm, gear/gear-cmd-norm) and the
  model's FCS carries them to the surfaces at steady state; they ride with a section's fixed
  values (cache key, the file's stored spec, presets, `aeset atlas --over flaps=0:30:4`, the
  explorer's Configuration field).  The
  column "configuration" lists each model's; tests/test_jsbsim_config.py checks the positions
  against JSBSim's settled FCS and the forces against JSBSim's at 500 states.
- Rockets (`engine/jsbsim/rocket.py`): liquid engines at steady state, thrust = Isp x propellant
  flow x throttle less the ambient pressure on the nozzle exit, along the nozzle; the throttle
  range is where the engine burns (minthrottle..maxthrottle); the mass is the file's propellant
  load (it drains in flight: a rocket's equilibria are momentary).  A rocket starved in the file's
  load (the X-15: oxidizer tanks empty) makes the aircraft unpowered; solid motors are refused.
  JSBSim's own trim cannot trim a rocket (its propellant flow is frozen while trimming) nor a
  glider (no throttle for udot): for them JSBSim's own accelerations at aeset's trims are given
  (`engine/jsbsim/crosscheck.py`).
- Axes: DRAG/SIDE/LIFT to body with JSBSim's Tw2b, moments moved from the aero reference point to
  the cg (r x F); thrust along each thruster's direction at its location.
- Atmosphere `jsbsim` (1976 US Standard Atmosphere at geometric altitude, as JSBSim): with it qbar,
  Mach, calibrated airspeed and density altitude equal JSBSim's; other atmospheres can be chosen.
- Controls: elevator, aileron, rudder bound to the surface positions the aerodynamics reads
  (the f16's roll surface is fcs/aileron-pos-rad); the FCS between pilot and surface is cut
  there and evaluated backwards through invertible components, so branches like the f16's
  flaperon mix see the roll command that holds the surface; every other FCS component the
  aerodynamics needs is evaluated at steady state (switch, summer, gains, aerosurface_scale,
  kinematic at its target, filters at DC gain, fcs_function).  Throttle: fcs/throttle-cmd-norm
  (0..1) through the FCS to the engines.  Limits: the FCS component writing the surface
  (clipto, aerosurface_scale range, kinematic detents), else `data/jsbsim/<model>.json`.
- The region X: alpha and beta where every table they index is defined (JSBSim clamps beyond:
  such a point is state_outside); Mach: the union of the Mach tables (they are mostly transonic
  corrections meant to clamp).  Beyond X and U tables continue with their end slope so that
  Newton can come back; no attainable point ever sees that.
- Turbines at steady state: T = Tmil [I + (1 - I) M t^2] (1 - bleed), t = min(throttle, 1),
  augmentation methods 1 and 2; N1, N2 at their steady values.
- Propellers (FGPropeller): thrust C_T rho n^2 D^4 and power C_P rho n^3 D^5 from the C_THRUST,
  C_POWER tables (of J, and of blade angle for variable pitch) with ct_factor, cp_factor and the
  helical-tip-Mach tables; J from the air velocity at the disc (body velocity plus rotation times
  the arm, in the thruster's axes); induced velocity from momentum theory, read by the
  aerodynamics where they use `prop-induced-velocity_fps` (c172p); P-factor as JSBSim's shift of
  the thrust line; engine torque -sense P / omega about the shaft and JSBSim's gyroscopic moment
  pqr x (I_xx omega sense) in the moment equations; gear ratio between engine and propeller.
- Piston engines (FGPiston) at steady state: manifold pressure from throttle, engine speed and
  ram pressure (the lag settled), air and fuel flow, power from fuel flow times mixture
  efficiency less friction and pumping; mixture at best power (the fuel/air ratio of most power,
  lever at most 1) unless the model's FCS sets it; JSBSim's own default lever is full rich,
  which floods the engine above about 9,000 ft: the comparisons give JSBSim aeset's mixture.
  Supercharged engines (boost speeds) are refused.  Turboprops (FGTurboProp): N1 from the
  throttle, power from EnginePowerRPM_N1 times EnginePowerVC, at most maxpower; the IELU torque
  limiter is not modelled.
- Propeller speed: solved inside the propulsion evaluation, not as an extra trim unknown.
  JSBSim time-marches the speed to where power absorbed equals power delivered
  (GetSteadyState); aeset solves that balance for each point of the batch (bracketed on a
  grid of speeds, highest stable root, then Illinois iterations to 1e-13), so the trim keeps the
  unknowns of the equations of motion, every caller of the build-up (sections, lines, the
  explorer, the JSBSim export) sees the steady engine, and the Jacobians stay those of the
  rigid body.  Constant-speed propellers: the governor holds minrpm + (maxrpm - minrpm) advance
  with advance = 1 (lever forward) and the blade angle solves the balance, at its stop the speed
  does.  A windmilling propeller can have more than one steady speed; JSBSim settles on one by
  its history, aeset on the highest stable one (the check counts where they differ and verifies
  JSBSim's is a steady state of aeset's model too).
- Gear: fixed gear (no `<retractable>` contact) is down, as in flight; retractable gear is up.
- The c172p's stall hysteresis (`aero/stall-hyst-norm`, a latch in JSBSim): the branch reached
  from below, 0 up to the hysteresis maximum (0.36 rad), 1 above it.
- Products of inertia Ixy, Iyz below 1 % of Ixx, Iyy (a pilot in the left seat of a light
  aircraft) are left out of the equations (propeller aircraft only); the cg keeps its offset.
- The trim comparison is at the equator heading north, where JSBSim's gravity less the
  centripetal term of the Earth's rotation is the whole of its apparent gravity; aeset's trim
  uses that g.

## Every shipped model
"""


def c172p_presets() -> list[str]:
    """What the bundled c172p presets show (read from data/sections, computed by
    scripts/make_bundled_sections.py)."""
    from aeset.engine.section import Section

    root = ROOT / "data" / "sections"
    vg, ab = Section.load(root / "jsbsim-c172p-vg.h5"), Section.load(root / "jsbsim-c172p-ab.h5")
    V, g = vg.axes[0].values, vg.axes[1].values
    att = vg.attainable
    best = max((g[att[i]].max(), V[i]) for i in range(V.size) if att[i].any())
    level = [V[i] for i in range(V.size) if att[i][np.argmin(np.abs(g))]]
    st = Counter(Status(int(x)).key for x in vg["status"].ravel())
    names = list(vg.states) + list(vg.controls)
    sat = Counter(names[int(i)] for i in vg["limit"][vg["status"] == int(Status.CONTROL_SATURATED)])
    out = ["## The c172p presets (jsbsim-c172p-vg, jsbsim-c172p-ab)", "",
           f"V x gamma at 5,000 ft, wings level, {V.size} x {g.size} points, {V[0] / 0.514444:.0f}..{V[-1] / 0.514444:.0f} kt, "
           f"gamma {g[0] / DEG:.0f}..{g[-1] / DEG:.0f} deg: attainable {st.get('attainable', 0)}, control saturated "
           f"{st.get('control_saturated', 0)} ({', '.join(f'{k} {v}' for k, v in sat.most_common())}), not converged "
           f"{st.get('not_converged', 0)} (at the low-speed edge, near the lift maximum, where the level-flight equilibria end), state outside "
           f"{st.get('state_outside', 0)} (alpha beyond 20 deg).  The steepest steady climb is {best[0] / DEG:.2f} deg at "
           f"{best[1] / 0.514444:.0f} kt (steeper climbs need more than full throttle); level flight is attainable from "
           f"{min(level) / 0.514444:.0f} to {max(level) / 0.514444:.0f} kt on this grid.", ""]
    sa = Counter(Status(int(x)).key for x in ab["status"].ravel())
    cls = Counter(CLASS_KEYS[int(c)] for c in ab["stability"][ab.attainable].ravel())
    out += [f"alpha x beta at 100 kt, 5,000 ft, Omega_V = 0 (reduced system; the propeller at throttle 0 feeds the "
            f"slipstream): attainable {sa.get('attainable', 0)} of {ab['status'].size}, "
            + ", ".join(f"{k} {v}" for k, v in cls.most_common()) + ".", ""]
    return out


def prop_rpm(ac, r) -> float:
    """The propeller speed at a trim point."""
    one = np.ones(1)
    x = r.state
    env, _ = ac.model.env_for(one * x["alpha"], one * x["beta"], one * x["p"], one * x["q"], one * x["r"], one * x["V"],
                              {k: one * v for k, v in r.controls.items()}, r.batch.problem.condition, 0.0)
    return float(np.ravel(env.get("propulsion/engine/propeller-rpm"))[0])


def main():
    t = time.perf_counter()
    lines, detail = matrix()
    body = [HEADER] + lines + [""]
    if "f16" in detail:
        body += ["## Level trims of the f16 (aeset minus JSBSim)", "",
                 "| altitude (m) | Mach | aeset status | alpha (deg) | elevator (deg) | thrust (%) | JSBSim alpha (deg) | JSBSim trim (ms) |",
                 "|---|---|---|---|---|---|---|---|"]
        for h, mach, c in detail["f16"]:
            if "d_alpha" in c:
                j = c["jsbsim"]
                body.append(f"| {h:.0f} | {mach:.3f} | {c['status']} | {c['d_alpha'] / DEG:+.1e} | {c['d_elevator'] / DEG:+.1e} | "
                            f"{c['d_thrust'] * 100:+.1e} | {j['alpha'] / DEG:.3f} | {j['seconds'] * 1e3:.1f} |")
        body.append("")
    if "c172p" in detail:
        body += ["## Level trims of the c172p at 5,000 ft (aeset minus JSBSim)", "",
                 "| speed (kt) | aeset status | alpha (deg) | elevator (deg) | throttle | JSBSim alpha (deg) | JSBSim throttle | "
                 "propeller rpm |", "|---|---|---|---|---|---|---|---|"]
        for _, kt, c in detail["c172p"]:
            if "d_alpha" in c:
                j, r = c["jsbsim"], c["aeset"]
                rpm = prop_rpm(load_aircraft("jsbsim:c172p"), r)
                body.append(f"| {kt:.0f} | {c['status']} | {c['d_alpha'] / DEG:+.1e} | {c['d_elevator'] / DEG:+.1e} | "
                            f"{r.controls['throttle'] - j['throttle_cmd']:+.1e} | {j['alpha'] / DEG:.3f} | "
                            f"{j['throttle_cmd']:.4f} | {rpm:.0f} |")
        body.append("")
    if "f16:turns" in detail:
        body += ["## Turn trims of the f16 (aeset minus JSBSim's do_trim(5))", "",
                 "JSBSim holds the bank and flies the level turn at psidot = g tan(phi) / u; aeset trims the full "
                 "system at the same V, gamma = 0, turn rate and bank, beta and every control free.", "",
                 "| altitude (m) | V (kt) | bank (deg) | aeset status | alpha (deg) | beta (deg) | elevator (deg) | "
                 "aileron (deg) | rudder (deg) | thrust (%) | JSBSim alpha (deg) | JSBSim trim (ms) |",
                 "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for h, kt, phi, c in detail["f16:turns"]:
            if c["jsbsim"] is None:
                body.append(f"| {h:.0f} | {kt:.0f} | {phi:.0f} | JSBSim's trim failed | | | | | | | | |")
            elif "d_alpha" in c:
                j = c["jsbsim"]
                body.append(f"| {h:.0f} | {kt:.0f} | {phi:.0f} | {c['status']} | " + " | ".join(
                    f"{c[k] / DEG:+.1e}" for k in ("d_alpha", "d_beta", "d_elevator", "d_aileron", "d_rudder"))
                    + f" | {c['d_thrust'] * 100:+.1e} | {j['alpha'] / DEG:.3f} | {j['seconds'] * 1e3:.1f} |")
        body.append("")
    body += c172p_presets()
    body += f16_comparison()
    DOC.write_text("\n".join(body) + "\n")
    print(f"wrote {DOC} in {time.perf_counter() - t:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
