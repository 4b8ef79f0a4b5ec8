"""``pastil teach``: Algorithm 1 with a person as the teacher, in PyBullet's window."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    command,
    one_seed,
    out_help,
    run_options,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil teach``: its options."""
    teach = command(sub, "teach",
                    "Each round: watch xi_nc, SPACE, correct xi_corr by dragging the gripper with the left mouse "
                    "button (or the arrows and Page Up/Down; M: their force), then SPACE to learn or R to redo; P "
                    "pauses, Q stops. The file is rewritten after every accepted round, a complete run of the rounds "
                    "so far, with the teacher recorded as human. Needs a display.")
    run_options(teach)
    teach.add_argument("--seed", default="0", help="seed of the run's random generator, one integer >= 0")
    teach.add_argument("--out", type=Path, default=DEFAULT_OUT / "teach",
                       help=out_help("output folder", DEFAULT_OUT / "teach"))
    teach.add_argument("--force", action="store_true", help="overwrite an existing run file")
    teach.add_argument("--from", dest="start", type=Path, metavar="FILE",
                       help="continue teaching from this run file's policy and learner state (a run of the same "
                            "task, learner, variant and settings; its rounds are not copied)")
    teach.add_argument("--speed", type=float, default=1.0, metavar="X",
                       help="simulated seconds per wall-clock second, e.g. 0.5 to correct at half speed, 0 or "
                            "inf for as fast as it goes")
    teach.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.gui.teach import Ended, check_display, teach

    check_display()  # before anything: without a display, one line at once
    taught = teach(args.task, args.learner, seed=one_seed(args.seed), out_dir=args.out, variant=args.variant,
                   profile=args.profile, rounds=args.rounds, toml_path=args.config, assignments=args.set,
                   start_path=args.start, force=args.force, speed=args.speed)
    if taught.record is None:
        print(f"pastil: {taught.ended} before any round was accepted; nothing written", file=sys.stderr)
        return taught.ended.exit_status or 1
    if taught.ended is not Ended.DONE:
        print(f"pastil: {taught.ended}; the file holds the {len(taught.record.rounds)} rounds accepted",
              file=sys.stderr)
    print(f"wrote {taught.path}")
    return taught.ended.exit_status
