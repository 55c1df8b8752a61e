"""The ``bsc-gym`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .registration import ENV_TABLE, registered_ids


def _list(args: argparse.Namespace) -> int:
    kinds = ("sim", "hardware") if args.kind == "all" else (args.kind,)
    described = {e.id: e.description for e in ENV_TABLE}
    any_id = False
    for kind in kinds:
        ids = registered_ids(kind)  # type: ignore[arg-type]
        print(f"{kind} ids ({len(ids)}):")
        for env_id in ids:
            any_id = True
            text = described.get(env_id, "")
            print(f"  {env_id}" + (f"  {text}" if text else ""))
    if not any_id:
        print("(no environment ids are registered yet)")
    return 0


def _bench(args: argparse.Namespace) -> int:
    import pathlib

    from .benchmark.experiments import EXPERIMENTS, Options

    if args.name not in EXPERIMENTS:
        print(f"bsc-gym bench: unknown experiment {args.name!r}; expected one of "
              f"{sorted(EXPERIMENTS)}", file=sys.stderr)
        return 2
    out = pathlib.Path(args.out) / args.name if args.out_is_parent else pathlib.Path(args.out)
    opts = Options(out=out, operators=args.operators, cycles=args.cycles,
                   backend=args.backend, jobs=args.jobs, address=args.address,
                   counterbalance=args.counterbalance, practice_cycles=args.practice_cycles,
                   progress=not args.quiet)
    try:
        report = EXPERIMENTS[args.name](opts)
    except (ValueError, ImportError) as exc:
        print(f"bsc-gym bench {args.name}: {exc}", file=sys.stderr)
        return 2
    print(report.read_text())
    print(f"written to {out}/ (report: {report})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``bsc-gym``."""
    parser = argparse.ArgumentParser(
        prog="bsc-gym", description="Blended shared control environments and benchmarks."
    )
    parser.add_argument("--version", action="version", version=f"bsc-gym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p_list = sub.add_parser("list", help="list the registered environment ids")
    p_list.add_argument("--kind", choices=("all", "sim", "hardware"), default="all")
    p_list.set_defaults(func=_list)
    p_bench = sub.add_parser("bench", help="run an experiment (seed-6.3, ...) and report it")
    p_bench.add_argument("name", help="experiment name, e.g. seed-6.3")
    p_bench.add_argument("--out", default="results", help="output folder (default results/)")
    p_bench.add_argument("--out-is-parent", action="store_true",
                         help="write to OUT/NAME instead of OUT")
    p_bench.add_argument("--operators", type=int, default=None,
                         help="novices (default: the experiment's, e.g. 8 for seed-6.3)")
    p_bench.add_argument("--cycles", type=int, default=None,
                         help="cycles per run (default: the experiment's, e.g. 3)")
    p_bench.add_argument("--backend", default="loky",
                         choices=("sequential", "loky", "dask", "ray"))
    p_bench.add_argument("--jobs", type=int, default=None, help="parallel workers")
    p_bench.add_argument("--address", default=None, help="dask scheduler / ray address")
    p_bench.add_argument("--counterbalance", action="store_true",
                         help="half the operators do the assisted stage first")
    p_bench.add_argument("--practice-cycles", type=float, default=None,
                         help="turn the practice effect on (time constant in cycles)")
    p_bench.add_argument("--quiet", action="store_true", help="no progress bar")
    p_bench.set_defaults(func=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``bsc-gym`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
