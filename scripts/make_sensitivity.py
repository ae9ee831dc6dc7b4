"""Make docs/sensitivity.md: every checkable paper finding under each documented modelling choice.

    .venv/bin/python scripts/make_sensitivity.py [--cache DIR] [--only f18-harv,f16,f14]

For each aircraft, every alternative option of its choices.json (engine/choices.py: the choices its
SOURCE.md describes), the F-16's other documented cg, and each smooth table interpolation are
applied one at a time to all of the paper's cases of that aircraft; the findings of
docs/paper-comparison.md are evaluated on those sections by that document's own code, beside the
paper's statement and the default. A finding is robust when its verdict is the same under every
variant, and depends on a choice where one flips it. A second table takes the F-18 Fig. 5 Hopf
apart: reference point, vertical offset, the one-sided Jacobians on the alpha = 10 deg breakpoint,
and each interpolation. Every number is computed when this runs; sections are cached (--cache,
default build/sensitivity-cache), so a rerun takes seconds. A cold run takes several minutes.
The table is also written as data, docs/sensitivity.json, which make_paper_comparison.py reads for
its notes on the statements that do not hold.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
import time
from pathlib import Path

import numpy as np

from aeset.engine.aircraft import aircraft_folder
from aeset.engine.atmosphere import FlightCondition
from aeset.engine.cache import SectionCache
from aeset.engine.choices import normalise, read_choices
from aeset.engine.compute import resolve_aircraft
from aeset.engine.errors import AesetError
from aeset.engine.lines import compute_line
from aeset.engine.presets import PRESETS
from aeset.engine.section import Section
from aeset.engine.tables import INTERPOLATIONS
from aeset.engine.trim import TrimProblem, linearize

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "sensitivity.md"
DATA = ROOT / "docs" / "sensitivity.json"  # the same table as data: make_paper_comparison.py cites it
AIRCRAFT = ("f18-harv", "f16", "f14")
LABEL = {"f18-harv": "F-18 HARV (aircraft A)", "f16": "F-16 (aircraft B)", "f14": "F-14 substitute (aircraft C)"}
EXTRA_XCG = {"f16": (0.30, "x_cg = 0.30 cbar, the UMN simulation's default (the paper's is 0.35)")}


@dataclasses.dataclass(frozen=True)
class Variant:
    """One modelling change applied to one aircraft's sections (or, for an interpolation, to all)."""

    key: str
    description: str
    aircraft: tuple[str, ...]
    choices: tuple[tuple[str, str], ...] = ()
    interpolation: str = "linear"
    x_cg: float | None = None

    def apply(self, spec):
        if spec.aircraft not in self.aircraft:
            return spec
        out = dataclasses.replace(spec, interpolation=self.interpolation,
                                  choices=tuple(sorted((dict(spec.choices) | dict(self.choices)).items())))
        return out if self.x_cg is None else dataclasses.replace(out, x_cg=self.x_cg)


def variants(only) -> list[Variant]:
    out = [Variant("default", "as in SOURCE.md (the bundled sections)", ())]
    for ac in only:
        for name, ch in read_choices(aircraft_folder(ac)).items():
            for opt, body in ch["options"].items():
                if opt != ch["default"]:
                    out.append(Variant(f"{ac}: {name}={opt}", f"{ch['label']}: {body['description']}", (ac,),
                                       choices=((name, opt),)))
        if ac in EXTRA_XCG:
            x, why = EXTRA_XCG[ac]
            out.append(Variant(f"{ac}: x_cg={x:g}", why, (ac,), x_cg=x))
    for kind in INTERPOLATIONS:
        if kind != "linear":
            out.append(Variant(f"interpolation={kind}", INTERPOLATIONS[kind], tuple(only), interpolation=kind))
    return out


