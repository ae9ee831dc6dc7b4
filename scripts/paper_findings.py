"""The rows of docs/paper-comparison.md: per paper figure, what the paper states and what aeset's
section shows, read with the engine's analysis API (``aeset.engine.analysis``: boundary points,
edge limits, class and status counts, extents, mirror symmetry, events).  This module only
chooses what to read and words it; ``agrees`` compares aeset's value with the paper's statement
within the tolerance written at each row.  Values are SI inside and shown in display units
(``aeset.engine.units.display_value``).

scripts/make_sensitivity.py replaces ``load``, ``compute`` and ``load_aircraft`` of this module to
read the same rows under other modelling choices.

    from paper_findings import all_findings   # scripts/ on the path
"""
from __future__ import annotations

import dataclasses
import json
from collections import Counter

import numpy as np

from aeset.engine import analysis as an
from aeset.engine.aircraft import DATA_DIR, load_aircraft
from aeset.engine.choices import read_choices
from aeset.engine.compute import AxisSpec, compute
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.stability import STABLE
from aeset.engine.status import Status
from aeset.engine.units import DEG, display_unit, display_value

SECTIONS = DATA_DIR / "sections"
# how the prose names a parameter (its unit comes from the engine's vocabulary)
WORDS = {"omega_v": "Omega_V", "mach": "Mach number", "turn_rate": "turn rate Omega",
         "gamma": "flight-path angle gamma"}
LABEL = {"f18-harv": "F-18 HARV", "f16": "F-16", "f14": "F-14 (substitute data)"}


def load(name: str) -> Section:
    return Section.load(SECTIONS / f"{name}.h5")


def deg(v):
    return np.asarray(v) / DEG if np.ndim(v) else float(v) / DEG


def disp(name: str, v) -> float:
    return float(display_value(name, v)[0])


def word(name: str) -> str:
    return WORDS.get(name, name)


def num(x: float, nd: int = 0) -> str:
    """A number for prose: thousands separated by a thin space, as the paper writes them."""
    return f"{x:,.{nd}f}".replace(",", "\u2009")


def counts(c: Counter, total: bool = True) -> str:
    if not c:
        return "none"
    s = ", ".join(f"{k} {v}" for k, v in c.most_common())
    return f"{s} (of {sum(c.values())})" if total else s


def later(value: float, ref: float, unit: str, nd: int = 0) -> str:
    d = value - ref
    return f"{num(abs(d), nd)} {unit} {'later' if d > 0 else 'earlier'} than the paper's {ref:g}"


def span(lo: float, hi: float, unit: str, nd: int = 1) -> str:
    return f"{lo:.{nd}f} .. {hi:.{nd}f} {unit}"


def heading(name: str) -> str:
    """A figure's heading from its preset's spec: aircraft, axes (a line's range), fixed values, condition."""
    p = PRESETS[name]
    spec = p.spec

    def value(k, v):
        return f"{disp(k, v):g} {display_unit(k)}".strip()
    parts = [LABEL.get(spec.aircraft, spec.aircraft)]
    fixed = [f"level {'right' if v > 0 else 'left'} turns, R = {num(abs(v))} m" if k == "radius"
             else f"{word(k)} = {value(k, v)}" for k, v in spec.fixed]
    if len(spec.axes) == 1:
        a = spec.axes[0]
        parts += fixed + [f"{word(a.name)} from {disp(a.name, a.start):g} to {value(a.name, a.stop)}"]
    else:
        parts += [" x ".join(word(a.name) for a in spec.axes)] + fixed
    if not {a.name for a in spec.axes} & {"mach", "altitude"}:
        parts.append(f"M {spec.mach:g}, H {spec.altitude / 1000:g} km")
    return f"{p.figure}: " + ", ".join(parts)


class Figure:
    def __init__(self, preset: str):
        self.preset = preset
        self.heading = heading(preset)
        self.rows: list[tuple[str, str, str, bool | None]] = []  # (finding, paper, aeset, agrees)
        self.notes: list[str] = []

    def row(self, what, paper, aeset, agrees: bool | None = None):
        """``agrees``: True / False when the paper's statement can be checked, None otherwise."""
        self.rows.append((what, paper, aeset, None if agrees is None else bool(agrees)))

    def note(self, text):
        self.notes.append(text)


# -- what the aircraft data say (for the notes) ------------------------------------------------

def json_unit(ac, kind: str) -> str:
    return json.loads((ac.path / "aircraft.json").read_text())["units"][kind]


def aileron_limits(name: str) -> tuple[str, str | None]:
    """The aileron limits aeset uses and the alternative the aircraft's choices.json offers (deg)."""
    ac = load_aircraft(name)
    lo, hi = deg(ac.control_min[1]), deg(ac.control_max[1])
    used = f"+-{hi:g} deg" if lo == -hi else f"{lo:g}/{hi:+g} deg"
    alt = read_choices(ac.path).get("aileron_limit", {}).get("options", {})
    others = [o["set"]["limits.aileron"] for o in alt.values() if "limits.aileron" in o.get("set", {})]
    return used, (f"{others[0][0]:g}/{others[0][1]:+g} deg" if others else None)


