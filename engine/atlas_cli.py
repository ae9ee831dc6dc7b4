"""``aeset atlas`` and ``aeset info`` of an atlas file.  Degrees at this edge, SI inside."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from .units import G0, FT, LBF, SLUG, display_value

EXAMPLES = """examples:
  aeset atlas --preset f16-envelope -o envelope.h5
  aeset atlas --aircraft f16-sl --system reduced --axis alpha=-10:45:40 --axis beta=-20:20:40 --set omega_v=0 \\
      --over mach=0.2:0.6:9 --over altitude_m=0:12000:13 -o atlas.h5
  aeset atlas --preset f16-fig6b --over x_cg=0.25,0.30,0.35 --scheduler tcp://10.0.0.5:8786 -o cg.h5
  aeset atlas --preset f16-fig7 --over configuration=f16,f16-sl --serial -o line.h5
swept dimensions (--over NAME=START:STOP:COUNT or NAME=V1,V2,...):
  altitude (m; altitude_ft, altitude_km), mach, x_cg (fraction of cbar), mass (kg; mass_lb, mass_slug,
  weight_N, weight_lbf), h_x (engine rotor momentum, kg m^2/s), configuration (aircraft names), and any
  maneuver parameter the section holds fixed (degrees, deg/s unless suffixed, as for --set).
