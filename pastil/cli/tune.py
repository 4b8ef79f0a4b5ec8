"""``pastil tune``: the one tuning procedure of the learners' rates."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    analysis_module,
    command,
    out_help,
    profile_help,
    seeds,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil tune``: its options."""
    tune = command(sub, "tune",
                   "PASTIL and HA-PASTIL share one (alpha, beta); writes tuning.csv, best.csv and a sensitivity "
                   "figure and prints the best candidates. Every finished run is kept in tuning-runs.json: run "
                   "again on the same --out to resume a stopped tuning, or to add seeds.")
    tune.add_argument("--learners", default="all", help="comma-separated learners, or 'all'")
    tune.add_argument("--tasks", default="push,lift,reuse", help="comma-separated tasks")
    tune.add_argument("--seeds", help="tuning seeds and ranges, >= 1000 (reported runs use seeds from "
                                                   "0), e.g. 1000-1002 or 1000,1005 (default 1000-1002)")
    tune.add_argument("--workers", type=int, default=1,
                      help="parallel processes: 1 runs every candidate in this one, 0 for one per core")
    tune.add_argument("--profile", default="default", help=f"the profile tuned under: {profile_help()}")
    tune.add_argument("--rounds", type=int,
                      help="correction rounds of every run, an integer >= 1 (default: the task's)")
    tune.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                      help="override one setting of every run (not one a candidate sets), e.g. task.duration_s=2.5 "
                           "or engine=mujoco (tuning.csv then has its column)")
    tune.add_argument("--out", type=Path, default=DEFAULT_OUT / "tuning",
                      help=out_help("output folder", DEFAULT_OUT / "tuning"))
    tune.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil._util.progress import bar
    from pastil.experiments.tuning import CANDIDATES, TUNING_SEEDS, best, tune

    learners = list(CANDIDATES) if args.learners == "all" else args.learners.split(",")
    tasks = args.tasks.split(",")
    progress_bar = None

    def progress(n, total, row):
        nonlocal progress_bar
        if progress_bar is None:
            progress_bar = bar(total, "tuning", "run")
        progress_bar.set_postfix_str(f"{row['learner']} candidate {row['candidate']} {row['task']} seed "
                                     f"{row['seed']}: relative final cost {row['relative_final_cost']:.3f} "
                                     f"{row['failure']}", refresh=False)
        progress_bar.update(1)

    try:
        with contextlib.redirect_stdout(sys.stderr):  # the sensitivity figure's skip messages
            table = tune(learners, tasks, list(seeds(args.seeds, TUNING_SEEDS)), profile=args.profile,
                         assignments=args.set, rounds=args.rounds, workers=args.workers, out=args.out,
                         progress=progress)
            analysis_module("sensitivity").sensitivity(args.out / "tuning.csv", args.out)
    finally:
        if progress_bar is not None:
            progress_bar.close()
    print(best(table).reset_index().to_string(index=False))
    print(f"wrote tuning.csv, best.csv and the sensitivity figure (profile {args.profile}) to {args.out}",
          file=sys.stderr)
    return 0
