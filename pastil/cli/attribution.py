"""``pastil attribution``: which departure from the thesis flips which claim."""

from __future__ import annotations

import argparse
from pathlib import Path

from pastil.cli._common import (
    DEFAULT_OUT,
    analysis_module,
    command,
    out_help,
    seeds,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil attribution``: its options."""
    from pastil.learning import LEARNERS
    from pastil.tasks import TASKS

    attribution = command(
        sub, "attribution",
        "Sweeps every configuration (default, thesis, default+FACTOR, thesis-FACTOR, and each alternative from "
        "both) into OUT/<configuration>/, then writes the claims x configurations table (CSV, Markdown, figure) "
        "into OUT. A rerun skips complete runs.")
    attribution.add_argument("--out", type=Path, default=DEFAULT_OUT / "attribution",
                             help=out_help("attribution folder", DEFAULT_OUT / "attribution"))
    attribution.add_argument("--seeds", default="0-9", help="seeds of every configuration, e.g. 0-9")
    attribution.add_argument("--rounds", type=int,
                             help="correction rounds of every run, an integer >= 1 (default: the task's)")
    attribution.add_argument("--configurations", help="comma-separated configurations (default all; their profiles "
                                                      "are added)")
    attribution.add_argument("--tasks", default="all", help=f"comma-separated, or all ({', '.join(TASKS)})")
    attribution.add_argument("--learners", default="all", help=f"comma-separated, or all ({', '.join(LEARNERS)})")
    attribution.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                             help="override one setting of every run (smoke runs), e.g. task.duration_s=2.5")
    attribution.add_argument("--no-ablations", action="store_true",
                             help="leave out HA-PASTIL's Reuse runs under the 5.3.3 ablation variants (their claims "
                                  "are then not computable)")
    attribution.add_argument("--workers", type=int,
                       help="local worker processes, 0 for one per core (default: one per core)")
    attribution.add_argument("--force", action="store_true",
                             help="replace a configuration folder's manifest of another grid (other seeds, rounds)")
    attribution.add_argument("--analyse-only", action="store_true",
                             help="only draw the table and figure from the existing folders")
    attribution.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.experiments.attribution import parse_configurations, run_attribution

    write_attribution = analysis_module("attribution_table").write_attribution
    names = parse_configurations(args.configurations)  # an unknown name fails before any work
    if not args.analyse_only:
        # its line per configuration (runs done, wall time) is the attribution's report, on stdout
        run_attribution(args.out, seeds(args.seeds), rounds=args.rounds, configurations=names,
                        workers=args.workers, tasks=args.tasks, learners=args.learners, extra=args.set,
                        ablations=not args.no_ablations, force=args.force)
    for path in write_attribution(args.out, names if args.configurations else None):
        print(path)
    return 0