Each section, stack or line is one task on Dask (a LocalCluster with a worker per core unless
--scheduler/--scheduler-file); finished tasks are cached, so after Ctrl-C the same command resumes.
"""

# --over names: name -> (swept field, factor to SI)
SWEEP_NAMES = {
    "altitude": ("altitude", 1.0), "altitude_m": ("altitude", 1.0), "altitude_ft": ("altitude", FT),
    "altitude_km": ("altitude", 1000.0), "mach": ("mach", 1.0), "x_cg": ("x_cg", 1.0), "xcg": ("x_cg", 1.0),
    "mass": ("mass", 1.0), "mass_kg": ("mass", 1.0), "mass_lb": ("mass", 0.45359237), "mass_slug": ("mass", SLUG),
    "weight_N": ("mass", 1.0 / G0), "weight_lbf": ("mass", LBF / G0),
    "h_x": ("h_x", 1.0), "rotor_momentum": ("h_x", 1.0), "configuration": ("configuration", None),
}


def parse_over(text: str):
    from .atlas import Sweep
    from .cliargs import CliError, parse_name

    if "=" not in text:
        raise CliError(f"--over expects NAME=START:STOP:COUNT or NAME=V1,V2,..., got {text!r}")
    raw, rng = (s.strip() for s in text.split("=", 1))
    name, factor = SWEEP_NAMES.get(raw) or parse_name(raw)
    if factor is None:
        values = tuple(v.strip() for v in rng.split(",") if v.strip())
        return Sweep(name, values)
    try:
        parts = rng.split(":") if ":" in rng else None
        if parts is not None and len(parts) != 3:
            raise ValueError
        numbers = [float(v) for v in (parts[:2] if parts else rng.split(","))]
        count = int(parts[2]) if parts else len(numbers)
    except ValueError:
        raise CliError(f"--over {raw}: expected START:STOP:COUNT or V1,V2,... (numbers), got {rng!r}") from None
    if parts is not None:
        if count < 1 or (count > 1 and not numbers[0] < numbers[1]):
            raise CliError(f"--over {raw}: need COUNT >= 1 and START < STOP, got {rng!r}")
        numbers = np.linspace(numbers[0], numbers[1], count)
    values = np.asarray(numbers) * factor
    return Sweep(name, tuple(float(v) for v in values))


def _atlas_from_args(args):
    from .atlas import AtlasSpec
    from .cliargs import CliError, spec_from_args
    from .presets import ATLAS_PRESETS

    sweeps = tuple(parse_over(o) for o in args.over)
    if args.preset in ATLAS_PRESETS:
        if sweeps or args.axis:
            raise CliError(f"{args.preset} is an atlas preset: it takes no --over or --axis")
        return ATLAS_PRESETS[args.preset].atlas
    return AtlasSpec(spec_from_args(args, (1, 2, 3)), sweeps)


def cmd_atlas(args) -> int:
    from .atlas_run import assemble, run_atlas, up_to_date
    from .cache import SectionCache
    from .cliargs import CliError

    if args.serial and (args.scheduler or args.scheduler_file or args.workers):
        raise CliError("--serial runs in this process: it takes no --scheduler, --scheduler-file or --workers")
    if args.scheduler and args.scheduler_file:
        raise CliError("give --scheduler or --scheduler-file, not both")
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers must be at least 1, got {args.workers}")
    atlas = _atlas_from_args(args)
    cap = None if args.cache_max_mb is None else int(args.cache_max_mb * 2**20)
    cache = SectionCache(args.cache, extra_dirs=args.data, max_bytes=cap)
    if up_to_date(atlas, cache, args.output):
        if args.json:
            n = int(np.prod(atlas.shape))
            print(json.dumps(describe(args.output) | {"run": {"tasks": n, "from_cache": n, "computed": 0,
                                                               "workers": 0, "seconds": 0.0, "up_to_date": True}}))
        elif not args.quiet:
            print(f"{args.output} is up to date (same atlas, same aircraft data and engine)")
        return 0
    show = not args.quiet and (sys.stderr.isatty() or args.progress)
    state = {"done": 0, "total": 0, "t0": time.perf_counter(), "cached": None}

    def progress(done, total, index):
        state.update(done=done, total=total)
        if state["cached"] is None:
            state["cached"] = done
        if show:
            n = int(30 * done / max(total, 1))
            sys.stderr.write(f"\ratlas [{'#' * n}{'.' * (30 - n)}] {done}/{total} tasks "
                             f"({state['cached']} cached) {time.perf_counter() - state['t0']:6.1f}s")
            if done == total:
                sys.stderr.write("\n")
            sys.stderr.flush()

    try:
        run = run_atlas(atlas, cache, serial=args.serial, workers=args.workers, scheduler=args.scheduler,
                        scheduler_file=args.scheduler_file, progress=progress)
    except KeyboardInterrupt:
        print(f"\naeset: interrupted; {state['done']} of {state['total']} tasks are finished and kept in the "
              f"cache ({cache.root}); run the same command again to resume", file=sys.stderr)
        return 130
    path = assemble(atlas, cache, args.output)
    if args.json:
        print(json.dumps(describe(path) | {"run": {"tasks": run.tasks, "from_cache": run.from_cache,
                                                    "computed": run.computed, "workers": run.workers,
                                                    "worker_writes": run.worker_writes,
                                                    "seconds": round(run.seconds, 3)}}))
    elif not args.quiet:
        where = "serially" if args.serial else f"on {run.workers} Dask workers"
        print(f"{run.computed} tasks computed {where}, {run.from_cache} from the cache, in {run.seconds:.1f} s")
        print_description(path)
    return 0


def describe(path) -> dict:
    """What ``aeset info --json`` prints for an atlas (SI, radians)."""
    from .atlas import Atlas
    from .stability import StabilityClass
    from .status import Status

    at = Atlas(path)
    st, cl = at.read("status"), at.read("stability")
    n_sec = len(at.shape)
    att = (st == Status.ATTAINABLE).reshape(at.shape + (-1,)).mean(axis=-1)
    return {
        "kind": "atlas", "format": at.attrs["format"], "title": at.attrs.get("title", ""),
        "system": at.spec.base.system, "aircraft": sorted({s.aircraft for _, s in at.spec.tasks()}),
        "sweeps": [{"name": n, "units": sw.units, "values": at.sweep_values[n]}
                   for n, sw in zip(at.sweep_names, at.spec.sweeps)],
        "axes": [{"name": a.name, "units": a.units, "start": float(a.values[0]), "stop": float(a.values[-1]),
                  "count": int(a.values.size)} for a in at.axes],
        "tasks": int(np.prod(at.shape)), "points": int(st.size),
        "counts": {"by_status": {s.key: int(np.sum(st == s)) for s in Status},
                   "by_class": {c.label: int(np.sum(cl == c)) for c in StabilityClass.classes()}},
        "attainable_fraction_by_task": att.tolist(), "sweep_dims": n_sec,
        "spec": at.spec.to_dict(),
    }


def cmd_info(args) -> int:
    if args.json:
        print(json.dumps(describe(args.file)))
    else:
        print_description(args.file)
    return 0


def _shown(name, v):
    if isinstance(v, str):
        return v
    if name in ("mass", "h_x"):
        return f"{v:g} {'kg' if name == 'mass' else 'kg m^2/s'}"
    shown, unit = display_value(name, v)
    return f"{shown:g}{unit}"


def print_description(path) -> None:
    d = describe(path)
    print(f"file: {path} (atlas)")
    print(f"title: {d['title'] or '(untitled)'}")
    print(f"aircraft: {', '.join(d['aircraft'])}  system: {d['system']}  "
          f"constraints: {', '.join(d['spec']['base']['constraints'])}")
    for sw in d["sweeps"]:
        vals = sw["values"]
        text = ", ".join(_shown(sw["name"], v) for v in vals) if len(vals) <= 6 else \
            f"{_shown(sw['name'], vals[0])} .. {_shown(sw['name'], vals[-1])}"
        print(f"swept {sw['name']}: {text} ({len(vals)} values)")
    for a in d["axes"]:
        print(f"axis {a['name']}: {_shown(a['name'], a['start'])} .. {_shown(a['name'], a['stop'])}, {a['count']} points")
    frac = np.array(d["attainable_fraction_by_task"])
    print(f"tasks: {d['tasks']}, points: {d['points']}; attainable per task {100 * frac.min():.0f} .. "
          f"{100 * frac.max():.0f} %")
    print("by status: " + ", ".join(f"{k} {v}" for k, v in d["counts"]["by_status"].items() if v))
    print("by class:  " + ", ".join(f"{k} {v}" for k, v in d["counts"]["by_class"].items() if v))


def add_parser(sub) -> None:
    import argparse

    from .cliargs import add_section_args

    p = sub.add_parser("atlas", help="a section, stack or line swept over the flight envelope (Dask)",
                       epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_section_args(p)
    p.add_argument("--over", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                   help="a swept dimension (repeat for more); see below")
    p.add_argument("-o", "--output", type=Path, default=Path("atlas.h5"), help="atlas file (default atlas.h5)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    g.add_argument("--scheduler-file", type=Path, help="a Dask scheduler file")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    p.add_argument("--serial", action="store_true", help="compute in this process, without Dask")
    p.add_argument("--cache", type=Path, help="cache folder (default $AESET_CACHE or ~/.cache/aeset)")
    p.add_argument("--cache-max-mb", type=float, metavar="MB",
                   help="cache size cap, applied after the atlas is written (its tasks stay until then)")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--progress", action="store_true", help="show the progress bar even when not a terminal")
    p.add_argument("--json", action="store_true", help="print the atlas description and run figures as JSON")
    p.set_defaults(func=cmd_atlas)


def refuse_damaged_seal(path) -> None:
    """A sealed file whose digest fails is refused as an aeset file, not as a section: the seal
    does not say which kind it is, and a damaged atlas is not parsed to find out."""
    from .section import SectionFileError
    from .section_checks import SectionSchemaError, verify_file

    try:
        verify_file(Path(path), max_bytes=None)
    except SectionSchemaError as e:
        raise SectionFileError(f"{path}: damaged aeset file (a section or an atlas): {e}") from None
    except OSError:
        pass  # missing or unreadable: the reader that follows says so