def thrust_text(name: str) -> str:
    ac = load_aircraft(name)
    c = getattr(ac.model.engine, "c", {})
    if "thrust_max_sl" in c:
        return f"{num(c['thrust_max_sl'])} {json_unit(ac, 'force')}, density lapse"
    return type(ac.model.engine).__name__


# -- Fig. 3: the F-18's turn envelopes and helices ---------------------------------------------

def _edge_reading(s: Section, side: int) -> tuple[tuple, tuple]:
    """(min, median, max) of alpha and of |phi| (deg) at the envelope's Mach edge on ``side``."""
    return an.spread(deg(an.edge_state(s, 0, side, "alpha"))), an.spread(deg(an.edge_state(s, 0, side, "phi")))


def _reading_text(a, p) -> str:
    return f"alpha {a[0]:.0f} .. {a[2]:.0f} deg (median {a[1]:.0f}), |phi| {p[0]:.0f} .. {p[2]:.0f} deg (median {p[1]:.0f})"


def f18_envelope(results: dict, extra: dict) -> list[Figure]:
    out = []
    for name in ("f18-fig3a", "f18-fig3b"):
        s = load(name)
        F = Figure(name)
        n_att = an.count_attainable(s)
        m0, m1 = an.attainable_extent(s, 0)
        h0, h1 = an.attainable_extent(s, 1)
        F.row("attainable region", "Mach x altitude envelope (picture)",
              f"{n_att} of {s.attainable.size} points; Mach {m0:.2f} .. {m1:.2f}, altitude {h0 / 1000:.1f} .. "
              f"{h1 / 1000:.1f} km")
        hi_c, lo_c = an.side_limits(s, 0, +1), an.side_limits(s, 0, -1)
        hi_a, hi_p = _edge_reading(s, +1)
        lo_a, lo_p = _edge_reading(s, -1)
        F.row("high-Mach boundary: limit", "max throttle", counts(hi_c), hi_c.most_common(1)[0][0] == "throttle")
        F.row("high-Mach boundary: alpha, |phi|", "alpha ~ 10 deg, phi ~ 80 deg", _reading_text(hi_a, hi_p),
              abs(hi_a[1] - 10) <= 5 and abs(hi_p[1] - 80) <= 10)
        F.row("low-Mach boundary: limit", "elevator at its minimum (full nose-up)", counts(lo_c),
              lo_c.most_common(1)[0][0] == "elevator" and lo_c["elevator"] > lo_c["throttle"])
        F.row("low-Mach boundary: alpha, |phi|", "alpha ~ 50 deg, phi ~ 30 deg", _reading_text(lo_a, lo_p),
              abs(lo_a[1] - 50) <= 5 and abs(lo_p[1] - 30) <= 10)
        cc = an.class_counts(s)
        F.row("stability", "(picture)", f"{cc.get('stable', 0)} stable of {n_att} attainable ({counts(cc, total=False)})")
        out.append(F)
    a, b = load("f18-fig3a"), load("f18-fig3b")
    same = an.attainable_agreement(a, b)
    out[1].row("right vs left regions", "practically identical",
               f"attainable masks agree at {same} of {a.attainable.size} points", same >= 0.98 * a.attainable.size)
    hx, hb = results["hx"], results["h_x"]
    lines = [f"h_x = {h:+.0f}: right {hx[h][0][0]} / left {hx[h][1][0]} stable (attainable {hx[h][0][1]} / {hx[h][1][1]})"
             for h in sorted(hx, key=lambda v: (v != -hb, v))]
    r0, l0 = hx[0.0]
    rb, lb = hx[hb]
    out[1].row("left turns more stable than right", "yes, due to the engine rotors",
               f"right {rb[0]} / left {lb[0]} stable points (h_x = {hb:+.0f} kg m^2/s)", lb[0] > rb[0])
    out[1].row("stable points right / left vs engine momentum h_x (kg m^2/s), computed here",
               "the difference is due to the rotors", "; ".join(lines), abs(r0[0] - l0[0]) <= 0.05 * max(r0[0], l0[0], 1))
    # Fig. 3c: the envelope's two Mach edges at the altitude nearest 1.5 km
    j = an.nearest(b.axes[1].values, 1500.0)
    edges = ((an.edge_points(b, 0, +1, rows=[j])[0], "high-Mach"), (an.edge_points(b, 0, -1, rows=[j])[0], "low-Mach"))
    holds_3c, txt = _fig3c_pair(b, edges)
    out[1].row(f"Fig. 3c: left turns at H {b.axes[1].values[j] / 1000:.2f} km, the envelope's two Mach edges",
               "M 0.6: all stable; M 0.15: phugoid oscillatory unstable", txt, holds_3c)
    holds_3c_other, txt = _fig3c_pair(results["hx_sections"][-hb], edges)
    out[1].row(f"Fig. 3c with h_x = {-hb:+.0f} (computed here)", "as above", txt)
    out[1].note(rotor_note(results, holds_3c, holds_3c_other))
    out[0].note(envelope_high_note(a))
    out[0].note(envelope_low_note(a))
    return out


