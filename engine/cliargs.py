"""Command-line arguments shared by every aeset command that names a section.

``aeset compute|stack|line|trim`` (engine/cli.py) and ``aeset-shot`` (the explorer's screenshot
command) take the same flight-condition and section options; this public module defines them
once: the options (``add_condition_args``, ``add_section_args``), the parsing of ``--set`` and
``--axis`` values with their units (degrees and deg/s unless a suffix says otherwise), the
``SectionSpec`` they describe (``spec_from_args``), and ``run_command``, which turns an error into
one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .choices import parse_choices
from .errors import AesetError
from .tables import INTERPOLATIONS
from .units import DEG, FT, KNOT

# unit suffixes accepted on --set and --axis names: factor to SI
SUFFIXES = {"deg": DEG, "rad": 1.0, "dps": DEG, "rps": 1.0, "fps": FT, "mps": 1.0, "ft": FT, "m": 1.0,
            "kt": KNOT, "km": 1000.0}
ANGLES = {"alpha", "beta", "gamma", "phi", "flaps"}   # flaps: a JSBSim configuration parameter
RATES = {"turn_rate", "omega_v"}
NAMES = ANGLES | RATES | {"V", "radius", "n_z", "n_y", "altitude", "mach", "flaps_norm", "speedbrake", "spoilers", "gear"}
DEFAULT_ALTITUDE_M = 5000.0
DEFAULT_MACH = 0.4


class CliError(AesetError):
    """Bad command-line input: one line on stderr, exit 2."""


def parse_name(raw: str) -> tuple[str, float]:
    """'V_fps' -> ('V', ft); 'alpha' -> ('alpha', deg).  Unknown names pass through unchanged."""
    if raw in NAMES:
        name, factor = raw, None
    elif "_" in raw and raw.rsplit("_", 1)[0] in NAMES and raw.rsplit("_", 1)[1] in SUFFIXES:
        name, suf = raw.rsplit("_", 1)
        factor = SUFFIXES[suf]
    else:
        return raw, 1.0
    if factor is None:
        factor = DEG if name in ANGLES or name in RATES else 1.0
    return name, factor


def parse_number(text: str, what: str) -> float:
    """A finite number from the command line; ``what`` names the option in the error."""
    try:
        v = float(text)
    except ValueError:
        raise CliError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise CliError(f"{what}: value must be finite")
    return v


def parse_set(items: list[str]) -> dict[str, float]:
    """``--set NAME=VALUE`` items to {name: SI value}."""
    out = {}
    for it in items or []:
        if "=" not in it:
            raise CliError(f"--set expects NAME=VALUE, got {it!r}")
        raw, val = it.split("=", 1)
        name, factor = parse_name(raw.strip())
        v = parse_number(val, f"--set {raw}")
        if name in out:
            raise CliError(f"--set {name} given twice")
        out[name] = v * factor
    return out


def parse_axis(text: str):
    """``NAME=START:STOP:COUNT`` to an AxisSpec (SI)."""
    from .compute import AxisSpec

    if "=" not in text:
        raise CliError(f"--axis expects NAME=START:STOP:COUNT, got {text!r}")
    raw, rng = text.split("=", 1)
    name, factor = parse_name(raw.strip())
    parts = rng.split(":")
    if len(parts) != 3:
        raise CliError(f"--axis {raw}: expected START:STOP:COUNT, got {rng!r}")
    try:
        start, stop = float(parts[0]) * factor, float(parts[1]) * factor
        count = int(parts[2])
    except ValueError:
        raise CliError(f"--axis {raw}: START and STOP must be numbers and COUNT an integer, got {rng!r}") from None
    return AxisSpec(name, start, stop, count)


def add_condition_args(p: argparse.ArgumentParser) -> None:
    """Aircraft, system, flight condition and ``--set`` options."""
    g = p.add_argument_group("flight condition")
    alt = g.add_mutually_exclusive_group()
    alt.add_argument("--altitude-m", type=float, help=f"altitude, m (default {DEFAULT_ALTITUDE_M:g})")
    alt.add_argument("--altitude-ft", type=float, help="altitude, ft")
    g.add_argument("--mach", type=float,
                   help=f"Mach number (default {DEFAULT_MACH:g}; for the full system unless V is set)")
    g.add_argument("--atmosphere", default="isa", choices=["isa", "stevens-lewis", "jsbsim"])
    p.add_argument("--aircraft", help="aircraft name (see `aeset aircraft`) or folder")
    p.add_argument("--data", action="append", type=Path, default=[], help="extra folder of aircraft")
    p.add_argument("--system", choices=["full", "reduced"], help="full 8th-order helical or reduced 5th-order roll")
    p.add_argument("--xcg", type=float, help="centre of gravity, fraction of cbar (default: the aircraft's)")
    p.add_argument("--no-rotor", action="store_true", help="set the engine rotor momentum to zero")
    p.add_argument("--interpolation", choices=list(INTERPOLATIONS), help="how the tables are read: "
                   + "; ".join(f"{k}: {v}" for k, v in INTERPOLATIONS.items()) + " (default linear)")
    p.add_argument("--choice", action="append", default=[], metavar="NAME=OPTION",
                   help="a modelling choice of the aircraft (its choices.json; `aeset aircraft` lists them)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="maneuver parameter (degrees, deg/s, m/s, m unless suffixed: V_fps, radius_ft, turn_rate_rps), "
                        "or a JSBSim aircraft's configuration: flaps (deg), flaps_norm, speedbrake, spoilers, gear (0..1)")


def add_section_args(p: argparse.ArgumentParser, *, axis_help: str | None = None) -> None:
    """``--preset``, ``--constraints``, ``--axis``, ``--max-iterations`` (with the condition options)."""
    add_condition_args(p)
    p.add_argument("--preset", help="a paper preset (see `aeset presets`)")
    p.add_argument("--constraints", help="constraint set, comma separated (default: the paper's first)")
    p.add_argument("--axis", action="append", default=[], metavar="NAME=START:STOP:COUNT", help=axis_help)
    p.add_argument("--max-iterations", type=int, help="Newton iterations per attempt (default: the solver's)")


def altitude(args) -> float:
    """Altitude in m from ``--altitude-ft`` / ``--altitude-m``."""
    if args.altitude_ft is not None:
        return args.altitude_ft * FT
    return DEFAULT_ALTITUDE_M if args.altitude_m is None else args.altitude_m


def spec_from_args(args, n_axes: tuple[int, ...]):
    """The SectionSpec the options describe: a preset's, or a custom one with len(axes) in n_axes."""
    from dataclasses import replace

    from .compute import SectionSpec
    from .constraints import PAPER_SETS
    from .presets import get_preset
    from .trim import TrimOptions

    if args.preset:
        spec = get_preset(args.preset).spec
        if len(spec.axes) not in n_axes:
            raise CliError(f"preset {args.preset} has {len(spec.axes)} axes; this command needs {n_axes}")
        if args.interpolation:
            spec = replace(spec, interpolation=args.interpolation)
        if args.choice:
            spec = replace(spec, choices=tuple(sorted(parse_choices(args.choice).items())))
        return spec
    if not args.aircraft or not args.system:
        raise CliError("give --preset NAME, or --aircraft, --system and --axis")
    axes = tuple(parse_axis(a) for a in args.axis)
    if len(axes) not in n_axes:
        raise CliError(f"this command needs {' or '.join(map(str, n_axes))} --axis options, got {len(axes)}")
    fixed = parse_set(args.set)
    if args.constraints:
        cons = tuple(c.strip() for c in args.constraints.split(","))
    else:
        cons = PAPER_SETS[args.system][0] if args.system == "reduced" else ("V", "turn_rate", "gamma", "beta")
    mach = DEFAULT_MACH if args.mach is None else args.mach
    opts = TrimOptions()
    if args.max_iterations is not None:
        opts = replace(opts, max_iterations=args.max_iterations)
    return SectionSpec(aircraft=args.aircraft, system=args.system, constraints=cons, axes=axes,
                       fixed=tuple(sorted(fixed.items())), altitude=altitude(args), mach=mach,
                       atmosphere=args.atmosphere, x_cg=args.xcg, h_x=0.0 if args.no_rotor else None, options=opts,
                       interpolation=args.interpolation or "linear",
                       choices=tuple(sorted(parse_choices(args.choice).items())))


def run_command(prog: str, fn, *args) -> int:
    """``fn(*args)``'s exit code; an AesetError or OSError is one line on stderr and exit 2."""
    try:
        return fn(*args)
    except AesetError as e:
        text = str(e).strip()
        print(f"{prog}: error: {text.splitlines()[0] if text else type(e).__name__}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
