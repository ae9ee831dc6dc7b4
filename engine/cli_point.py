"""``aeset trim`` extras (modes, flight figures, handling qualities, ``--linear-out``) and
``aeset simulate``.  Degrees and deg/s at this edge, SI and radians inside and in files."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from .cliargs import CliError, parse_number
from .units import DEG, FT, display_value

EXAMPLES_SIMULATE = """examples:
  aeset simulate --aircraft f16-sl --system full --altitude-m 5000 --mach 0.4 \\
      --set gamma=0 --set turn_rate=0 --set beta=0 --perturb alpha=1 --perturb p=10 --duration 30 -o run.csv
  aeset simulate --aircraft f14 --system reduced --altitude-m 5000 --mach 0.4 \\
      --set alpha=15.7 --set beta=0 --set omega_v=0 --mode dutch-roll --amplitude 1 --duration 120 -o rock.h5
  aeset simulate --aircraft f18-harv --system full --mach 0.4 --set gamma=0 --set turn_rate=0 --set beta=0 \\
      --doublet elevator=2:1:0.5 --duration 20 --json
perturbations: --perturb STATE=VALUE (deg, deg/s, m/s unless suffixed: alpha_rad, p_rps, V_fps);
  --mode KEY --amplitude A (short-period, phugoid, dutch-roll, roll, spiral; A in the display unit of the
  mode's dominant state); --step/--pulse/--doublet CONTROL=AMPLITUDE[:START[:WIDTH]] (deg; throttle 0..1).
"""

_STATE_UNITS = {"alpha": DEG, "beta": DEG, "theta": DEG, "phi": DEG, "p": DEG, "q": DEG, "r": DEG, "V": 1.0}
_SUFFIX = {"deg": DEG, "rad": 1.0, "dps": DEG, "rps": 1.0, "fps": FT, "mps": 1.0, "kt": 1852.0 / 3600.0}


# -- aeset trim --------------------------------------------------------------------------------

def add_trim_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("the point in depth")
    g.add_argument("--linear-out", type=Path, metavar="FILE",
                   help="write the linear model A, B, C, D (.mat, .npz or .json; SI, radians)")
    g.add_argument("--outputs", help="outputs of the linear model, comma separated (default: the states)")
    g.add_argument("--jsbsim-ic", type=Path, metavar="FILE.xml",
                   help="jsbsim: aircraft, full system: write JSBSim initial conditions and FILE_run.py to run them")
    g.add_argument("--hq-category", default="A", choices=["A", "B"],
                   help="MIL-F-8785C flight-phase category for the handling-qualities levels (default A)")


def trim_extras(args, r) -> dict:
    """Modes, flight figures and handling-qualities levels for the JSON (empty when unattainable);
    writes the linear model when asked."""
    from .point import result_report

    outputs = tuple(s.strip() for s in args.outputs.split(",")) if args.outputs else None
    if args.linear_out:
        r.linear_model(outputs=outputs).save(args.linear_out)  # raises a one-line error if unattainable
        if not args.json:
            print(f"linear model written to {args.linear_out}")
    if args.jsbsim_ic:
        from .jsbsim.ic import write_jsbsim_point

        xml, script = write_jsbsim_point(r, args.jsbsim_ic)
        if not args.json:
            print(f"JSBSim initial conditions written to {xml}; run them with: python {script}")
    if not r.attainable:
        return {"modes": [], "flight": None, "handling_qualities": None}
    return result_report(r, category=args.hq_category)


def _fmt(v, unit=""):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}{unit}"


def print_point(rep: dict) -> None:
    """The modes, flight figures and levels of ``trim_extras`` as text."""
    if not rep.get("modes"):
        return
    print("modes:")
    for m in rep["modes"]:
        re_, im = m["eigenvalue"]
        lam = f"{re_:+.5f}" + (f" +-{im:.5f}j" if m["kind"] == "oscillatory" else "")
        time = (f"double {_fmt(m['time_to_double'], ' s')}" if m["unstable"]
                else f"half {_fmt(m['time_to_half'], ' s')}")
        dom = ", ".join(d["state"] for d in m["dominant_states"])
        print(f"  {m['name']:<16} {lam:<26} wn {_fmt(m['natural_frequency'], ' rad/s'):<12} "
              f"zeta {_fmt(m['damping_ratio']):<8} period {_fmt(m['period'], ' s'):<9} {time:<14} [{dom}]")
    f = rep["flight"]
    parts = []
    for k in ("n_z", "n_y", "bank", "gamma", "turn_rate", "radius", "V", "mach", "qbar", "thrust"):
        if k in f and f[k] is not None:
            v, unit = display_value(k, f[k]) if k not in ("qbar", "thrust", "bank") else (
                (f[k] / DEG, " deg") if k == "bank" else (f[k], " Pa" if k == "qbar" else " N"))
            parts.append(f"{k} {v:.4g}{unit}")
    print("flight: " + ", ".join(parts))
    print("control margins: " + ", ".join(
        f"{c} {display_value(c, m['margin'], m.get('unit'))[0]:.3g}{display_value(c, m['margin'], m.get('unit'))[1]} "
        f"to {m['nearest_limit']}" for c, m in f["control_margins"].items()))
    hq = rep["handling_qualities"]
    print(f"handling qualities ({hq['source']}):")
    sp = hq["short_period"]
    print(f"  short period: {sp['level_name']} (zeta {_fmt(sp['damping_ratio'])}, CAP {_fmt(sp['cap'], ' 1/(g s^2)')}, "
          f"n/alpha {_fmt(sp['n_alpha'], ' g/rad')})")
    dr = hq["dutch_roll"]
    print(f"  Dutch roll: {dr['level_name']} (zeta {_fmt(dr['damping_ratio'])}, wn {_fmt(dr['natural_frequency'], ' rad/s')})")
    print(f"  roll mode: {hq['roll']['level_name']}, spiral: {hq['spiral']['level_name']}")


# -- aeset simulate ----------------------------------------------------------------------------

def add_point_parsers(sub, condition_args) -> None:
    p = sub.add_parser("simulate", help="nonlinear response from a trimmed point", epilog=EXAMPLES_SIMULATE,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    condition_args(p)
    g = p.add_argument_group("perturbation and run")
    g.add_argument("--perturb", action="append", default=[], metavar="STATE=VALUE", help="initial offset of a state")
    g.add_argument("--mode", help="push along this mode's eigenvector: short-period, phugoid, dutch-roll, roll, spiral")
    g.add_argument("--amplitude", type=float, default=1.0,
                   help="size of the mode push in its dominant state (deg, deg/s or m/s; default 1)")
    for kind in ("step", "pulse", "doublet"):
        g.add_argument(f"--{kind}", action="append", default=[], metavar="CONTROL=AMP[:START[:WIDTH]]",
                       help=f"a control {kind} (deg; throttle as a fraction); start 1 s, width 1 s by default")
    g.add_argument("--duration", type=float, default=20.0, help="seconds (default 20)")
    g.add_argument("--dt", type=float, default=0.02, help="output step, s (default 0.02)")
    g.add_argument("-o", "--output", type=Path, help="write the time histories (.json, .csv, .h5)")
    g.add_argument("--json", action="store_true", help="print the time histories as one JSON object")
    p.set_defaults(func=cmd_simulate)


_number = parse_number  # the CLI's one number check (cliargs)


def parse_perturb(items: list[str], states: tuple[str, ...]) -> tuple[tuple[str, float], ...]:
    out = {}
    for it in items:
        if "=" not in it:
            raise CliError(f"--perturb expects STATE=VALUE, got {it!r}")
        raw, val = (s.strip() for s in it.split("=", 1))
        name, factor = raw, None
        if raw not in states and "_" in raw and raw.rsplit("_", 1)[1] in _SUFFIX:
            name, suf = raw.rsplit("_", 1)
            factor = _SUFFIX[suf]
        if name not in states:
            raise CliError(f"--perturb {raw}: not a state of this system ({', '.join(states)})")
        if name in out:
            raise CliError(f"--perturb {name} given twice")
        out[name] = _number(val, f"--perturb {raw}") * (_STATE_UNITS[name] if factor is None else factor)
    return tuple(out.items())


def parse_inputs(args, controls: tuple[str, ...]):
    from .simulate import ControlInput

    out = []
    for kind in ("step", "pulse", "doublet"):
        for it in getattr(args, kind):
            if "=" not in it:
                raise CliError(f"--{kind} expects CONTROL=AMPLITUDE[:START[:WIDTH]], got {it!r}")
            name, rest = (s.strip() for s in it.split("=", 1))
            if name not in controls:
                raise CliError(f"--{kind} {name}: not a control of this system ({', '.join(controls)})")
            parts = rest.split(":")
            if len(parts) > 3:
                raise CliError(f"--{kind} {name}: expected AMPLITUDE[:START[:WIDTH]], got {rest!r}")
            nums = [_number(x, f"--{kind} {name}") for x in parts]
            amp = nums[0] * (1.0 if name == "throttle" else DEG)
            start = nums[1] if len(nums) > 1 else 1.0
            width = nums[2] if len(nums) > 2 else 1.0
            out.append(ControlInput(name, kind, amp, start, width))
    return tuple(out)


def cmd_simulate(args) -> int:
    from .cli import trim_from_args
    from .simulate import Perturbation, mode_push, simulate_result

    ac, fc, r = trim_from_args(args)
    if not r.attainable:
        raise CliError(f"the point is not attainable ({r.reason}): nothing to simulate from")
    system = r.batch.system
    offsets = parse_perturb(args.perturb, system.states)
    amplitude = 0.0
    if args.mode:
        _, dom = mode_push(system.states, r.x, r.eigenvalues, r.eigenvectors, args.mode)
        amplitude = _number(str(args.amplitude), "--amplitude") * _STATE_UNITS[dom]
    pert = Perturbation(offsets=offsets, mode=args.mode, amplitude=amplitude, inputs=parse_inputs(args, system.controls))
    sim = simulate_result(r, [pert], duration=args.duration, dt=args.dt)
    if args.output:
        sim.save(args.output)
    if args.json:
        print(json.dumps(sim.to_dict()))
        return 0
    print(f"{ac.label}, {system.name} system, from a {r.stability_class} point; {sim.info['assumptions']}")
    dev = sim.x[0] - sim.x_trim
    for j, s in enumerate(system.states):
        if s == "phi":
            dev[:, j] = (dev[:, j] + np.pi) % (2 * np.pi) - np.pi
        lo, unit = display_value(s, float(dev[:, j].min()))
        hi, _ = display_value(s, float(dev[:, j].max()))
        end, _ = display_value(s, float(dev[-1, j]))
        print(f"  {s:>6}: change {lo:+10.4g} .. {hi:+10.4g}{unit}, at the end {end:+.4g}{unit}")
    if sim.departed[0]:
        print(f"departed: {sim.departure_variable[0]} left the data's range at t = {sim.departure_time[0]:.2f} s")
    if args.output:
        print(f"written to {args.output}")
    sys.stdout.flush()
    return 0


__all__ = ["add_trim_options", "trim_extras", "print_point", "add_point_parsers", "cmd_simulate"]
