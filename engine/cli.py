"""The ``aeset`` command line.  Degrees and deg/s at this edge, SI and radians inside and in --json."""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from .choices import parse_choices, read_choices
from .cli_checks import check_args, one_line_warning
from .cliargs import CliError, add_condition_args, add_section_args, altitude, parse_set, run_command, spec_from_args
from .curves import boundary_summary, describe as describe_boundaries
from .units import display_value

EXAMPLES_TRIM = """examples:
  aeset trim --aircraft f16-sl --system full --altitude-ft 0 --atmosphere stevens-lewis --xcg 0.35 \\
      --set V_fps=502 --set gamma=0 --set turn_rate=0 --set beta=0 --json
  aeset trim --aircraft f16-sl --system reduced --altitude-m 5000 --mach 0.4 \\
      --set alpha=10 --set beta=0 --set omega_v=60
"""
EXAMPLES_COMPUTE = """examples:
  aeset compute --preset f16-fig6a -o fig6a.h5
  aeset compute --aircraft f16-sl --system reduced --altitude-m 5000 --mach 0.4 \\
      --axis alpha=-10:45:40 --axis beta=-20:20:40 --set omega_v=0 -o ab.h5
  aeset compute --aircraft f16-sl --system full --constraints V,turn_rate,gamma,beta --altitude-m 5000 \\
      --mach 0.4 --axis turn_rate=-15:15:31 --axis gamma=-20:20:21 --set beta=0 -o helices.h5
axes: NAME=START:STOP:COUNT in degrees / deg/s (or a unit suffix, e.g. radius_ft=, V_fps=);
      altitude in m and mach are flight-condition axes.
"""
EXAMPLES_STACK = """examples:
  aeset stack --aircraft f16-sl --system reduced --altitude-m 5000 --mach 0.4 \\
      --axis alpha=-10:45:40 --axis beta=-20:20:40 --axis omega_v=-150:150:20 -o stack.h5
"""
EXAMPLES_LINE = """examples:
  aeset line --preset f16-fig7 --json
  aeset line --aircraft f16-sl --system reduced --altitude-m 5000 --mach 0.4 \\
      --axis omega_v=0:150:101 --set alpha=10 --set beta=0 -o line.h5
  aeset line --aircraft f16-sl --system reduced --altitude-m 5000 --mach 0.4 \\
      --axis alpha=0:40:81 --set beta=0 --set omega_v=0
"""

def _aircraft(args):
    from .aircraft import load_aircraft

    if not args.aircraft:
        raise CliError("--aircraft is required (or --preset)")
    ac = load_aircraft(args.aircraft, extra_dirs=args.data, interpolation=args.interpolation or "linear",
                       choices=parse_choices(args.choice))
    if args.xcg is not None:
        ac = ac.with_x_cg(args.xcg)
    if args.no_rotor:
        ac = ac.with_rotor_momentum(0.0)
    return ac


def _complex_list(ev):
    return [[float(z.real), float(z.imag)] for z in ev]