def _comparison():
    spec = importlib.util.spec_from_file_location("paper_findings", ROOT / "scripts" / "paper_findings.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def findings(cmp, variant: Variant, cache: SectionCache, log) -> list[tuple[str, str, str, str, bool]]:
    """(figure, finding, paper, aeset, agrees) of every checkable statement, with the variant applied."""
    bundled_load, real_compute, real_load_aircraft = cmp.load, cmp.compute, cmp.load_aircraft

    def load(name):
        spec = PRESETS[name].spec
        new = variant.apply(spec)
        if new == spec:
            return bundled_load(name)
        return _cached(cache, new, PRESETS[name].kind == "line", log)

    def compute(spec, **kw):
        return _cached(cache, variant.apply(spec), False, log)

    def load_aircraft_v(name, **kw):
        ac = real_load_aircraft(name, **kw)
        if name in variant.aircraft and variant.choices:
            ac = real_load_aircraft(name, choices=dict(variant.choices), **kw)
        return ac

    cmp.load, cmp.compute, cmp.load_aircraft = load, compute, load_aircraft_v
    try:
        figs = cmp.all_findings()
    finally:
        cmp.load, cmp.compute, cmp.load_aircraft = bundled_load, real_compute, real_load_aircraft
    return [(F.preset, what, paper, value, ok) for F in figs for what, paper, value, ok in F.rows]


def _by_key(rows) -> dict:
    return {(fig, what): (value, ok) for fig, what, paper, value, ok in rows}


def _cached(cache: SectionCache, spec, line: bool, log) -> Section:
    hit = cache.get(spec)
    if hit is not None:
        return hit
    t = time.perf_counter()
    sec = compute_line(spec) if line else cache.get_or_compute(spec)[0]
    if line:
        sec.save(cache.path_for(spec))
    log(f"    computed {spec.title or spec.aircraft} in {time.perf_counter() - t:.1f} s")
    return sec


# -- the F-18 Fig. 5 Hopf, taken apart ----------------------------------------------------------

def first_hopf(omega, A) -> float | None:
    """First Omega_V (deg/s) where the largest real part of a complex pair crosses zero upwards."""
    re = np.array([max((z.real for z in np.linalg.eigvals(a) if abs(z.imag) > 1e-6), default=-np.inf) for a in A])
    k = np.flatnonzero((re[:-1] < 0) & (re[1:] >= 0))
    if not k.size:
        return None
    i = k[0]
    return float(np.degrees(omega[i] + (omega[i + 1] - omega[i]) * -re[i] / (re[i + 1] - re[i])))


def hopf_table(cache: SectionCache, log) -> list[tuple[str, str, str, dict]]:
    base = PRESETS["f18-fig5"].spec
    menu = read_choices(aircraft_folder("f18-harv"))
    rows = []
    for ref in ("0.255", "0.25"):
        for z in ("harv-model", "none"):
            for kind in INTERPOLATIONS:
                spec = dataclasses.replace(base, interpolation=kind, choices=normalise(
                    menu, {"reference_point": ref, "vertical_offset": z}))
                sec = _cached(cache, spec, True, log)
                att = sec.attainable
                w = sec.axes[0].values[att]
                ac = resolve_aircraft(spec)
                p = TrimProblem(ac, FlightCondition.from_mach(spec.altitude, spec.mach, spec.atmosphere), spec.system,
                                spec.constraints)
                A, _, Ap, Am = linearize(p, sec["x"][att], sec["u"][att], sides=True)
                hopf = {"mean": first_hopf(w, A)}
                if kind == "linear":
                    hopf |= {"right": first_hopf(w, Ap), "left": first_hopf(w, Am)}
                    for lam in (0.25, 0.75):
                        hopf[f"w{lam}"] = first_hopf(w, lam * Ap + (1 - lam) * Am)
                rows.append((ref, z, kind, hopf))
    return rows


# -- markdown ------------------------------------------------------------------------------------

def _short(text: str, n: int = 46) -> str:
    text = text.replace("|", "\\|")
    return text if len(text) <= n else text[: n - 3] + "..."


def _fmt(v) -> str:
    return "none below 145" if v is None else f"{v:.1f}"


def markdown(vs: list[Variant], table: dict, hopf, refused: dict, elapsed: float) -> str:
    base = [r for r in table["default"] if r[4] is not None]  # the checkable findings
    other = {k: _by_key(rows) for k, rows in table.items()}
    out = ["# Sensitivity of the paper comparison to the modelling choices", "",
           "Generated by `scripts/make_sensitivity.py` (do not edit by hand). Each documented modelling choice",
           "(the aircraft's `choices.json`, named after its SOURCE.md) and each table interpolation is applied on",
           "its own to every paper case of its aircraft, and the checkable findings of `docs/paper-comparison.md`",
           "are evaluated on those sections by that document's code. The F-16 Fig. 6b/F-18 ratio and the F-14",
           "sideslip bound compare aircraft; there the other aircraft keep their defaults.", "",
           "## The variants", "", "| variant | what changes |", "|---|---|"]
    out += [f"| `{v.key}` | {_short(v.description, 200)} |" for v in vs[1:]]
    if refused:
        out += ["", "Refused by the aircraft loader, so not evaluated (the data are not a valid aircraft):", ""]
        out += [f"- `{k}`: {msg}" for k, msg in refused.items()]
    robust, depends = [], []
    for fig, what, paper, value, ok in base:
        flips = [v.key for v in vs[1:] if other[v.key].get((fig, what), (None, None))[1] != ok]
        (depends if flips else robust).append((fig, what, ok, flips))
    out += ["", "## What depends on a choice", "",
            f"Of the {len(base)} checkable findings, {len(robust)} have the same verdict under every variant "
            f"({sum(1 for r in robust if r[2])} hold, {sum(1 for r in robust if not r[2])} fail throughout), and "
            f"{len(depends)} change verdict under at least one:", ""]
    out += [f"- **{fig}, {what}** (default: {'holds' if ok else 'fails'}): flips under "
            + ", ".join(f"`{k}`" for k in flips) for fig, what, ok, flips in depends]
    out += ["", "Robust, failing under every variant: "
            + "; ".join(f"{fig} {what}" for fig, what, ok, _ in robust if not ok) + "."]
    for ac in AIRCRAFT:
        cols = [v for v in vs if v.key == "default" or ac in v.aircraft]
        if len(cols) == 1:
            continue
        out += ["", f"## {LABEL[ac]}", "", "Each cell: aeset's value, then whether the paper's statement holds "
                "(**no** in bold).", ""]
        out.append("| figure | finding | paper | " + " | ".join(f"`{v.key.split(': ')[-1]}`" for v in cols) + " |")
        out.append("|---" * (3 + len(cols)) + "|")
        for fig, what, paper, value, ok in base:
            if PRESETS[fig].spec.aircraft != ac:
                continue
            cells = []
            for v in cols:
                val, good = other[v.key].get((fig, what), ("(not found)", None))
                cells.append(f"{_short(val)} ({ {True: 'yes', False: '**no**', None: 'not checkable'}[good] })")
            out.append(f"| {PRESETS[fig].figure} | {_short(what, 60)} | {_short(paper, 40)} | " + " | ".join(cells) + " |")
    out += ["", "## The F-18 Fig. 5 Hopf (alpha = 10 deg, beta = 0): what moves it", "",
            "The paper gives 60 deg/s. alpha = 10 deg is a breakpoint of every F-18 table, so with linear tables the",
            "Jacobian is not defined there: aeset's A is the mean of the one-sided Jacobians (`mean`); `right` and",
            "`left` are the one-sided ones (alpha just above / just below 10 deg), `0.75 right` a weighted mean.",
            "The smooth interpolations have one Jacobian. Hopf in deg/s along the line (121 points, 0..145 deg/s).", "",
            "| reference point (cbar) | vertical offset | interpolation | mean | right | left | 0.25 right | 0.75 right |",
            "|---|---|---|---|---|---|---|---|"]
    for ref, z, kind, h in hopf:
        zt = "z_ref -0.449 ft" if z == "harv-model" else "none"
        if kind == "linear":
            out.append(f"| {ref} | {zt} | linear | {_fmt(h['mean'])} | {_fmt(h['right'])} | {_fmt(h['left'])} | "
                       f"{_fmt(h['w0.25'])} | {_fmt(h['w0.75'])} |")
        else:
            out.append(f"| {ref} | {zt} | {kind} | {_fmt(h['mean'])} | | | | |")
    out += ["", f"_Generated in {elapsed:.0f} s._", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=Path, default=ROOT / "build" / "sensitivity-cache")
    ap.add_argument("--only", default=",".join(AIRCRAFT), help="aircraft whose choices are varied")
    args = ap.parse_args(argv)
    only = tuple(a for a in args.only.split(",") if a)
    t0 = time.perf_counter()
    cache = SectionCache(args.cache)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    cmp = _comparison()
    vs = variants(only)
    table = {}
    refused = {}
    for k, v in enumerate(vs):
        log(f"[{k + 1}/{len(vs)}] {v.key} ({time.perf_counter() - t0:.0f} s)")
        try:
            table[v.key] = findings(cmp, v, cache, log)
        except AesetError as e:  # the loader refuses the variant's data: say so, do not guess
            refused[v.key] = str(e).splitlines()[0].replace(str(ROOT) + "/", "")
            log(f"    refused: {refused[v.key]}")
    vs = [v for v in vs if v.key not in refused]
    log("F-18 Fig. 5 Hopf table")
    hopf = hopf_table(cache, log)
    DOC.write_text(markdown(vs, table, hopf, refused, time.perf_counter() - t0))
    DATA.write_text(json.dumps({"variants": [v.key for v in vs], "findings": table, "hopf": hopf,
                                "refused": refused}, indent=1) + "\n")
    log(f"{DOC.relative_to(ROOT)} written in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