def _fig3c_pair(sec: Section, edges) -> tuple[bool, str]:
    """The paper's Fig. 3c reading at two grid points: (the fast one stable and the slow one with an
    oscillatory instability, text)."""
    txt = []
    for idx, what in edges:
        unst = an.unstable_eigenvalues(sec["eigenvalues"][idx])
        z = ", ".join(f"{v.real:.3f}" + (f" +- {v.imag:.3f}j" if v.imag > 1e-9 else "") for v in unst)
        txt.append(f"{what} edge M {sec.axes[0].values[idx[0]]:.3f}: {an.class_label(sec['stability'][idx])}"
                   + (f" (unstable: {z} 1/s)" if unst.size else ""))
    (fast, _), (slow, _) = edges
    slow_osc = bool(sec.attainable[slow] and an.oscillatory_unstable(sec["eigenvalues"][slow]))
    return int(sec["stability"][fast]) == STABLE and slow_osc, "; ".join(txt)


def rotor_note(results, holds_3c, holds_3c_other) -> str:
    """The three rotor statements of the paper (Figs. 3b, 3c, 3d) under h_x and -h_x, counted."""
    hx, hb = results["hx"], results["h_x"]
    r0, l0 = hx[0.0]
    sn, _, sp, _ = an.stable_by_sign(load("f18-fig3d"), 0)
    on, _, op, _ = results["hx3d"][-hb]
    holds = {hb: [hx[hb][1][0] > hx[hb][0][0], holds_3c, sn > sp],
             -hb: [hx[-hb][1][0] > hx[-hb][0][0], holds_3c_other, on > op]}
    if abs(r0[0] - l0[0]) <= 0.05 * max(r0[0], l0[0], 1):
        verdict = ["with h_x = 0 the right/left difference disappears, so it is the rotor term"]
    else:
        verdict = [f"with h_x = 0 a difference remains (right {r0[0]}, left {l0[0]} stable)"]
    (rp, lp), (rm, lm) = hx[abs(hb)], hx[-abs(hb)]
    if lp[0] > rp[0] and rm[0] > lm[0]:
        verdict.append(f"the sign decides which side is the more stable: with h_x = {num(abs(hb))} left turns, "
                       f"with h_x = -{num(abs(hb))} right turns")
    n = {h: f"{sum(v)} of {len(v)}" for h, v in holds.items()}
    return ("**Engine rotor check** (computed by this script): " + "; ".join(verdict) + ". "
            f"aeset uses h_x = {num(hb)} kg m^2/s (data/aircraft/f18-harv/SOURCE.md). The literal reading of the "
            "paper's printed eq. (1) (+h_p r in the pitch moment, where aeset's I w' = M - w x (I w + h) gives "
            f"-h_x r) would be h_x = {num(-hb)}. Of the paper's three rotor statements (left turns more stable, "
            "Fig. 3b; the Fig. 3c pair, fast edge stable and slow edge with an oscillatory unstable phugoid; "
            f"negative rotation the more stable, Fig. 3d) {n[-hb]} hold with h_x = {num(-hb)} and "
            f"{n[hb]} with h_x = {num(hb)}. aeset follows the sign under which the paper's computations hold "
            "(the printed eq. (1) and its right/left convention, right = positive turn rate, phi > 0, would give "
            "the other).")


def envelope_high_note(s: Section) -> str:
    """What ends the Fig. 3a envelope on its high-Mach side, altitude by altitude."""
    ac = load_aircraft(s.attrs["aircraft"])
    H = s.axes[1].values
    by_alt = an.edge_limits(s, 0, +1)
    state_alts = [H[j] for j, g in by_alt if g == "state"]
    thr_alts = [H[j] for j, g in by_alt if g == "throttle"]
    eng = ac.model.engine
    thrust = (f"{num(eng.c['thrust_max_sl'])} {json_unit(ac, 'force')} sea-level static, density lapse, no Mach effect"
              if "thrust_max_sl" in getattr(eng, "c", {}) else type(eng).__name__)
    parts = []
    if state_alts:
        parts.append(f"up to {max(state_alts) / 1000:.1f} km the high-Mach side ends at the model's validity "
                     f"M {ac.mach_range[1]:g} (limit 'V', drawn as a state limit)")
    if thr_alts:
        parts.append(f"from {min(thr_alts) / 1000:.1f} km up it is the throttle")
    return ("The envelope's high-Mach side: " + "; ".join(parts) + f". The thrust model ({thrust}) is a guess "
            "(SOURCE.md), so the ceiling and the high-Mach edge are not the paper's numbers to expect.")


