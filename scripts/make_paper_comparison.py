"""Write docs/paper-comparison.md and docs/figures/ from the bundled sections.

A report writer: the findings are read by scripts/paper_findings.py with the engine's analysis
API (``aeset.engine.analysis``), the pictures are the explorer's own figures (scripts/paper_figures.py,
``aeset.app.figures`` and its style table), the curves part is scripts/paper_curves.py.  Every
number in the document is computed when this runs; only the paper's own statements are quoted
(its Sec. IV).

    .venv/bin/python scripts/make_paper_comparison.py [--no-png]

Pictures need kaleido and a chromium (apt-get install chromium; BROWSER_PATH=/usr/bin/chromium).
"""
from __future__ import annotations

import argparse
import html
import json
import os
import re
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from aeset.engine.aircraft import load_aircraft
from aeset.engine.presets import PRESETS
from aeset.engine.units import DEG
from paper_curves import curves_markdown  # noqa: E402  (scripts/ is on the path when run as a script)
from paper_figures import figure_jobs, line_images, marker_legend
from paper_findings import Figure, aileron_limits, all_findings, load, num, thrust_text

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
DOC = ROOT / "docs" / "paper-comparison.md"
SENSITIVITY = ROOT / "docs" / "sensitivity.json"
VERDICT = {True: "yes", False: "**no**", None: ""}


# -- what the presets are ----------------------------------------------------------------------

def conditions() -> str:
    """The flight conditions of the presets, most common first."""
    c = Counter(f"M {p.spec.mach:g}, H {p.spec.altitude / 1000:g} km" for p in PRESETS.values()
                if not {a.name for a in p.spec.axes} & {"mach", "altitude"})
    return " or ".join(k for k, _ in c.most_common())


def grids() -> str:
    c = Counter(" x ".join(str(a.count) for a in p.spec.axes) for p in PRESETS.values() if len(p.spec.axes) == 2)
    return ", ".join(k for k, _ in c.most_common())


def lines() -> str:
    c = Counter(str(p.spec.axes[0].count) for p in PRESETS.values() if len(p.spec.axes) == 1)
    return ", ".join(k for k, _ in c.most_common())


def cuts_on_breakpoints() -> str:
    """Which presets fix alpha at a breakpoint of their aircraft's alpha tables."""
    hits = []
    for p in PRESETS.values():
        alpha = dict(p.spec.fixed).get("alpha")
        if alpha is None:
            continue
        doc = json.loads((load_aircraft(p.spec.aircraft).path / "aircraft.json").read_text())
        bps = [v for k, v in doc["breakpoints"].items() if k.startswith("alpha")]
        if any(np.any(np.isclose(np.asarray(b), alpha / DEG, atol=1e-9)) for b in bps):
            hits.append(f"{p.figure or p.name} at alpha = {alpha / DEG:g} deg")
    return ", ".join(hits) or "none at a fixed alpha"


def kink_table() -> str:
    rows = ["| figure | attainable points | on a breakpoint | class differs on the two sides |", "|---|---|---|---|"]
    for name, p in PRESETS.items():
        c = load(name).counts()
        rows.append(f"| {p.figure or name} | {c['by_status']['attainable']} | {c['on_table_kink']} | "
                    f"{c['class_differs_across_kink']} |")
    return "\n".join(rows)


# -- the sensitivity of a statement that does not hold -----------------------------------------

