"""``pastil render``: one execution of a run file replayed as an animation."""

from __future__ import annotations

import argparse
from pathlib import Path

from pastil.cli._common import (
    command,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``pastil render``: its options."""
    render = command(sub, "render",
                     "Kinematic, from the joint positions the file logged (schema 3 on); needs no display. Writes a "
                     "GIF, or an MP4 where imageio-ffmpeg is installed; prints the file written.")
    render.add_argument("file", type=Path, help="a run file")
    render.add_argument("--round", type=int, metavar="N",
                        help="the round of nc or corr, and of --compare's left panel: 0 for the first (default: 0)")
    render.add_argument("--execution", help="nc (the round's execution without the teacher), corr (with it) or "
                                            "final (default: nc)")
    render.add_argument("--compare", action="store_true",
                        help="the round's xi_nc (round 0 unless --round) beside the final execution, in one animation")
    render.add_argument("--out", dest="output", type=Path, metavar="PATH",
                        help="a .gif or .mp4 file (default: beside FILE, named <stem>_round000_nc.gif, "
                             "<stem>_final.gif or <stem>_compare.gif)")
    render.set_defaults(func=main)



def main(args: argparse.Namespace) -> int:
    from pastil.gui.replay import render

    print(render(args.file, execution=args.execution, round_index=args.round, compare=args.compare,
                 out=args.output))
    return 0