def envelope_low_note(s: Section) -> str:
    """What ends the Fig. 3a envelope on its low-Mach side, and alpha, phi there, low and high."""
    H = s.axes[1].values
    rows = [(j, g) for j, g in an.edge_limits(s, 0, -1) if g != "grid edge"]
    js = [j for j, _ in rows]
    alphas = deg(an.edge_state(s, 0, -1, "alpha", rows=js))
    phis = deg(an.edge_state(s, 0, -1, "phi", rows=js))
    a = an.spread(alphas)
    return (f"The low-Mach side is limited by the {rows[0][1]} at {H[js[0]] / 1000:.1f} km and by the {rows[-1][1]} at "
            f"{H[js[-1]] / 1000:.1f} km; alpha there is {a[0]:.0f} .. {a[2]:.0f} deg (median {a[1]:.0f}, the paper "
            f"gives ~50), |phi| {phis[0]:.0f} deg at the lowest altitude and {phis[-1]:.0f} deg at the highest (the "
            "paper gives ~30).")


def f18_helices(results: dict) -> Figure:
    s = load("f18-fig3d")
    F = Figure("f18-fig3d")
    lg, lw = results["gamma_line"], results["omega_line"]  # Omega = 0 with gamma varying; gamma = 0 with Omega
    g0, g1 = (deg(v) for v in an.attainable_extent(lg, 0))
    F.row("straight flight (Omega = 0)", "-8 < gamma < 30 deg",
          f"{g0:.1f} <= gamma <= {g1:.1f} deg (line of {lg.axes[0].values.size} points computed here); ends: "
          f"{line_ends(lg)}" if an.count_attainable(lg) else "no attainable point",
          an.count_attainable(lg) and abs(g0 + 8) <= 1.5 and abs(g1 - 30) <= 3)
    w0, w1 = (deg(v) for v in an.attainable_extent(lw, 0))
    F.row("level turns (gamma = 0)", "|Omega| <= 9 deg/s",
          f"{w0:.2f} .. {w1:.2f} deg/s (line computed here); ends: {line_ends(lw)}" if an.count_attainable(lw) else "none",
          an.count_attainable(lw) and abs(max(-w0, w1) - 9) <= 1)
    up, dn = an.side_limits(s, 1, +1), an.side_limits(s, 1, -1)
    F.row("upper gamma boundary (climb): limit", "max throttle (the paper's 'right' boundary)", counts(up),
          up.most_common(1)[0][0] == "throttle")
    F.row("lower gamma boundary (descent): limit", "zero throttle (the paper's 'left' boundary)", counts(dn),
          dn.most_common(1)[0][0] == "throttle")
    sn, an_, sp, ap = an.stable_by_sign(s, 0)
    F.row("stability Omega < 0 vs Omega > 0", "negative rotation relatively more stable (rotors)",
          f"Omega < 0: {sn} stable of {an_}; Omega > 0: {sp} of {ap}", sn > sp)
    for h, r in results["hx3d"].items():
        F.row(f"same with h_x = {h:+.0f} (computed here)", "-", f"Omega < 0: {r[0]} stable of {r[1]}; Omega > 0: {r[2]} of {r[3]}")
    deep = s.attainable & an.axis_band(s, 1, hi=-30 * DEG)
    if deep.any():
        o0, o1 = (deg(v) for v in an.axis_extent_where(s, 0, deep))
        txt = (f"{an.count_attainable(s, deep)} attainable points at Omega from {o0:.1f} to {o1:.1f} deg/s; "
               f"{counts(an.class_counts(s, deep), total=False)}")
    else:
        txt = "none"
    F.row("steep-dive 'sleeves' (gamma < -30 deg)", "two sleeves at negative gamma, stable or unstable", txt)
    F.note("Omega is on the horizontal axis here and gamma on the vertical: the paper's 'right and left boundaries' "
           "at max / zero throttle are read as the climb and descent limits (max and min gamma).")
    return F


def line_ends(sec: Section) -> str:
    return ", ".join(f"{end} {var} {side or ''}".strip() if var else f"{end} grid edge"
                     for end, var, side in an.line_ends(sec))


# -- Figs. 4, 6, 8: the reduced sections -------------------------------------------------------

def reduced_four(prefix: str) -> list[Figure]:
    out = []
    for letter in "abcd":
        s = load(f"{prefix}{letter}")
        F = Figure(f"{prefix}{letter}")
        ext = []
        for k, ax in enumerate(s.axes[:2]):
            lo, hi = (disp(ax.name, v) for v in an.attainable_extent(s, k))
            ext.append(f"{ax.name} {span(lo, hi, display_unit(ax.name), 0)}")
        F.row("attainable", "(picture)", f"{an.count_attainable(s)} of {s.attainable.size} points; " + ", ".join(ext))
        bc = an.boundary_counts(s)
        by_surface = sum(bc[c] for c in ("elevator", "aileron", "rudder"))
        F.row("boundary limited by", "saturation of rudder, aileron or elevator", counts(bc),
              by_surface >= 0.75 * sum(bc.values()))
        F.row("stability classes", "(picture)", counts(an.class_counts(s), total=False))
        out.append(F)
    return out


def _max_abs(sec: Section, lo_deg, hi_deg, closed="neither") -> tuple[float, float]:
    """Largest +/- attainable value of axis 1 (display units) where axis 0 (deg) is in the band."""
    rows = an.band(sec.axes[0].values, lo_deg * DEG if lo_deg is not None else None,
                   hi_deg * DEG if hi_deg is not None else None, closed=closed)
    return tuple(disp(sec.axes[1].name, v) for v in an.max_abs_attainable(sec, 1, rows))


