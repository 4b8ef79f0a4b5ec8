"""``pastil bench``: speed as ratios within one run."""

from __future__ import annotations

import argparse

from pastil.cli._common import (
    command,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil bench``: its options."""
    bench = command(sub, "bench")
    bench.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    bench.add_argument("--only", help="comma-separated benchmark groups (default: all but sweep)")
    bench.add_argument("--repeats", type=int, default=5,
                       help="interleaved repeats per figure (median), an integer >= 1")
    bench.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil import bench

    groups = args.only.split(",") if args.only else None
    figures = bench.measure(groups, repeats=args.repeats)
    print(bench.format_json(figures) if args.json else bench.format_table(figures))
    return 0
