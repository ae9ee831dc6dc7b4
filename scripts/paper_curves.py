"""The boundary-curve part of docs/paper-comparison.md: what the located curves and continued
branches show that the paper's marker maps do not.  Every number is computed here, from the
bundled sections (their stored curves; located here to the full tolerance where a file has none)
and from small sections this module computes whose grids hold the paper's lines.

    from paper_curves import curves_markdown   # scripts/ on the path
"""
from __future__ import annotations

import dataclasses

import numpy as np

from aeset.engine import analysis as an
from aeset.engine.aircraft import DATA_DIR
from aeset.engine.compute import AxisSpec, compute
from aeset.engine.boundaries import TOL
from aeset.engine.curves import MAX_STEPS, section_curves
from aeset.engine.lines import compute_line
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.units import DEG, display_unit

REDUCED_SECTIONS = [f"{a}-fig{n}{s}" for a, n in (("f18", 4), ("f16", 6), ("f14", 8)) for s in "abcd"]
KIND_NAMES = {"hopf": "Hopf", "real_crossing": "real crossing", "fold": "fold", "attainability": "attainability"}
# the paper's lines and the sections that hold them: (section, line, kind, coordinate on the line,
# window axes whose grid holds the line)
LINE_CASES = [
    ("f18-fig4b", "f18-fig5", "hopf", ("alpha", 10.0), (("alpha", 8, 12, 5), ("omega_v", 60, 100, 9))),
    ("f16-fig6b", "f16-fig7", "real_crossing", ("alpha", 10.0), (("alpha", 8, 12, 5), ("omega_v", 60, 100, 9))),
    ("f14-fig8b", "f14-fig9", "hopf", ("omega_v", 0.0), (("alpha", 12, 19, 8), ("omega_v", -4, 4, 5))),
]


def load(name: str) -> Section:
    return Section.load(DATA_DIR / "sections" / f"{name}.h5")


def curves_of(sec: Section):
    return sec.curves if sec.curves else section_curves(sec, max_steps=MAX_STEPS)


def _kind_table(rows) -> str:
    out = ["| figure | Hopf curves (vertices) | real-crossing curves (vertices) | fold points | "
           "Hopf + real vertices on a breakpoint | attainability vertices |", "|---|---|---|---|---|---|"]
    for fig, cs in rows:
        by = an.curve_summary(cs)
        h, r = by.get("hopf", (0, 0, 0)), by.get("real_crossing", (0, 0, 0))
        nv, nk = h[1] + r[1], h[2] + r[2]
        out.append(f"| {fig} | {h[0]} ({h[1]}) | {r[0]} ({r[1]}) | {by.get('fold', (0, 0, 0))[1]} | "
                   f"{nk} of {nv}{f' ({100 * nk / nv:.0f} %)' if nv else ''} | "
                   f"{by.get('attainability', (0, 0, 0))[1]} |")
    return "\n".join(out)


def _line_case(section, line, kind, coord, window):
    name, value = coord
    d = 0 if name == "alpha" else 1
    scale = DEG
    ln = compute_line(PRESETS[line].spec)
    events = [e for e in ln.events if e["type"] == kind]
    axes = tuple(AxisSpec(n, lo * DEG, hi * DEG, k) for n, lo, hi, k in window)
    win = compute(dataclasses.replace(PRESETS[section].spec, axes=axes), boundaries="full")
    other = win.axes[1 - d].values
    found = [p for p, _ in an.curve_vertices_on(win.curves, kind, d, value * scale, 1e-12)
             if np.min(np.abs(other - p)) > 1e-9]
    lo, hi = other[0], other[-1]
    ev_in = [e for e in events if lo < e["value"] < hi]
    # the bundled section near the line (its grid does not hold it)
    big = load(section)
    step = np.ptp(big.axes[d].values) / (big.axes[d].values.size - 1)
    near = an.curve_vertices_on(curves_of(big), kind, d, value * scale, 1e-3 * step)
    return {"line": ln, "events": events, "ev_in": ev_in, "found": found, "window": win, "near": near,
            "branch": ln.branch, "d": d, "grid": " x ".join(str(n) for n in big.shape)}