def _rows_in(sec: Section, lo_deg, hi_deg, closed="both") -> np.ndarray:
    return np.flatnonzero(an.band(sec.axes[0].values, lo_deg * DEG, hi_deg * DEG, closed=closed))


def f18_reduced(extra) -> list[Figure]:
    figs = reduced_four("f18-fig4")
    a, b = load("f18-fig4a"), load("f18-fig4b")
    j0 = an.nearest(a.axes[1].values, 0.0)
    col = an.axis_index_mask(a, 1, j0)
    low = col & an.axis_band(a, 0, 0.0, 27 * DEG)
    n_st = an.count_class(a, STABLE, low)
    figs[0].row(f"stable at low alpha (beta = {deg(a.axes[1].values[j0]):+.1f} deg, 0 < alpha < 27)",
                "stable for alpha < 27 deg",
                f"{n_st} of {int(low.sum())} points stable, {an.count_attainable(a, low)} attainable", n_st == low.sum())
    first = deg(an.axis_extent_where(a, 0, an.unstable_mask(a) & col & an.axis_band(a, 0, lo=0.0))[0])
    found = bool(np.isfinite(first))
    figs[0].row("first unstable alpha at beta ~ 0", "27 deg (stable below)", f"{first:.1f} deg" if found else "none",
                found and abs(first - 27) <= 3)
    pb, nb = _max_abs(a, 0, 10)
    figs[0].row("max |beta| at 0 < alpha < 10 deg", "bigger than F-16's and F-14's", f"+{pb:.1f} / -{nb:.1f} deg")
    if found and abs(first - 27) > 3:
        figs[0].note(f"The F-18's stable region at zero sideslip reaches alpha {first:.0f} deg, not 27: the "
                     "simplified HARV model (linear in beta and the rates) has no lateral departure near alpha 27 deg "
                     "at this condition.")
    extra["f18_beta"] = max(pb, nb)
    in_band = b.attainable & an.axis_band(b, 0, 8 * DEG, 20 * DEG)
    inner = in_band & an.axis_band(b, 1, hi=60 * DEG, closed="right", absolute=True)
    outer = in_band & an.axis_band(b, 1, lo=60 * DEG, absolute=True)
    n_in = an.count_class(b, STABLE, inner)
    figs[1].row("8 < alpha < 20, |Omega_V| <= 60 deg/s", "stable",
                f"{n_in} of {an.count_attainable(b, inner)} attainable points stable", n_in >= 0.9 * inner.sum())
    n_out = an.count_oscillatory_unstable(b, outer)
    figs[1].row("8 < alpha < 20, |Omega_V| > 60 deg/s", "oscillatory unstable (inertia coupling)",
                f"{n_out} of {an.count_attainable(b, outer)} oscillatory unstable, "
                f"{an.count_class(b, STABLE, outer)} stable", n_out >= 0.75 * outer.sum())
    w_min = deg(an.smallest_abs(b, 1, an.oscillatory_unstable_mask(b) & in_band))
    step = deg(b.axes[1].values[1] - b.axes[1].values[0])
    figs[1].row("smallest |Omega_V| oscillatory unstable in that band", "60 deg/s",
                f"{w_min:.0f} deg/s (grid step {step:.1f})" if np.isfinite(w_min) else "none")
    pw, nw = _max_abs(b, 0, 20, closed="both")
    extra["f18_roll"] = max(pw, nw)
    figs[1].row("max |Omega_V| at 0 <= alpha <= 20", "about 1/3 of the F-16's", f"+{pw:.0f} / -{nw:.0f} deg/s")
    lim = an.both_side_limits(b, 1, rows=_rows_in(b, 0, 20))
    figs[1].row("roll-rate boundary (0 <= alpha <= 20): limit", "rudder and aileron saturation", counts(lim),
                lim["aileron"] + lim["rudder"] > lim["elevator"])
    return figs


