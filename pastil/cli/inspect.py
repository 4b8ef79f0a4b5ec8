"""``pastil inspect``: summaries of run files, folders and sweeps."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pastil.cli._common import (
    command,
)
from pastil.errors import PastilError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil inspect``: its options."""
    inspect = command(sub, "inspect", "Bad files are reported on stderr, one line each, and the others still shown.")
    inspect.add_argument("files", nargs="+", type=Path, metavar="PATH",
                         help="run files (.h5), folders of run files, or sweep directories")
    inspect.add_argument("--json", action="store_true", help="print one JSON list of summaries instead of text")
    inspect.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil import dataset
    from pastil.io import manifest

    def facts(path: Path):
        if not path.is_dir():
            return dataset.summary_data(path) if args.json else dataset.summary(path)
        if (path / manifest.MANIFEST).exists():
            return manifest.summary_data(path) if args.json else manifest.summary(path)
        return dataset.folder_summary_data(path) if args.json else dataset.folder_summary(path)

    status, found = 0, []
    for path in args.files:
        try:
            found.append(facts(path))
        except PastilError as exc:
            # one bad file among many is reported and the others still shown
            print(f"pastil: error: {exc}", file=sys.stderr)
            status = 1
            continue
        if not args.json:
            print(("\n" if len(found) > 1 else "") + found[-1])
    if args.json:
        print(json.dumps(found, indent=1))
    return status