def curves_markdown() -> str:
    rows = [(PRESETS[n].figure, curves_of(load(n))) for n in REDUCED_SECTIONS]
    total = an.curve_summary([c for _, cs in rows for c in cs])
    h, r = total.get("hopf", (0, 0, 0)), total.get("real_crossing", (0, 0, 0))
    nv, nk, folds = h[1] + r[1], h[2] + r[2], total.get("fold", (0, 0, 0))[1]
    figs = ", ".join(sorted({PRESETS[n].figure.rstrip("abcd") for n in REDUCED_SECTIONS}))
    lines = ["## What the boundary curves show that the marker maps do not\n",
             "aeset locates on every 2-D section the curves where a complex pair crosses the imaginary axis "
             "(Hopf), where a real eigenvalue crosses zero (real crossing), where the continued sheet of "
             "equilibria ends (fold) and where a control or state reaches its limit (attainability), each "
             f"on the grid edges where it changes side, refined on the edge to {TOL:g} of the grid step "
             "(`aeset.engine.boundaries`). The paper's maps show only which class each grid point has. Over "
             f"its {len(rows)} reduced sections ({figs}), the curves found:\n", _kind_table(rows), "",
             f"- **Where the class changes is mostly a table breakpoint.** {nk} of the {nv} Hopf and "
             f"real-crossing vertices ({100 * nk / max(nv, 1):.0f} %) lie on a breakpoint of the linearly "
             "interpolated tables, where the eigenvalues jump rather than pass through zero: there the "
             "boundary is where the data's interpolation changes slope, not a smooth bifurcation, and a "
             "marker map cannot tell the two apart.",
             f"- **Folds.** {folds} fold points were found on these grids: edges where neighbouring grid "
             "points lie on different sheets of equilibria, so that at least two equilibria coexist between "
             "them (the flood reached them from different sides). A marker map shows one equilibrium per "
             "point and hides the other.", ""]
    lines.append("### The paper's lines on its sections\n")
    lines.append("| line | event | line's located value | section curve where its grid holds the line | "
                 "bundled section near the line (its grid) |")
    lines.append("|---|---|---|---|---|")
    notes = []
    for section, line, kind, coord, window in LINE_CASES:
        r = _line_case(section, line, kind, coord, window)
        unit = display_unit(PRESETS[section].spec.axes[1 - r["d"]].name)
        fig_l, fig_s = PRESETS[line].figure, PRESETS[section].figure
        vals = ", ".join(f"{e['value'] / DEG:.3f}" for e in r["ev_in"]) or "none"
        found = ", ".join(f"{v / DEG:.3f}" for v in r["found"]) or "none"
        near = r["near"]
        if near:
            ks = sum(k for _, k in near)
            nr = (f"{len(near)} vertices on it, {near[0][0] / DEG:.1f} .. {near[-1][0] / DEG:.1f} {unit}, "
                  f"{ks} on a breakpoint")
        else:
            nr = "no vertex on it"
        nr = f"{r['grid']}: {nr}"
        lines.append(f"| {fig_l} on {fig_s} | {KIND_NAMES[kind]} | {vals} {unit} | {found} {unit} | {nr} |")
        br = r["branch"]
        if br is not None:
            nb = {t: sum(e["type"] == t for e in br.events) for t in ("fold", "branch_point")}
            ax = r["line"].axes[0]
            unit_l = display_unit(ax.name)
            end = ("to the line's end" if br.value.max() >= ax.values[-1] - 1e-9 else
                   f"to where it leaves X x U by more than the trim's excursion band (the line's grid runs to "
                   f"{ax.values[-1] / DEG:.0f} {unit_l})")
            notes.append(f"- {fig_l}: continued both ways from its first point, the branch spans "
                         f"{ax.name} {br.value.min() / DEG:.1f} .. {br.value.max() / DEG:.1f} {unit_l} "
                         f"({br.value.size} points, {end}), with {nb['fold']} folds and {nb['branch_point']} "
                         "branch points: "
                         + ("it never turns back, so no second equilibrium of this branch coexists along the "
                            "line (branches not connected to it are not excluded)." if not nb["fold"]
                            else "the parameter turns back, and equilibria coexist between the folds."))
    lines.append("")
    lines.append("Where a section's grid holds the paper's line (the small sections of the third column, "
                 "computed here at the line's flight condition), the curve crosses it at the line's own "
                 "event, within both refinements' tolerances (tests/test_curves_sections.py checks this). "
                 "The bundled sections' grids do not hold the lines (alpha = 10 deg and Omega_V = 0 fall "
                 "between grid rows), and at alpha = 10 deg the curves of Figs. 4b and 6b run *along* the "
                 "line: alpha = 10 deg is a breakpoint of both data sets, so the class just either side of it "
                 "differs, and the line lying on it takes the mean of the two one-sided Jacobians. The paper's "
                 "line events there are a property of that convention.")
    lines.append("")
    lines += notes
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(curves_markdown())