def f16_reduced(extra) -> list[Figure]:
    figs = reduced_four("f16-fig6")
    a, b = load("f16-fig6a"), load("f16-fig6b")
    pb, nb = _max_abs(a, 0, 10)
    extra["f16_beta"] = max(pb, nb)
    figs[0].row("max |beta| at 0 < alpha < 10 deg", "smaller than the F-18's",
                f"+{pb:.1f} / -{nb:.1f} deg (F-18: {extra['f18_beta']:.1f})", max(pb, nb) < extra["f18_beta"])
    frac = {}
    for lo, hi in ((-20, 30), (30, 90)):
        diff, tot = an.mirror_asymmetry(a, 1, mask=an.band(a.axes[0].values, lo * DEG, hi * DEG, closed="left"))
        frac[lo] = diff / max(tot, 1)
        figs[0].row(f"beta asymmetry, {lo} <= alpha < {hi}",
                    "asymmetric at high alpha (vortex asymmetry)" if lo == 30 else "-",
                    f"{diff} of {tot} points differ from their beta mirror ({100 * frac[lo]:.0f} %)",
                    (frac[30] > frac[-20]) if lo == 30 else None)
    pw, nw = _max_abs(b, 0, 20, closed="both")
    ratio = max(pw, nw) / extra["f18_roll"]
    figs[1].row("max |Omega_V| at 0 <= alpha <= 20", "about 3 times the F-18's",
                f"+{pw:.0f} / -{nw:.0f} deg/s; ratio to the F-18 {ratio:.2f}", abs(ratio - 3) <= 0.5)
    lim = an.both_side_limits(b, 1, rows=_rows_in(b, 0, 20))
    figs[1].row("roll-rate boundary (0 <= alpha <= 20): limit", "elevator saturation", counts(lim),
                lim.most_common(1)[0][0] == "elevator")
    high = b.attainable & an.axis_band(b, 0, lo=60 * DEG)
    if high.any():
        a0, a1 = (deg(v) for v in an.axis_extent_where(b, 0, high))
        groups = []
        for sign_band in (an.axis_band(b, 1, hi=0.0), an.axis_band(b, 1, lo=0.0)):
            lo, hi = (deg(v) for v in an.axis_extent_where(b, 1, high & sign_band))
            groups.append((lo, hi))
        both = all(np.isfinite(g[0]) for g in groups)
        rates = " and ".join(f"{g[0]:.0f} .. {g[1]:.0f}" if np.isfinite(g[0]) else "none" for g in groups)
        figs[1].row("flat-spin islands (alpha > 60 deg)", "two groups, positive and negative rotation",
                    f"{an.count_attainable(b, high)} points, alpha {a0:.0f} .. {a1:.0f} deg, Omega_V {rates} deg/s; "
                    f"{counts(an.class_counts(b, high), total=False)}", both)
    if abs(ratio - 3) > 0.5:
        used, other = aileron_limits("f18-harv")
        figs[1].note(f"The roll-rate ratio is {ratio:.1f}, not 3. The F-16 is the full NASA TP-1538 data set (the paper "
                     "used a 'reduced data set derived from' it, ref. 2); the F-18 is the simplified HARV model with an "
                     f"assumed aileron limit of {used}. A larger F-18 aileron travel"
                     + (f" (the source's {other})" if other else "") + " would raise its roll rate, "
                     + ("not lower it, so the difference is not the limit choice alone." if ratio < 3 else
                        "and the ratio further."))
    return figs


def f14_reduced(extra) -> list[Figure]:
    figs = reduced_four("f14-fig8")
    a, b = load("f14-fig8a"), load("f14-fig8b")
    pb, nb = _max_abs(a, 0, 10)
    b14 = max(pb, nb)
    step = deg(a.axes[1].values[1] - a.axes[1].values[0])
    figs[0].row("max |beta| at 0 < alpha < 10 deg", "< 15 deg, between F-16 and F-18",
                f"+{pb:.1f} / -{nb:.1f} deg (F-16 {extra['f16_beta']:.1f}, F-18 {extra['f18_beta']:.1f}; grid step "
                f"{step:.1f})", b14 <= 15.5 and extra["f16_beta"] < b14 < extra["f18_beta"])
    pw, nw = _max_abs(b, 0, 10)
    figs[1].row("max |Omega_V| at 0 < alpha < 10", "< 40 deg/s", f"+{pw:.0f} / -{nw:.0f} deg/s", max(pw, nw) < 40)
    ph, nh = _max_abs(b, 25, None)
    high = b.attainable & an.axis_band(b, 0, lo=25 * DEG)
    n_osc = an.count_oscillatory_unstable(b, high)
    figs[1].row("max |Omega_V| at alpha > 25", "significantly larger, oscillatory unstable",
                f"+{ph:.0f} / -{nh:.0f} deg/s; {n_osc} of {an.count_attainable(b, high)} oscillatory unstable",
                max(ph, nh) > 1.5 * max(pw, nw) and n_osc >= 0.75 * high.sum())
    j0 = an.nearest(b.axes[1].values, 0.0)
    col = an.axis_index_mask(b, 1, j0)
    lo_si, hi_si = an.axis_extent_where(b, 0, an.oscillatory_unstable_mask(b) & col)
    o0, o1 = deg(lo_si), deg(hi_si)
    if np.isfinite(o0):
        below, above = col & an.axis_band(b, 0, hi=lo_si), col & an.axis_band(b, 0, lo=hi_si)
        step = deg(b.axes[0].values[1] - b.axes[0].values[0])
        txt = (f"oscillatory unstable at alpha {o0:.1f} .. {o1:.1f} deg (grid step {step:.1f}); stable "
               f"{an.count_class(b, STABLE, below)} of {an.count_attainable(b, below)} below, "
               f"{an.count_class(b, STABLE, above)} of {an.count_attainable(b, above)} above")
    else:
        txt = "no oscillatory instability"
    figs[1].row(f"stable regions at Omega_V = {deg(b.axes[1].values[j0]):+.1f} deg/s",
                "alpha < 14 and alpha > 21, oscillatory unstable between", txt,
                np.isfinite(o0) and abs(o0 - 14) <= 2 and abs(o1 - 21) <= 2)
    for F, sec in ((figs[0], a), (figs[1], b)):
        sing = an.count_status(sec, Status.SINGULAR_JACOBIAN)
        if sing:
            lo, hi = (deg(v) for v in an.axis_extent_where(sec, 0, an.status_mask(sec, Status.SINGULAR_JACOBIAN)))
            F.note(f"{sing} grid points (alpha {lo:.0f} .. {hi:.0f} deg) have a singular Jacobian "
                   "(drawn as unattainable): the substitute F-14 tables are flat there.")
    return figs


