"""``pastil figures``: every figure and table from the files under a folder."""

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
)
from pastil.errors import PastilError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil figures``: its options."""
    figures = command(sub, "figures", "Prints the files written.")
    figures.add_argument("data", type=Path, help="folder searched recursively for run and study files")
    figures.add_argument("--out", type=Path, default=DEFAULT_OUT / "figures",
                         help=out_help("output folder", DEFAULT_OUT / "figures"))
    figures.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.dataset import study_name
    from pastil.io.datafolder import find_data

    all_figures, study_figures = analysis_module("figures").all_figures, analysis_module("figures").study_figures
    write_tables = analysis_module("tables").write_tables
    data = find_data(args.data)
    for folder in data.nested_sweeps:
        print(f"pastil: left out {folder}: another sweep (pastil figures {folder} draws it)", file=sys.stderr)
    for reason in data.skipped:
        print(f"pastil: skipped {reason}", file=sys.stderr)
    if data.missing:
        missing = data.missing
        print(f"pastil: {len(missing)} of the sweep's {data.sweep_runs} runs have no complete file and are left out: "
              f"{', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}", file=sys.stderr)
    runs, studies = list(data.runs), list(data.studies)
    if not runs and not studies:
        raise PastilError(f"no complete run or study files under {args.data}")
    # the analysis says which figures it skips on stdout; here stdout is the list of files written
    with contextlib.redirect_stdout(sys.stderr):
        written = (all_figures(runs, args.out) + write_tables(runs, args.out)) if runs else []
        written += [p for study in studies for p in study_figures(study, args.out)]
        if runs:  # the claims read the runs and the studies found beside them
            claims = analysis_module("claims")
            verdicts = claims.evaluate(runs, {study_name(p): p for p in studies})
            written += claims.write_scorecard(verdicts, args.out)
    for path in written:
        print(path)
    return 0
