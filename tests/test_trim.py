"""The trim engine: residuals, Jacobians, published trims, symmetry, classes, errors."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aeset.engine import (FULL, REDUCED, AircraftDataError, Dynamics, FlightCondition, SpecError, TrimOptions,
                          TrimProblem, classify, load_aircraft, trim)
from aeset.engine.stability import (OTHER, SADDLE, SADDLE_FOCUS, SADDLE_NODE, STABLE, UNSTABLE_FOCUS,
                                    UNSTABLE_NODE)
from aeset.engine.constraints import validate_constraints
from aeset.engine.status import Status
from aeset.engine.units import DEG, FT

F16 = load_aircraft("f16-sl")
COND = FlightCondition.from_mach(5000.0, 0.4)


def reduced_grid(n=12, omega_v=0.0):
    a, b = np.meshgrid(np.linspace(-8, 40, n) * DEG, np.linspace(-15, 15, n) * DEG, indexing="ij")
    return np.stack([a.ravel(), b.ravel(), np.full(a.size, omega_v)], axis=1)


def independent_residual(problem, x, u, y):
    """f and g - y evaluated afresh from the equations and the maneuver outputs."""
    dyn = Dynamics(problem.aircraft, problem.condition, problem.system)
    f = dyn.f(x, u)
    out = dyn.outputs(x, u)
    g = np.stack([out[k] for k in problem.constraint_names], axis=1) - y
    return np.concatenate([f, g], axis=1)


@pytest.mark.parametrize("omega_v_deg", [0.0, 60.0, -120.0])
def test_reduced_residual_at_every_attainable_point(omega_v_deg):
    prob = TrimProblem(F16, COND, REDUCED, ("alpha", "beta", "omega_v"))
    y = reduced_grid(omega_v=omega_v_deg * DEG)
    b = prob.solve(y)
    assert b.attainable.sum() > 20  # the test means something only if many points are attainable
    r = independent_residual(prob, b.x[b.attainable], b.u[b.attainable], y[b.attainable])
    # 1e-9 in SI units of each equation (rad/s^2, rad/s, m/s^2): Newton converges quadratically,
    # so after the last increment below 1e-10 of a range the residual sits at rounding level.
    assert np.max(np.abs(r)) <= 1e-9


def test_full_residual_level_turns_and_helices():
    prob = TrimProblem(F16, COND, FULL, ("V", "turn_rate", "gamma", "beta"))
    om, gam = np.meshgrid(np.linspace(-10, 10, 7) * DEG, np.linspace(-10, 10, 5) * DEG, indexing="ij")
    cols = {"V": np.full(om.size, COND.V), "turn_rate": om.ravel(), "gamma": gam.ravel(), "beta": np.zeros(om.size)}
    y = np.stack([cols[k] for k in prob.constraint_names], axis=1)  # y columns in canonical order
    b = prob.solve(y, None, TrimOptions().for_start())
    assert b.attainable.sum() >= 20
    r = independent_residual(prob, b.x[b.attainable], b.u[b.attainable], y[b.attainable])
    assert np.max(np.abs(r)) <= 1e-9
    # kinematics of a steady helix about a vertical axis: theta and phi constant means the body
    # rate is Omega times the vertical unit vector, so |omega| = |Omega|
    x = b.x[b.attainable]
    assert np.allclose(np.linalg.norm(x[:, :3], axis=1), np.abs(cols["turn_rate"][b.attainable]), atol=1e-9)


def test_radius_constraint_matches_turn_rate():
    """R = V cos(gamma) / Omega (paper eq. 10): a turn given by radius has that turn rate."""
    V = COND.V
    r = trim(F16, COND, "full", {"V": V, "radius": 1500.0, "gamma": 0.0, "beta": 0.0})
    assert r.attainable
    from aeset.engine.equations import turn_rate

    om = turn_rate(r.x[1], r.x[2], r.x[6], r.x[7])
    assert om == pytest.approx(V / 1500.0, rel=1e-9)


def central_difference(fun, z, h):
    cols = []
    for j in range(z.size):
        e = np.zeros_like(z)
        e[j] = h[j]
        cols.append((fun(z + e) - fun(z - e)) / (2 * h[j]))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("system,cons,vals", [
    ("reduced", ("alpha", "beta", "omega_v"), {"alpha": 12.3 * DEG, "beta": 3.1 * DEG, "omega_v": 47.0 * DEG}),
    ("full", ("V", "turn_rate", "gamma", "beta"), {"V": COND.V, "turn_rate": 6.0 * DEG, "gamma": 4.0 * DEG, "beta": 1.0 * DEG}),
])
def test_A_B_against_independent_central_difference(system, cons, vals):
    r = trim(F16, COND, system, vals)
    assert r.attainable
    prob = TrimProblem(F16, COND, system, cons)
    n = prob.system.n
    z = np.concatenate([r.x, r.u])
    fun = lambda zz: prob.dyn.f(zz[None, :n], zz[None, n:])[0]
    # an independent step (1e-6 of each range, not the engine's eps^(1/3) ~ 6e-6 rule) and a
    # per-column loop: the tables are piecewise linear, so both differences are exact up to
    # rounding (~eps |f| / h ~ 1e-10 relative) except where a breakpoint lies within a step
    # (alpha 12.3 deg and beta 3.1 deg are chosen away from breakpoints).
    D = central_difference(fun, z, 1e-6 * prob.range)
    A, B = r.A, r.B
    scale = np.maximum(np.abs(D).max(axis=0), 1e-3)
    assert np.all(np.abs(A - D[:, :n]) <= 1e-6 * scale[:n])
    assert np.all(np.abs(B - D[:, n:]) <= 1e-6 * scale[n:])
    # the eigenvalues stored are those of A
    assert np.allclose(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(r.eigenvalues), atol=1e-10)


# Stevens, Lewis & Johnson, Aircraft Control and Simulation 3rd ed., Tables 3.6-2 and 3.6-3
# (as quoted in the project's reference notes): sea level, book atmosphere, g = 32.17 ft/s^2, W = 20,500 lbf,
# x_cg = 0.35, straight and level, power = commanded power.  (V ft/s, throttle, alpha deg, elevator deg)
PUBLISHED = [
    (502.0, 0.1385, 0.03691 / DEG, -0.7588),
    (200.0, 0.287, 19.7, 0.723),
    (800.0, 0.378, -0.045, -0.943),
]


@pytest.mark.parametrize("V_fps,throttle,alpha_deg,elevator_deg", PUBLISHED)
def test_published_f16_level_trims(V_fps, throttle, alpha_deg, elevator_deg):
    ac = F16.with_x_cg(0.35)
    fc = FlightCondition.from_speed(0.0, V_fps * FT, "stevens-lewis")
    request = {"V": V_fps * FT, "gamma": 0.0, "turn_rate": 0.0, "beta": 0.0}
    if V_fps * FT / fc.air.a > 0.6:
        # 800 ft/s at sea level is M 0.72: beyond the data's Mach validity (M < 0.6), so trim()
        # refuses the request like compute does; the raw batched solver still reproduces the
        # book and reports the point outside X (V)
        with pytest.raises(SpecError, match="Mach 0.716, outside f16-sl's data validity"):
            trim(ac, fc, "full", request)
        prob = TrimProblem(ac, fc, "full", tuple(request))
        names, y = validate_constraints(prob.system, request)
        b = prob.solve(y[None, :], None, TrimOptions().for_start())
        r = b.point(0)
        assert r.status == "state_outside" and r.limit == "V"
    else:
        r = trim(ac, fc, "full", request)
        assert r.status == "attainable"
    # tolerances from references.md: the table rows carry three significant figures
    assert r.x[3] / DEG == pytest.approx(alpha_deg, abs=0.05)
    assert r.u[0] / DEG == pytest.approx(elevator_deg, abs=0.05)
    assert r.u[3] == pytest.approx(throttle, abs=0.002)
    assert r.residual_norm <= 1e-9


def _mirror_check(ac, alpha_deg, beta_deg, wv_deg, eigenvalues=True):
    fc = COND
    a = trim(ac, fc, "reduced", {"alpha": alpha_deg * DEG, "beta": beta_deg * DEG, "omega_v": wv_deg * DEG})
    b = trim(ac, fc, "reduced", {"alpha": alpha_deg * DEG, "beta": -beta_deg * DEG, "omega_v": -wv_deg * DEG})
    assert a.attainable and b.attainable
    # mirror in the x-z plane: p, r, beta, aileron, rudder change sign; q, alpha, elevator do not
    sign_x = np.array([-1, 1, -1, 1, -1])
    sign_u = np.array([1, -1, -1])
    assert np.allclose(b.x, sign_x * a.x, atol=1e-10)
    assert np.allclose(b.u, sign_u * a.u, atol=1e-10)
    if eigenvalues:
        assert np.allclose(np.sort_complex(a.eigenvalues), np.sort_complex(b.eigenvalues), atol=1e-8)


@pytest.mark.parametrize("alpha_deg,wv_deg", [(5.0, 30.0), (12.0, 90.0), (25.0, -60.0)])
def test_mirror_symmetry_reduced_beta_zero(alpha_deg, wv_deg):
    # rotor momentum off: h along +x is not mirrored (an angular momentum is a pseudovector, so
    # the mirror image of a rotor spinning one way spins the other way); with h_x != 0 left and
    # right rolls differ physically (the paper's F-18 Fig. 3a/3b).  The trim mirrors exactly;
    # the eigenvalues do not, because the tables' slopes in beta differ left and right of
    # beta = 0 (see the symmetrised-data test, where they mirror too).
    _mirror_check(F16.with_rotor_momentum(0.0), alpha_deg, 0.0, wv_deg, eigenvalues=False)


def test_rotor_momentum_breaks_mirror_symmetry():
    a = trim(F16, COND, "reduced", {"alpha": 12 * DEG, "beta": 0.0, "omega_v": 90 * DEG})
    b = trim(F16, COND, "reduced", {"alpha": 12 * DEG, "beta": 0.0, "omega_v": -90 * DEG})
    # with h_x = 160 slug ft^2/s the rudder for a right and a left roll differ measurably
    assert abs(a.u[2] + b.u[2]) > 1e-5


def test_mirror_symmetry_with_sideslip_on_symmetrised_data(aircraft_copy):
    """The f16-sl control-derivative tables are not even in beta (up to 0.08 apart: wind-tunnel
    asymmetry), so mirror symmetry at beta != 0 holds only for symmetrised data; there it must
    hold exactly, which shows the equations themselves are mirror-symmetric."""
    folder, doc, save = aircraft_copy("f16-sl", "f16-sym")
    for k in ("dCl_dail", "dCl_drud", "dCn_dail", "dCn_drud"):
        t = np.array(doc["tables"][k]["data"])
        doc["tables"][k]["data"] = (0.5 * (t + t[::-1])).tolist()
    save()
    ac = load_aircraft(folder).with_rotor_momentum(0.0)
    _mirror_check(ac, 10.0, 6.0, 40.0)
    _mirror_check(ac, 12.0, 0.0, 90.0)
    _mirror_check(ac, 22.0, -4.0, -70.0)


def test_unattainable_points_name_their_limit():
    prob = TrimProblem(F16, COND, REDUCED, ("alpha", "beta", "omega_v"))
    b = prob.solve(reduced_grid(16))
    sat = b.status == Status.CONTROL_SATURATED
    assert sat.sum() > 5
    k = b.limit[sat]
    assert np.all(k >= REDUCED.n)  # a control index
    # the reported value is really beyond that control's limit
    lim_hi, lim_lo = prob.upper[k], prob.lower[k]
    v = b.limit_value[sat]
    assert np.all((v >= lim_hi) | (v <= lim_lo))


# -- classifier ------------------------------------------------------------------

def _matrix(real_eigs, pairs, seed=0):
    """A real matrix with the given real eigenvalues and complex pairs (a +- ib), disguised by a
    random similarity transform."""
    blocks = [np.array([[r]]) for r in real_eigs] + [np.array([[a, -b], [b, a]]) for a, b in pairs]
    n = sum(bl.shape[0] for bl in blocks)
    D = np.zeros((n, n))
    i = 0
    for bl in blocks:
        k = bl.shape[0]
        D[i:i + k, i:i + k] = bl
        i += k
    rng = np.random.default_rng(seed)
    T = rng.normal(size=(n, n)) + n * np.eye(n)
    return T @ D @ np.linalg.inv(T)


CASES = [
    (STABLE, [-1.0, -0.5, -3.0], [(-0.2, 2.0)]),
    (SADDLE, [0.4, -0.5, -3.0], [(-0.2, 2.0)]),
    (UNSTABLE_FOCUS, [-1.0, -0.5, -3.0], [(0.1, 2.0)]),
    (UNSTABLE_NODE, [0.4, 1.5, -3.0], [(-0.2, 2.0)]),
    (SADDLE_FOCUS, [0.4, -0.5, -3.0], [(0.3, 1.0)]),
    (SADDLE_NODE, [0.4, 1.5, 0.7], [(-0.2, 2.0)]),
    (OTHER, [-0.4, -1.5, -0.7], [(0.2, 2.0), (0.1, 5.0)]),  # two unstable pairs
    (OTHER, [0.4, 1.5, 0.7, 2.0], []),                        # four real unstable
    (OTHER, [0.4, 1.5], [(0.2, 2.0)]),                        # two real and a pair
]


@pytest.mark.parametrize("expected,reals,pairs", CASES)
def test_classifier_constructed_matrices(expected, reals, pairs):
    A = _matrix(reals, pairs)
    assert classify(np.linalg.eigvals(A)[None, :])[0] == expected


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-5, 5).filter(lambda v: abs(v) > 1e-3), min_size=0, max_size=4),
       st.lists(st.tuples(st.floats(-5, 5).filter(lambda v: abs(v) > 1e-3), st.floats(0.1, 5)), min_size=0, max_size=2),
       st.integers(0, 1000))
def test_classifier_counts_property(reals, pairs, seed):
    """Property: the class follows from the counts of unstable reals and pairs, whatever the basis."""
    if not reals and not pairs:
        return
    A = _matrix(reals, pairs, seed)
    nr = sum(r > 0 for r in reals)
    npair = sum(a > 0 for a, _ in pairs)
    table = {(0, 0): STABLE, (1, 0): SADDLE, (0, 1): UNSTABLE_FOCUS, (2, 0): UNSTABLE_NODE,
             (1, 1): SADDLE_FOCUS, (3, 0): SADDLE_NODE}
    assert classify(np.linalg.eigvals(A)[None, :])[0] == table.get((nr, npair), OTHER)


def test_classifier_never_crashes_on_nan():
    assert classify(np.array([[np.nan, 1.0]]))[0] == -1


# -- errors ------------------------------------------------------------------------

def _one_line_error(exc_info, *words):
    msg = str(exc_info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("mutate,field", [
    (lambda d: d["geometry"].pop("S"), "geometry.S"),
    (lambda d: d["tables"]["CX"]["data"].pop(), "tables.CX.data"),
    (lambda d: d["breakpoints"]["alpha_deg"].__setitem__(3, -20.0), "breakpoints.alpha_deg"),
    (lambda d: d["tables"]["Cmq"]["data"].__setitem__(2, float("nan")), "tables.Cmq.data"),
    (lambda d: d["units"].__setitem__("length", "furlong"), "units.length"),
    (lambda d: d["mass"].__setitem__("Ixx", "heavy"), "mass.Ixx"),
    (lambda d: d["limits"].__setitem__("rudder", [30, -30]), "limits.rudder"),
    (lambda d: d.__setitem__("model", "f99"), "model"),
    (lambda d: d["tables"]["CX"].__setitem__("axes", ["alpha_deg", "elevator_deg"]), "tables.CX.axes"),
])
def test_malformed_aircraft_file(aircraft_copy, mutate, field):
    folder, doc, save = aircraft_copy("f16-sl", "broken")
    mutate(doc)
    save()
    with pytest.raises(AircraftDataError) as e:
        load_aircraft(folder)
    _one_line_error(e, str(folder / "aircraft.json"), field)


def test_aircraft_file_not_json(aircraft_copy):
    folder, doc, save = aircraft_copy("f16-sl", "broken")
    save(text="{ not json")
    with pytest.raises(AircraftDataError) as e:
        load_aircraft(folder)
    _one_line_error(e, "aircraft.json", "not valid JSON")


@pytest.mark.parametrize("system,values,words", [
    ("reduced", {"alpha": 0.1, "beta": 0.0}, ["3 constraints", "got 2"]),
    ("reduced", {"alpha": 0.1, "beta": 0.0, "omega": 0.0}, ["unknown maneuver parameter", "omega"]),
    ("reduced", {"alpha": 0.1, "beta": 0.0, "omega_v": float("nan")}, ["finite"]),
    ("full", {"V": 100.0, "turn_rate": 0.1, "radius": 100.0, "beta": 0.0}, ["not both"]),
    ("full", {"V": -5.0, "turn_rate": 0.1, "gamma": 0.0, "beta": 0.0}, ["positive"]),
    ("wobbly", {"alpha": 0.1}, ["unknown system"]),
])
def test_malformed_trim_spec(system, values, words):
    with pytest.raises(SpecError) as e:
        trim(F16, COND, system, values)
    _one_line_error(e, *words)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "aeset.engine.cli", *args], capture_output=True, text=True,
                          timeout=120)


def test_cli_trim_json_matches_published():
    p = _cli("trim", "--aircraft", "f16-sl", "--system", "full", "--altitude-ft", "0", "--atmosphere",
             "stevens-lewis", "--xcg", "0.35", "--set", "V_fps=502", "--set", "gamma=0", "--set", "turn_rate=0",
             "--set", "beta=0", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["status"] == "attainable"
    assert out["state"]["alpha"] == pytest.approx(0.03691, abs=0.05 * DEG)
    assert math.degrees(out["controls"]["elevator"]) == pytest.approx(-0.7588, abs=0.05)
    assert out["controls"]["throttle"] == pytest.approx(0.1385, abs=0.002)
    assert out["residual_norm"] <= 1e-9
    assert len(out["eigenvalues"]) == 8 and out["stability_class"] in ("stable", "saddle")
    assert out["iterations"] > 0


@pytest.mark.parametrize("args,word", [
    (["--aircraft", "f16-sl", "--system", "reduced", "--set", "alpha=5", "--set", "beta=0"], "3 constraints"),
    (["--aircraft", "nope", "--system", "reduced"], "unknown aircraft"),
    (["--aircraft", "f16-sl", "--system", "reduced", "--set", "alpha=x"], "not a number"),
    (["--aircraft", "f16-sl", "--system", "full", "--set", "gamma=0", "--set", "beta=0", "--set", "turn_rate=0"], "V"),
    (["--aircraft", "f16-sl", "--system", "full", "--altitude-m", "30000", "--mach", "0.4"], "altitude"),
])
def test_cli_bad_input_one_line_exit_2(args, word):
    p = _cli("trim", *args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_wild_guesses_never_raise_or_warn():
    """Newton from garbage seeds (far outside X and U, NaN) ends every point with a status."""
    import warnings

    prob = TrimProblem(F16, COND, REDUCED, ("alpha", "beta", "omega_v"))
    rng = np.random.default_rng(3)
    y = np.stack([rng.uniform(-0.2, 0.8, 300), rng.uniform(-0.4, 0.4, 300), rng.uniform(-4, 4, 300)], axis=1)
    z0 = prob.default_guess(y) + rng.normal(size=(300, 8)) * rng.uniform(0, 5, (300, 1))
    z0[:5] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = prob.solve(y, z0)
    assert set(np.unique(b.status)) <= set(Status)
    assert np.all(b.status[:5] == Status.NOT_CONVERGED)  # NaN seeds: not converged, not a crash
    # whatever it found attainable is a true equilibrium
    assert np.all(b.residual_norm[b.attainable] <= 1e-9)


def test_stability_class_agrees_with_nonlinear_simulation():
    """Physics, not algebra: integrate the nonlinear equations from a perturbed equilibrium.
    A stable point's perturbation decays; a saddle's grows along its unstable eigenvector at the
    rate of the unstable eigenvalue (checked to 2 %: the growth is measured over 3 time constants
    with an initial size of 1e-7, where nonlinear terms are ~1e-7 relative)."""
    from scipy.integrate import solve_ivp

    prob = TrimProblem(F16, COND, REDUCED, ("alpha", "beta", "omega_v"))
    n = REDUCED.n

    def run(r, dx0, t_end):
        f = lambda t, x: prob.dyn.f(x[None, :], r.u[None, :])[0]
        sol = solve_ivp(f, (0.0, t_end), r.x + dx0, method="DOP853", rtol=1e-10, atol=1e-14)
        return sol

    # alpha between table breakpoints (every 5 deg): at a breakpoint the equations have a kink and A
    # (a central difference) is the mean of the two one-sided Jacobians (docs/conventions.md)
    # alpha 7 deg, not 11: there the slowest mode's real part is -0.019 1/s, so 6 time constants
    # were 313 s of integration (49,000 model calls, 50-100 s of the suite); here it is -0.19 1/s
    stable = trim(F16, COND, "reduced", {"alpha": 7 * DEG, "beta": 0.0, "omega_v": 130 * DEG})
    assert stable.stability_class == "stable"
    # over 6 time constants of the slowest mode the perturbation shrinks by e^-6 ~ 0.0025; allow
    # 0.05 for the non-normal transient (eigenvectors are not orthogonal)
    t_end = 6.0 / abs(stable.eigenvalues.real.max())
    sol = run(stable, 1e-4 * np.ones(n), t_end)
    assert np.linalg.norm(sol.y[:, -1] - stable.x) < 0.05 * np.linalg.norm(1e-4 * np.ones(n))

    saddle = trim(F16, COND, "reduced", {"alpha": 11 * DEG, "beta": 0.0, "omega_v": 0.0})
    assert saddle.stability_class == "saddle"
    ev = saddle.eigenvalues
    k = int(np.argmax(ev.real))
    lam = ev[k].real
    v = np.real(saddle.eigenvectors[:, k])
    T = 3.0 / lam
    sol = run(saddle, 1e-7 * v / np.linalg.norm(v), T)
    growth = np.linalg.norm(sol.y[:, -1] - saddle.x) / 1e-7
    assert growth == pytest.approx(np.exp(lam * T), rel=0.02)


def test_table_breakpoint_is_flagged():
    """alpha = 10 deg is a table breakpoint: f has a kink there and the one-sided Jacobians differ
    (for the f16 at Omega_V = 0 the short period is an oscillatory stable pair just below 10 deg and a
    real divergence just above); between breakpoints the point is smooth.  beta = 0 with zero
    aileron and rudder is smooth in beta: the kinked tables are multiplied by zero deflections."""
    ac = load_aircraft("f16")
    on = trim(ac, COND, "reduced", {"alpha": 10 * DEG, "beta": 0.0, "omega_v": 0.0})
    # beta = 0 is a breakpoint of the control-derivative tables too: stay off it
    off = trim(ac, COND, "reduced", {"alpha": 11 * DEG, "beta": 1 * DEG, "omega_v": 20 * DEG})
    assert on.nonsmooth == "kink, class differs on the two sides"
    assert off.nonsmooth == "smooth"
    # A at the kink is the mean of the Jacobians just below and just above it
    lo = trim(ac, COND, "reduced", {"alpha": (10 - 1e-6) * DEG, "beta": 0.0, "omega_v": 0.0})
    hi = trim(ac, COND, "reduced", {"alpha": (10 + 1e-6) * DEG, "beta": 0.0, "omega_v": 0.0})
    assert np.allclose(on.A, 0.5 * (lo.A + hi.A), rtol=1e-3, atol=1e-4)