# -- Figs. 5, 7, 9: the lines ------------------------------------------------------------------

def _event_values(s: Section, kind: str) -> list[float]:
    return [disp(s.axes[0].name, v) for v in an.event_values(s, kind)]


def _saturations(s: Section) -> list[tuple[float, str]]:
    return [(disp(s.axes[0].name, v), var) for t, v, var in an.events(s, "saturation")]


def _after(s: Section, lo_disp: float, hi_disp: float | None = None) -> np.ndarray:
    """Attainable line points strictly between two parameter values (display units)."""
    to_si = 1.0 / disp(s.axes[0].name, 1.0)
    return s.attainable & an.axis_band(s, 0, lo_disp * to_si, None if hi_disp is None else hi_disp * to_si)


def f18_roll_line() -> Figure:
    s = load("f18-fig5")
    F = Figure("f18-fig5")
    hopf, sat = _event_values(s, "hopf"), _saturations(s)
    F.row("at Omega_V = 0", "stable", an.class_label(s["stability"][0]), int(s["stability"][0]) == STABLE)
    F.row("Hopf (Dutch roll crosses)", "60 deg/s", ", ".join(f"{v:.1f} deg/s" for v in hopf) or "none",
          len(hopf) == 1 and abs(hopf[0] - 60) <= 6)
    F.row("line ends (saturation)", "line drawn to 145 deg/s; roll rate limited by rudder and aileron (Fig. 4b)",
          ", ".join(f"{var} at {v:.1f} deg/s" for v, var in sat) or "none", bool(sat) and sat[0][1] in ("aileron", "rudder"))
    after = _after(s, hopf[0] if hopf else np.inf)
    n_osc = an.count_oscillatory_unstable(s, after)
    F.row("after the Hopf", "oscillatory unstable (stable LCO)", f"{n_osc} of {int(after.sum())} points oscillatory unstable",
          after.any() and n_osc == after.sum())
    F.row("trim controls over the attainable part", "(picture)",
          "; ".join(f"{c} {span(*(deg(v) for v in an.control_extent(s, c)), 'deg')}" for c in s.controls))
    if len(hopf) == 1 and abs(hopf[0] - 60) > 6:
        used, other = aileron_limits("f18-harv")
        F.note(f"The Hopf point is {later(hopf[0], 60, 'deg/s', 1)}. The F-18 data set is a simplified model whose "
               "identity with the paper's NASA Dryden model is probable, not proven (SOURCE.md); the aileron limit is "
               f"taken as {used}" + (f" (the source's {other} is not used)" if other else "")
               + ", which sets where the line ends.")
    return F


def f16_roll_line() -> Figure:
    s = load("f16-fig7")
    F = Figure("f16-fig7")
    real_unst = an.real_unstable(s["eigenvalues"][0])
    F.row("unstable real eigenvalue at Omega_V = 0 (pitch)", "0.5 rad/s", ", ".join(f"{v:.3f} 1/s" for v in real_unst)
          or "none", real_unst.size == 1 and abs(real_unst[0] - 0.5) <= 0.05)
    ev = [(t, disp(s.axes[0].name, v), var) for t, v, var in an.events(s)]
    for t, v, var in ev:
        if t == "real_crossing":
            F.row("real eigenvalue crosses to the stable side", "yes (pitchfork onset), first event", f"{v:.1f} deg/s",
                  ev[0][0] == "real_crossing")
        elif t == "hopf":
            F.row("Hopf (Dutch roll)", "after a small stable range", f"{v:.1f} deg/s")
        elif t == "saturation":
            F.row("line ends (saturation)", "elevator limits the roll rate (Fig. 6b)", f"{var} at {v:.1f} deg/s",
                  var == "elevator")
    if [t for t, _, _ in ev][:2] == ["real_crossing", "hopf"]:
        between = _after(s, ev[0][1], ev[1][1])
        n_st = an.count_class(s, STABLE, between)
        F.row("stable range between them", "small range of roll rate, then unstable again",
              f"{ev[1][1] - ev[0][1]:.1f} deg/s wide; {n_st} of {int(between.sum())} grid points stable",
              between.any() and n_st == between.sum())
    if real_unst.size == 1 and abs(real_unst[0] - 0.5) > 0.05:
        alpha = disp("alpha", dict(s.attrs["fixed"])["alpha"])
        F.note(f"The TP-1538 data at x_cg = {s.attrs['spec']['x_cg']:g} cbar give {real_unst[0]:.2f} rad/s for the pitch "
               "divergence against the paper's 0.5: the paper's reduced data set (ref. 2) and aeset's full tables (with "
               f"the leading-edge flap on its steady schedule) differ in Cm near alpha {alpha:g} deg.")
    return F