def _nan_to_none(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def trim_from_args(args):
    """(aircraft, flight condition, TrimResult) of ``aeset trim``'s arguments (also ``aeset simulate``)."""
    from .atmosphere import FlightCondition
    from .trim import trim

    from .jsbsim.config import configure, split

    ac = _aircraft(args)
    if not args.system:
        raise CliError("--system is required (full or reduced)")
    values, config = split(parse_set(args.set))
    ac = configure(ac, config)
    alt = altitude(args)
    if args.system == "full":
        if "V" in values:
            fc = FlightCondition.from_speed(alt, values["V"], args.atmosphere)
        elif args.mach is not None:
            fc = FlightCondition.from_mach(alt, args.mach, args.atmosphere)
            values["V"] = fc.V
        else:
            raise CliError("the full system needs --set V=... or --mach")
    else:
        fc = FlightCondition.from_mach(alt, 0.4 if args.mach is None else args.mach, args.atmosphere)
    return ac, fc, trim(ac, fc, args.system, values)


def cmd_trim(args) -> int:
    from . import cli_point

    ac, fc, r = trim_from_args(args)
    out = {
        "status": r.status,
        "reason": r.reason,
        "limit": r.limit,
        "aircraft": ac.name, "interpolation": ac.interpolation, "choices": dict(ac.choices),
        "condition": fc.as_dict(),
        "state": {k: _nan_to_none(v) for k, v in r.state.items()},
        "controls": {k: _nan_to_none(v) for k, v in r.controls.items()},
        "control_units": dict(zip(r.controls, ac.units_of(r.controls))),   # "1": a normalised position
        "residual_norm": _nan_to_none(r.residual_norm),
        "iterations": r.iterations,
        "eigenvalues": _complex_list(r.eigenvalues) if r.attainable else [],
        "stability_class": r.stability_class,
        "nonsmooth": r.nonsmooth if r.attainable else None,
    }
    extra = cli_point.trim_extras(args, r)
    if args.json:
        print(json.dumps(out | extra))
        return 0
    model = "".join([f", {ac.interpolation} tables" if ac.interpolation != "linear" else ""]
                    + [f", {k}={v}" for k, v in ac.choices])
    print(f"{ac.label}{model} at {fc.altitude:.0f} m, M {fc.mach:.3f}, V {fc.V:.2f} m/s ({args.atmosphere})")
    print(f"status: {r.reason} after {r.iterations} iterations, residual {r.residual_norm:.2e}")
    for k, v in list(r.state.items()) + list(r.controls.items()):
        shown, unit = display_value(k, v, ac.units_of([k])[0])
        print(f"  {k:>9} = {shown:12.6f}{unit}")
    if r.attainable:
        print(f"stability: {r.stability_class}")
        if r.nonsmooth != "smooth":
            print(f"  note: the point lies on a table breakpoint ({r.nonsmooth}); A is the mean of the "
                  "one-sided Jacobians")
        cli_point.print_point(extra)
    return 0


class ProgressBar:
    """A one-line progress bar on stderr (only when stderr is a terminal, or forced)."""

    def __init__(self, label: str, enabled: bool):
        self.label, self.enabled, self.t0, self.last = label, enabled, time.perf_counter(), -1.0

    def __call__(self, fraction: float, message: str = ""):
        if not self.enabled or (fraction - self.last < 0.01 and fraction < 1.0):
            return
        self.last = fraction
        n = int(30 * fraction)
        sys.stderr.write(f"\r{self.label} [{'#' * n}{'.' * (30 - n)}] {100 * fraction:5.1f}% "
                         f"{time.perf_counter() - self.t0:6.1f}s {message:<16}")
        if fraction >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _compute_cmd(args, n_axes, label):
    from .cache import SectionCache

    spec = spec_from_args(args, n_axes)
    bar = ProgressBar(label, enabled=not args.quiet and (sys.stderr.isatty() or args.progress))
    if args.line:
        from .lines import compute_line

        sec = compute_line(spec, extra_dirs=args.data, progress=bar)
    elif args.no_cache:
        from .compute import compute

        sec = compute(spec, extra_dirs=args.data, progress=bar)
    else:
        cap = None if args.cache_max_mb is None else int(args.cache_max_mb * 2**20)
        sec, hit = SectionCache(args.cache, extra_dirs=args.data, max_bytes=cap).get_or_compute(spec, progress=bar)
        if hit and not args.quiet:
            sys.stderr.write(f"{label}: served from the cache\n")
    if args.output:
        sec.save(args.output)
    return sec


def _summary(sec) -> dict:
    return {
        "axes": [{"name": a.name, "units": a.units, "start": float(a.values[0]), "stop": float(a.values[-1]),
                  "count": int(a.values.size)} for a in sec.axes],
        "counts": sec.counts(),
        "attrs": sec.attrs,
        "alternates": sec.alternates,
        **boundary_summary(sec),
    }


def _print_summary(sec, path=None):
    c = sec.counts()
    if path:
        print(f"file: {path}")
    print(f"title: {sec.attrs.get('title') or '(untitled)'}")
    print(f"aircraft: {sec.attrs.get('aircraft_label')} [{sec.attrs.get('aircraft')}, fingerprint {sec.attrs.get('fingerprint')}]")
    if sec.attrs.get("aircraft_caveat"):
        print(f"  caveat: {sec.attrs['aircraft_caveat']}")
    cond = sec.attrs.get("condition", {})
    print(f"system: {sec.attrs.get('system')}  constraints: {', '.join(sec.attrs.get('constraints', []))}")
    print(f"condition: altitude {cond.get('altitude')} m, Mach {cond.get('mach')}, {cond.get('atmosphere')}")
    fixed = sec.attrs.get("fixed", {})
    if fixed:
        print("fixed: " + ", ".join(f"{k} = {display_value(k, v)[0]:g}{display_value(k, v)[1]}" for k, v in fixed.items()))
    for a in sec.axes:
        lo, unit = display_value(a.name, a.values[0])
        hi, _ = display_value(a.name, a.values[-1])
        print(f"axis {a.name}: {lo:g} .. {hi:g}{unit}, {a.values.size} points")
    print(f"points: {c['points']}")
    print("by status: " + ", ".join(f"{k} {v}" for k, v in c["by_status"].items() if v))
    print("by class:  " + ", ".join(f"{k} {v}" for k, v in c["by_class"].items() if v))
    if c["on_table_kink"]:
        print(f"on a table breakpoint: {c['on_table_kink']} attainable points (A is the mean of the one-sided "
              f"Jacobians there), {c['class_differs_across_kink']} of them with a different class on either side")
    if c["alternates"]:
        print(f"other equilibria found at {c['alternates']} grid points (stored as alternates)")
    print("\n".join(describe_boundaries(sec)) or "curves: none stored")
    print(f"engine {sec.attrs.get('engine_version')}, created {sec.attrs.get('created')}, "
          f"{sec.attrs.get('compute_seconds')} s")


def cmd_compute(args) -> int:
    args.line = False
    sec = _compute_cmd(args, (2,), "section")
    _print_summary(sec, args.output)
    return 0


def cmd_stack(args) -> int:
    args.line = False
    sec = _compute_cmd(args, (3,), "stack")
    _print_summary(sec, args.output)
    return 0


def cmd_line(args) -> int:
    from .status import Status

    args.line = True
    sec = _compute_cmd(args, (1,), "line")
    if args.json:
        out = {
            "parameter": sec.axes[0].name, "units": sec.axes[0].units,
            "values": sec.axes[0].values.tolist(),
            "status": [Status(int(s)).key for s in sec["status"]],
            "controls": {c: [_nan_to_none(float(v)) for v in sec["u"][:, j]] for j, c in enumerate(sec.controls)},
            "state": {s: [_nan_to_none(float(v)) for v in sec["x"][:, j]] for j, s in enumerate(sec.states)},
            "eigenvalues": [(_complex_list(ev) if np.all(np.isfinite(ev)) else None) for ev in sec["eigenvalues"]],
            "stability_class": [int(c) for c in sec["stability"]],
            "events": sec.events,
            "attrs": sec.attrs,
        }
        print(json.dumps(out))
        return 0
    _print_summary(sec, args.output)
    for e in sec.events:
        extra = f" ({e['variable']} {e['side']})" if e.get("variable") else ""
        print(f"event: {e['label']}{extra}")
    return 0


def cmd_info(args) -> int:
    from .atlas import is_atlas_file
    from .atlas_cli import refuse_damaged_seal
    from .section import Section

    if is_atlas_file(args.file):
        from .atlas_cli import cmd_info as atlas_info

        return atlas_info(args)
    refuse_damaged_seal(args.file)
    sec = Section.load(args.file)
    if args.json:
        print(json.dumps(_summary(sec) | {"events": sec.events}))
    else:
        _print_summary(sec, args.file)
        for e in sec.events:
            print(f"event: {e['label']}")
    return 0


def cmd_presets(args) -> int:
    from .presets import ATLAS_PRESETS, PRESETS

    for p in list(PRESETS.values()) + list(ATLAS_PRESETS.values()):
        print(f"{p.name:<12} {p.kind:<8} {p.description}")
    return 0


def cmd_aircraft(args) -> int:
    from .aircraft import available_aircraft, load_aircraft

    for name in available_aircraft(args.data):
        ac = load_aircraft(name, extra_dirs=args.data)
        print(f"{name:<10} {ac.label}  [{ac.caveat}]")
        for cname, ch in read_choices(ac.path).items():
            opts = ", ".join(f"{o}{' (default)' if o == ch['default'] else ''}" for o in ch["options"])
            print(f"{'':<10} --choice {cname}=  {ch.get('label', '')}: {opts}")
    from .cache import default_cache_dir
    from .jsbsim.listing import support_status

    # the support status comes from the cache's listing, where it still matches the model files and
    # this aeset (engine/jsbsim/listing.py); only a model new or changed since is built to learn it
    rows = support_status(None if args.no_cache else (args.cache or default_cache_dir()))
    print(f"\nJSBSim models (--aircraft jsbsim:NAME, or jsbsim:PATH.xml for your own), "
          f"{sum(ok for _, ok, _ in rows)} of {len(rows)} supported:")
    for name, ok, text in rows:
        print(f"  jsbsim:{name:<16} {'supported    ' if ok else 'not supported'} {text}")
    return 0


def cmd_shot(args) -> int:
    """``aeset shot ARGS`` runs ``aeset-shot ARGS``, the explorer's own console script, as its own
    program (exec, so its output and exit code are this command's): the engine's process never
    imports the app."""
    import os
    import shutil

    here = Path(sys.executable).parent / "aeset-shot"
    exe = str(here) if here.is_file() else shutil.which("aeset-shot")
    if exe is None:
        raise CliError("aeset shot needs the aeset-shot command (pip install aeset installs it); not found")
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(exe, [exe, *args.argv])


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="aeset", description="Attainable equilibrium sets of aircraft.")
    sub = ap.add_subparsers(dest="command", required=True)
    fmt = argparse.RawDescriptionHelpFormatter

    p = sub.add_parser("trim", help="one constrained trim", epilog=EXAMPLES_TRIM, formatter_class=fmt)
    add_condition_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI, radians)")
    from .cli_point import add_point_parsers, add_trim_options

    add_trim_options(p)
    p.set_defaults(func=cmd_trim)
    add_point_parsers(sub, add_condition_args)

    for name, fn, ex, help_ in (("compute", cmd_compute, EXAMPLES_COMPUTE, "a 2-D section"),
                                ("stack", cmd_stack, EXAMPLES_STACK, "a 3-D stack of sections"),
                                ("line", cmd_line, EXAMPLES_LINE, "a line with located events")):
        p = sub.add_parser(name, help=help_, epilog=ex, formatter_class=fmt)
        add_section_args(p)
        p.add_argument("-o", "--output", type=Path, help="write the result to this HDF5 file")
        p.add_argument("--cache", type=Path, help="cache folder (default $AESET_CACHE or ~/.cache/aeset)")
        p.add_argument("--no-cache", action="store_true")
        p.add_argument("--cache-max-mb", type=float, metavar="MB",
                       help="cache size cap; least recently used sections are removed beyond it (default 1024)")
        p.add_argument("--quiet", action="store_true")
        p.add_argument("--progress", action="store_true", help="show the progress bar even when not a terminal")
        if name == "line":
            p.add_argument("--json", action="store_true", help="print one JSON object (SI, radians)")
        p.set_defaults(func=fn)

    from .atlas_cli import add_parser as add_atlas_parser

    add_atlas_parser(sub)
    p = sub.add_parser("info", help="describe a section or atlas file")
    p.add_argument("file", type=Path)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("presets", help="list the paper's presets")
    p.set_defaults(func=cmd_presets)
    p = sub.add_parser("aircraft", help="list the aircraft")
    p.add_argument("--data", action="append", type=Path, default=[])
    p.add_argument("--cache", type=Path, help="cache folder holding the JSBSim models' support listing "
                   "(default $AESET_CACHE or ~/.cache/aeset)")
    p.add_argument("--no-cache", action="store_true", help="build every JSBSim model to list its support")
    p.set_defaults(func=cmd_aircraft)
    # every argument after `shot` goes to the aeset-shot command (its -h too)
    p = sub.add_parser("shot", help="render a view of the explorer to PNG (runs aeset-shot)", add_help=False,
                       prefix_chars="\0")
    p.add_argument("argv", nargs="*")
    p.set_defaults(func=cmd_shot)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def checked(args) -> int:
        with warnings.catch_warnings():
            warnings.showwarning = one_line_warning
            check_args(args)
            return args.func(args)

    return run_command("aeset", checked, args)


if __name__ == "__main__":
    sys.exit(main())
