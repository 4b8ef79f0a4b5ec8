"""``pastil run``: Algorithm 1 with the task's oracle as the teacher, into one run file."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    check_gui,
    command,
    one_seed,
    out_help,
    run_options,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil run``: its options."""
    run = command(sub, "run", "Prints the cost of every round and the file written.")
    run_options(run)
    run.add_argument("--seed", default="0",
                     help="seed of the run's random generator, one integer >= 0 (several: pastil sweep --seeds)")
    run.add_argument("--out", type=Path, default=DEFAULT_OUT / "runs",
                     help=out_help("output folder", DEFAULT_OUT / "runs"))
    run.add_argument("--force", action="store_true", help="overwrite an existing run file")
    run.add_argument("--gui", action="store_true",
                     help="watch the run in one PyBullet window: the camera on the task, the reference, the "
                          "stiffness and the teacher's force drawn (needs a display; the data are the same)")
    run.add_argument("--speed", type=float, metavar="X",
                     help="with --gui: simulated seconds per wall-clock second, e.g. 2 for twice real time, 0 or inf "
                          "for as fast as it goes (default: 1, real time)")
    run.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from pastil.cli._progress import RunProgress
    from pastil.gui.viewer import Viewer
    from pastil.run import combine, run_to_file

    seed = one_seed(args.seed)
    check_gui(args)
    progress = RunProgress(f"{args.task} {args.learner} seed {seed}")
    speed = 1.0 if args.speed is None else args.speed
    # the viewer's window opens at the run's first execution, once the settings and the output are checked
    with Viewer(speed) if args.gui else contextlib.nullcontext() as viewer:
        try:
            path, record = run_to_file(
                args.task, args.learner, seed=seed, out_dir=args.out, variant=args.variant, profile=args.profile,
                rounds=args.rounds,
                toml_path=args.config, assignments=args.set, force=args.force, hooks=combine(progress, viewer),
            )
        finally:
            progress.close()
    for rnd in record.rounds:
        print(f"round {rnd.index:3d}  cost {rnd.nc.cost['total']:.4f}")
    print(f"final      cost {record.final.cost['total']:.4f}")
    for name, ev in record.evaluations.items():
        print(f"{name:<10} cost {ev.cost['total']:.4f}")
    print(f"wrote {path}")
    return 0
