"""``pastil reproduce``: the whole reproduction: studies, sweeps, figures, tables and claims."""

from __future__ import annotations

import argparse
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    command,
    out_help,
    profile_help,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil reproduce``: its options."""
    reproduce = command(sub, "reproduce", "A rerun keeps what is complete.")
    reproduce.add_argument("--out", type=Path, default=DEFAULT_OUT, help=out_help("output folder", DEFAULT_OUT))
    reproduce.add_argument("--full", action="store_true",
                           help="the thesis preset's sweep instead of the quick one, then the one-factor attribution "
                           "at 10 seeds into OUT/attribution (hours on 2 cores; resumable)")
    reproduce.add_argument("--force", action="store_true", help="overwrite existing files")
    reproduce.add_argument("--workers", type=int,
                           help="local worker processes of the studies and the sweep, 0 for one per core "
                                "(default: one per core)")
    reproduce.add_argument("--rounds", type=int,
                           help="correction rounds of every run, an integer >= 1 (default: the task's); fewer "
                                "make a smoke test")
    reproduce.add_argument("--profile", default="default,thesis",
                           help=f"comma-separated profiles to reproduce under: {profile_help()}")
    reproduce.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.experiments.reproduce import reproduce

    reproduce(args.out, force=args.force, full=args.full, workers=args.workers, rounds=args.rounds,
              profiles=args.profile)
    return 0
