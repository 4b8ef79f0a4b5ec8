"""One look for every figure, and a byte-stable save as PNG and PDF."""

from __future__ import annotations

import io
from pathlib import Path

# No backend is chosen here: a notebook keeps its inline plots; the command line picks Agg for its own process.
import matplotlib.pyplot as plt
import seaborn as sns

from pastil._util.writing import write_file

#: Names of the six Cartesian DOFs, in the order of every (T, 6) array.
DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")


def setup() -> None:
    """Seaborn's paper style, TrueType fonts embedded in PDFs, fixed hash salt for byte-stable SVG/PDF."""
    sns.set_theme(context="paper", style="whitegrid")
    plt.rcParams.update({"pdf.fonttype": 42, "ps.fonttype": 42, "svg.hashsalt": "pastil", "figure.dpi": 100})


def save(fig: "plt.Figure", out_dir: Path, name: str) -> list[Path]:
    """Save ``fig`` as ``<out_dir>/<name>.png`` and ``.pdf`` without timestamps; close it; return both paths."""
    out_dir = Path(out_dir)
    paths = [out_dir / f"{name}.png", out_dir / f"{name}.pdf"]
    try:
        for path, options in zip(paths, ({"dpi": 150, "metadata": {"Software": None}},
                                         {"metadata": {"CreationDate": None, "ModDate": None, "Producer": None,
                                                       "Creator": None}})):
            drawn = io.BytesIO()  # drawn in memory, written by the one writer of every file (pastil._util.writing)
            fig.savefig(drawn, format=path.suffix[1:], **options)
            write_file(path, drawn.getvalue())
    finally:
        plt.close(fig)
    return paths