def sensitivity_evidence(preset: str, what: str) -> str | None:
    """What docs/sensitivity.md (scripts/make_sensitivity.py) finds for a statement that does not
    hold: under which documented choices of its aircraft, or interpolations, or choices of another
    aircraft that move it, it would hold, and aeset's value under them."""
    if not SENSITIVITY.is_file():
        return None
    data = json.loads(SENSITIVITY.read_text())
    rows = {k: {(f, w): (v, ok) for f, w, _p, v, ok in data["findings"][k]} for k in data["variants"]}
    if (preset, what) not in rows["default"]:
        return None
    ac = PRESETS[preset].spec.aircraft
    base = rows["default"][(preset, what)][0]
    found = [(k, *rows[k][(preset, what)]) for k in data["variants"][1:] if (preset, what) in rows[k]
             and (k.startswith(f"{ac}:") or k.startswith("interpolation=") or rows[k][(preset, what)][0] != base)]
    if not found:
        return None
    holds = [f"`{k}` ({v})" for k, v, ok in found if ok]
    single = [re.fullmatch(r"([-+]?\d+(?:\.\d+)?) (\S+)", v) for _, v, _ in found]
    nums = [float(m.group(1)) for m in single if m]
    if nums:  # one number with its unit: its range, and how many variants have none
        spread = f"; aeset's value under them {min(nums):g} .. {max(nums):g} {next(m for m in single if m).group(2)}"
        spread += f" ({len(found) - len(nums)} with none)" if len(nums) < len(found) else ""
    else:  # a composite value: the variants that change it
        moved = [f"`{k}`: {v}" for k, v, _ in found if v != base][:4]
        spread = f"; it changes under {'; '.join(moved)}" if moved else "; aeset's value is the same under all"
    verdict = f"it holds under {', '.join(holds)}" if holds else "it holds under none"
    return (f"Sensitivity of '{what}': of the {len(found)} modelling choices and interpolations of "
            f"[docs/sensitivity.md](sensitivity.md) that bear on it, {verdict}{spread}.")


# -- markdown ----------------------------------------------------------------------------------

def html_table(F: Figure) -> str:
    out = ['<table>', '<tr><th>finding</th><th>paper</th><th>aeset</th><th>agrees</th></tr>']
    for what, paper, aeset, ok in F.rows:
        v = {True: "yes", False: "<b>no</b>", None: ""}[ok]
        out.append(f"<tr><td>{html.escape(what)}</td><td>{html.escape(paper)}</td><td>{html.escape(aeset)}</td>"
                   f"<td>{v}</td></tr>")
    out.append("</table>")
    return "\n".join(out)


def _cell(text: str) -> str:
    """Text for a markdown table cell: no raw angle brackets, and bars escaped."""
    return text.replace("<", "&lt;").replace(">", "&gt;").replace("|", "\\|")


def summary_table(figs: list[Figure]) -> str:
    out = ["| figure | finding | paper | aeset | agrees |", "|---|---|---|---|---|"]
    for F in figs:
        for what, paper, aeset, ok in F.rows:
            if ok is None:
                continue
            cell = aeset if len(aeset) < 140 else aeset[:137] + "..."
            out.append(f"| [{F.heading.split(':')[0]}](#{anchor(F.heading)}) | {_cell(what)} | {_cell(paper)} | "
                       f"{_cell(cell)} | {VERDICT[ok]} |")
    n_yes = sum(1 for F in figs for r in F.rows if r[3] is True)
    n_no = sum(1 for F in figs for r in F.rows if r[3] is False)
    return f"{n_yes} of the paper's checkable statements hold in aeset, {n_no} do not.\n\n" + "\n".join(out)


def anchor(heading: str) -> str:
    a = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return a.replace(" ", "-")


def images(preset: str) -> str:
    width = 440 if PRESETS[preset].kind != "line" else 400
    return "<br>".join(f'<img src="figures/{f}" width="{width}" alt="{f[:-4]}">' for f in line_images(preset))


