"""The ``chute`` command:

    chute run SCENARIO.toml -o OUT.h5 [--set key=value ...] [-q]
    chute plot OUT.h5 -o FIG.png [--times T ...] [--window 1.0] [--exaggeration 1.0]

Exit status: 0 success, 1 the run or the output failed, 2 the command line or the scenario is wrong.
"""

from __future__ import annotations

import argparse
import sys
import time

from . import _core
from .results import load
from .run import run
from .scenario import Scenario, ScenarioError


def _run(args) -> int:
    scenario = Scenario.from_toml(args.scenario, args.set)
    _core.check_writable(args.output)  # refuse before spending the run
    start = time.perf_counter()
    result = run(scenario)
    seconds = time.perf_counter() - start
    result.save(args.output)
    if not result.complete:
        print(f"chute: {args.scenario}: {result.message} (output so far in {args.output}, complete = 0)",
              file=sys.stderr)
        return 1
    if not args.quiet:
        print(f"{args.scenario}: {result.steps} steps x {result.x.size} cells in {seconds:.2f} s -> {args.output}",
              file=sys.stderr)
    return 0


def _plot(args) -> int:
    from . import plot

    fig = plot.panels(load(args.result), args.times, window=args.window, exaggeration=args.exaggeration)
    fig.savefig(args.output, dpi=args.dpi)
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="chute", description="Granular chute flows (Savage-Hutter equations, NOC scheme)")
    p.add_argument("--version", action="version", version=f"chute {_core.version}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scenario and write HDF5")
    r.add_argument("scenario", help="scenario file (TOML)")
    r.add_argument("-o", "--output", required=True, help="output file (HDF5)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (value in TOML syntax); repeatable")
    r.add_argument("-q", "--quiet", action="store_true", help="no summary line")
    r.set_defaults(func=_run)

    f = sub.add_parser("plot", help="draw the depth panels of a result as an image")
    f.add_argument("result", help="result file (HDF5) from chute run or chute_sim run")
    f.add_argument("-o", "--output", required=True, help="image file (PNG, PDF, SVG, ...)")
    f.add_argument("--times", type=float, nargs="+", metavar="T", help="s, snapshot times (default: all)")
    f.add_argument("--window", type=float, default=1.0, help="m, the last WINDOW metres of the channel (default 1)")
    f.add_argument("--exaggeration", type=float, default=1.0, help="vertical exaggeration of the depth (default 1)")
    f.add_argument("--dpi", type=float, default=150.0, help="resolution of raster images (default 150)")
    f.set_defaults(func=_plot)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as e:
        print(f"chute: {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:  # OutputError is an OSError
        print(f"chute: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("chute: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
