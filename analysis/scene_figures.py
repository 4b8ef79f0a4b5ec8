"""Figs. 1.1, 4.1, 4.4 and 4.6 from the rendered images in ``scenes.h5``."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from analysis import style
from pastil.dataset import read_study

CAPTIONS = {
    "fig_1_1": "The simulated Panda at the start of the Push task",
    "fig_4_1": "Push: the cube must go off the table toward +Y while its mass changes",
    "fig_4_4": "Lift: the box must stay at Z = 0.45 m while its mass changes",
    "fig_4_6": "Policy Reuse Push: first the +Y cube, then the teacher wants the -Y cube",
}


def all_figures(path: Path, out_dir: Path) -> list[Path]:
    """One figure per stored view."""
    style.setup()
    written = []
    views = read_study(path).arrays
    for name in sorted(views):
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        ax.imshow(views[name])
        ax.set_axis_off()
        ax.set_title(CAPTIONS.get(name, name), fontsize=9)
        fig.tight_layout()
        written += style.save(fig, out_dir, name)
    return written