def markdown(figs: list[Figure], elapsed: float) -> str:
    f18, f16, f14 = (load(n).attrs for n in ("f18-fig4a", "f16-fig6a", "f14-fig8a"))
    line_figs = ", ".join(PRESETS[F.preset].figure for F in figs if PRESETS[F.preset].kind == "line")
    head = f"""# aeset against the paper: Goman, Khramtsovsky & Kolesnikov (JGCD 31(2), 2008), Sec. IV

Generated by `scripts/make_paper_comparison.py` from the bundled sections in `data/sections/` (and a few
sections the script computes itself, marked "computed here"). Do not edit by hand: run
`.venv/bin/python scripts/make_paper_comparison.py` from the repository root.

Every case is at {conditions()} (ISA) unless said, grids {grids()}, lines {lines()} points, as in the
presets (`aeset.engine.presets`). The paper's column quotes its text; the figures in the paper are not
digitised, so only what the text states numerically is compared. The pictures are the explorer's own
figures, in its colours and markers (`aeset.app.style`), which follow the paper's Fig. 2: {marker_legend()};
grey dots are unattainable points and faint squares the boundary points, coloured by the variable that
stopped the trim; the lines drawn over the markers are the located boundary curves. A line ({line_figs})
is shown as the explorer's trim-controls figure and its eigenvalue locus.

## The data sets (why numbers may differ)
- **Aircraft A, F-18 HARV** (`f18-harv`): {html.escape(str(f18.get('aircraft_label', '')))}. Identity with the
  paper's NASA Dryden model is probable, not proven; thrust is a guessed model ({thrust_text('f18-harv')});
  aileron limit {aileron_limits('f18-harv')[0]} chosen; engine momentum h_x = {num(f18.get('h_x', 0))} kg m^2/s (the
  paper's h_p sign as read by aeset). See `data/aircraft/f18-harv/SOURCE.md`.
- **Aircraft B, F-16** (`f16`): {html.escape(str(f16.get('aircraft_label', '')))}: the full NASA TP-1538 tables;
  the paper used a reduced data set derived from them (its ref. 2). x_cg = {f16.get('x_cg'):g} cbar as in the paper.
- **Aircraft C, F-14** (`f14`): {html.escape(str(f14.get('aircraft_caveat', '')))}.
- Model form: the reduced fifth-order system for Figs. 4-9 (V constant, gravity neglected), the full
  eighth-order system for Fig. 3, as in the paper.

## Points on a table breakpoint
The coefficient tables are interpolated linearly (as the data are given), so the equations have a kink
at every breakpoint, and several of the paper's cuts lie exactly on one ({cuts_on_breakpoints()},
beta = 0 wherever aileron or rudder is deflected). There the Jacobian is not defined: aeset
stores the mean of the two one-sided Jacobians and flags the point (`nonsmooth` in the section file).
Where the two one-sided Jacobians give different stability classes, the marker shown is a choice, not
a fact of the data; the paper does not say which convention it used. Counts per figure:

{kink_table()}

"""
    body = ["## Summary: the paper's checkable statements\n", summary_table(figs), ""]
    for F in figs:
        body.append(f"## {F.heading}\n")
        body.append(f'<table><tr><td width="46%" valign="top">{images(F.preset)}</td>'
                    f'<td valign="top">\n\n{html_table(F)}\n\n</td></tr></table>\n')
        body += [f"- {n}" for n in F.notes] + [""]
    body.append(curves_markdown())  # scripts/paper_curves.py: the boundary curves and line branches
    return head + "\n".join(body) + f"\n\n_Generated in {elapsed:.0f} s._\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-png", action="store_true", help="write the markdown only")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    figs = all_findings()
    print(f"findings read in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    for F in figs:  # each statement that does not hold: what the modelling choices do to it
        for what, _paper, _value, ok in F.rows:
            evidence = sensitivity_evidence(F.preset, what) if ok is False else None
            if evidence:
                F.note(evidence)
    if not args.no_png:
        FIGURES.mkdir(parents=True, exist_ok=True)
        jobs = figure_jobs(load, FIGURES, [F.preset for F in figs])  # the pictures the document shows
        os.environ.setdefault("BROWSER_PATH", "/usr/bin/chromium")
        import kaleido

        kaleido.write_fig_from_object_sync(jobs)
        print(f"{len(jobs)} figures written to {FIGURES}", file=sys.stderr)
    DOC.write_text(markdown(figs, time.perf_counter() - t0))
    print(f"{DOC} written in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
