"""``pastil sweep``: a grid of runs on every core or a Dask cluster."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    command,
    out_help,
    profile_help,
    seeds,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil sweep``: its options."""
    from pastil.config.variants import VARIANTS
    from pastil.learning import LEARNERS
    from pastil.tasks import TASKS

    sweep = command(sub, "sweep", "A rerun skips complete files and resumes the rest.")
    sweep.add_argument("--preset", help="a named grid: thesis (chapter 5 and the 5.3.3 ablations) or quick")
    sweep.add_argument("--grid", type=Path, metavar="FILE", help="a TOML grid file (see docs/reproduction-notes.md)")
    sweep.add_argument("--tasks", help=f"comma-separated, or all ({', '.join(TASKS)})")
    sweep.add_argument("--learners", help=f"comma-separated, or all (default; {', '.join(LEARNERS)})")
    sweep.add_argument("--variants", help=f"comma-separated, or all (default: default; {', '.join(VARIANTS)})")
    sweep.add_argument("--seeds", help="seeds and ranges, e.g. 0-19 or 0,3,5-7 (default 0)")
    sweep.add_argument("--rounds", type=int,
                       help="correction rounds of every run, an integer >= 1 (default: the task's)")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override one setting of every run, e.g. task.duration_s=1.0")
    sweep.add_argument("--profile",
                       help=f"the profile of every run (default: the grid's, else default): {profile_help()}")
    sweep.add_argument("--workers", type=int,
                       help="local worker processes, 0 for one per core (default: one per core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask cluster (tls://host:8786, with the client's certificates from the Dask "
                            "configuration: docs/cluster.md), or 'local' for an embedded LocalCluster")
    sweep.add_argument("--scheduler-timeout", type=float, default=5.0, metavar="S",
                       help="seconds to wait for the scheduler to answer, a number > 0")
    sweep.add_argument("--out", type=Path, default=DEFAULT_OUT / "sweep",
                       help=out_help("sweep directory", DEFAULT_OUT / "sweep"))
    sweep.add_argument("--force", action="store_true",
                       help="replace another sweep's manifest and overwrite run files of another configuration")
    sweep.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.experiments.sweep import choose_grid, run_sweep

    flags = {k: getattr(args, k) for k in ("tasks", "learners", "variants") if getattr(args, k)}
    if args.seeds:
        flags["seeds"] = seeds(args.seeds)
    grid = choose_grid(args.preset, args.grid, **flags)
    summary = run_sweep(grid.with_overrides(args.set, args.rounds, args.profile), args.out, workers=args.workers,
                        scheduler=args.scheduler, scheduler_timeout_s=args.scheduler_timeout, force=args.force)
    if summary.interrupted:
        print(f"pastil: interrupted; {summary.done} runs written this time, {summary.pending} not run; "
              f"rerun the same command to resume", file=sys.stderr)
        return 130
    print("\n".join(summary.lines()))
    return 1 if summary.failed else 0
