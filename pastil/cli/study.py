"""``pastil study``: an appendix study: simulate, write its file, draw its figures."""

from __future__ import annotations

import argparse
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    analysis_module,
    check_gui,
    command,
    one_seed,
    out_help,
    profile_help,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil study``: its options."""
    from pastil.sim.engines import DEFAULT_ENGINE, ENGINES
    from pastil.studies import SIMULATED, STUDIES

    study = command(sub, "study",
                    "Studies: " + "; ".join(f"{k}: {v[1]}" for k, v in STUDIES.items()))
    study.add_argument("name", help=f"one of: {', '.join(STUDIES)}, or 'all'")
    study.add_argument("--out", type=Path, default=DEFAULT_OUT / "studies",
                       help=out_help("output folder", DEFAULT_OUT / "studies"))
    study.add_argument("--seed", default="0", help="seed of the study's random generator, one integer >= 0")
    study.add_argument("--engine", default=DEFAULT_ENGINE,
                       help=f"the physics engine of the studies that simulate the arm ({', '.join(SIMULATED)}): "
                            f"one of {', '.join(ENGINES)}; with 'all' and another engine than {DEFAULT_ENGINE}, "
                            "those studies only")
    study.add_argument("--profile", default="default",
                       help=f"whose control law and robot the studies that simulate the arm run under: "
                            f"{profile_help()}; with 'all' and another profile than default, those studies only")
    study.add_argument("--gui", action="store_true", help="open the PyBullet GUI to watch")
    study.add_argument("--force", action="store_true", help="overwrite existing files")
    study.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from pastil.studies import SIMULATED, STUDIES, run_study
    from pastil.studies.setup import StudySetup

    setup = StudySetup(args.engine, args.profile)  # an unknown engine or profile: one line, before anything runs
    if args.name != "all":
        names = [args.name]
    else:
        names = list(STUDIES) if setup == StudySetup() else [n for n in STUDIES if n in SIMULATED]
    check_gui(args)
    study_figures = analysis_module("figures").study_figures
    for name in names:
        path = run_study(name, args.out, seed=one_seed(args.seed), gui=args.gui, force=args.force,
                         engine=args.engine, profile=args.profile)
        for written in [path, *study_figures(path, args.out / "figures")]:
            print(written)
    return 0