def f14_pullup() -> Figure:
    s = load("f14-fig9")
    F = Figure("f14-fig9")
    hopf, sat = _event_values(s, "hopf"), _saturations(s)
    F.row("first Hopf point", "alpha = 14 deg", f"{hopf[0]:.1f} deg" if hopf else "none", bool(hopf) and abs(hopf[0] - 14) <= 1)
    F.row("second Hopf point", "alpha = 21 deg", f"{hopf[1]:.1f} deg" if len(hopf) > 1 else "none",
          len(hopf) > 1 and abs(hopf[1] - 21) <= 1)
    if len(hopf) >= 2:
        below, mid, above = _after(s, -np.inf, hopf[0]), _after(s, hopf[0], hopf[1]), _after(s, hopf[1])
        n_lo, n_hi = an.count_class(s, STABLE, below), an.count_class(s, STABLE, above)
        F.row("stable below the first Hopf", "stable at alpha < 14", f"{n_lo} of {int(below.sum())} points stable",
              n_lo == below.sum())
        n_osc = an.count_oscillatory_unstable(s, mid)
        F.row("between the Hopf points", "Dutch roll unstable (wing rock)", f"{n_osc} of {int(mid.sum())} oscillatory "
              "unstable", n_osc == mid.sum())
        top = deg(an.axis_extent_where(s, 0, above)[1])
        F.row("above the second Hopf", "stable at alpha > 21", f"{n_hi} of {int(above.sum())} points stable (up to "
              f"{top:.1f} deg)" if above.any() else "no attainable point", above.any() and n_hi == above.sum())
    F.row("line ends (saturation)", "-", ", ".join(f"{var} at {v:.1f} deg" for v, var in sat) or "none")
    nc = an.count_status(s, Status.NOT_CONVERGED)
    if nc:
        lo, hi = (deg(v) for v in an.axis_extent_where(s, 0, an.status_mask(s, Status.NOT_CONVERGED)))
        F.row("not converged points", "-", f"{nc} (alpha {lo:.1f} .. {hi:.1f} deg)")
    if len(hopf) > 1 and abs(hopf[1] - 21) > 1:
        x_cg = s.attrs["spec"]["x_cg"] or load_aircraft("f14").x_cg
        F.note(f"The second Hopf point is at {hopf[1]:.1f} deg, not 21: the data set is a SUBSTITUTE (AFWAL-TR-80-3141 "
               "tables via a flight-simulation transcription, not the Jahnke & Culick model the paper used; mass from "
               f"NASA TM-81833, cg at the {100 * x_cg:.0f} % MAC reference because the paper gives none)."
               + (f" The first Hopf agrees within {abs(hopf[0] - 14):.1f} deg." if abs(hopf[0] - 14) <= 1 else ""))
    return F


# -- the sections the comparison computes itself -----------------------------------------------

def extra_computations() -> dict:
    """Sections the comparison needs that are not bundled: the F-18 envelopes with other engine
    momentum, Fig. 3d with h_x = 0 and -h_x, and the two lines through Fig. 3d."""
    bundled = load_aircraft("f18-harv").h_x  # the bundled sections' engine momentum
    res = {"hx": {}, "h_x": bundled, "hx_sections": {}, "hx3d": {}}
    for h in (-bundled, 0.0, bundled):
        pair = []
        for name in ("f18-fig3a", "f18-fig3b"):
            s = load(name) if h == bundled else compute(dataclasses.replace(PRESETS[name].spec, h_x=h))
            pair.append((an.count_class(s, STABLE), an.count_attainable(s)))
            if name == "f18-fig3b":
                res["hx_sections"][h] = s
        res["hx"][h] = pair
    for h in (0.0, -bundled):
        res["hx3d"][h] = an.stable_by_sign(compute(dataclasses.replace(PRESETS["f18-fig3d"].spec, h_x=h)), 0)
    spec = PRESETS["f18-fig3d"].spec
    res["gamma_line"] = compute(dataclasses.replace(
        spec, axes=(AxisSpec("gamma", -30 * DEG, 40 * DEG, 281),), fixed=(("beta", 0.0), ("turn_rate", 0.0))))
    res["omega_line"] = compute(dataclasses.replace(
        spec, axes=(AxisSpec("turn_rate", -15 * DEG, 15 * DEG, 241),), fixed=(("beta", 0.0), ("gamma", 0.0))))
    return res


def all_findings() -> list[Figure]:
    """Every figure's rows, in the presets' order."""
    extra: dict = {}
    results = extra_computations()
    figs = (f18_envelope(results, extra) + [f18_helices(results)] + f18_reduced(extra) + [f18_roll_line()]
            + f16_reduced(extra) + [f16_roll_line()] + f14_reduced(extra) + [f14_pullup()])
    order = {n: i for i, n in enumerate(PRESETS)}
    return sorted(figs, key=lambda F: order[F.preset])
