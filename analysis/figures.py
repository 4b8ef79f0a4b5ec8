"""Every figure the given run files support: set-ups (chapter 4, Fig. 3.1) and learning results (chapter 5,
Appendix H). The studies' figures (Appendices A-D) are drawn by the studies from their own files."""

from __future__ import annotations

from pathlib import Path

from analysis import geometry, learning


def all_figures(paths, out_dir: Path) -> list[Path]:
    """Draw every figure these run files support into ``out_dir``; return the files written."""
    paths = [Path(p) for p in paths]
    return geometry.all_figures(paths, out_dir) + learning.all_figures(paths, out_dir)
