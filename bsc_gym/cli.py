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
