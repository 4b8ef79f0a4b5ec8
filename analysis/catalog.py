"""What the reproduction promises: every thesis figure and table it regenerates, where each comes from, and the
file it is written to. The gallery of the documentation is printed from this list, and the tests check that a
reproduction writes exactly these files. Beside them the reproduction animates a few runs (:data:`REPLAYS`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Entry:
    """Thesis figures drawn by one piece of the analysis.

    Attributes
    ----------
    numbers : tuple of str
        Thesis figure numbers, e.g. ``"5.1"`` or ``"H.15"``.
    shows : str
        What the figures show.
    module : str
        The analysis module (and function) that draws them.
    source : str
        ``"runs"`` for figures drawn from run files (``pastil figures``), else the name of the study
        (``pastil study NAME``) whose file they are drawn from.
    """

    numbers: tuple[str, ...]
    shows: str
    module: str
    source: str = "runs"


def _numbers(prefix: str, first: int, last: int) -> tuple[str, ...]:
    return tuple(f"{prefix}.{i}" for i in range(first, last + 1))


#: The thesis's figures that the reproduction regenerates, grouped by what draws them, in the gallery's order.
GALLERY: tuple[Entry, ...] = (
    Entry(("1.1", "4.1", "4.4", "4.6"), "the scenes, rendered with PyBullet's camera", "analysis/scene_figures.py",
          "scenes"),
    Entry(("3.1",), "ξ_ref, ξ_nc and ξ_corr of one round", "analysis/geometry.py (correction_triple)"),
    Entry(("3.3", "3.4"), "the segments of a correction", "analysis/rule_figures.py (fig_3_3, fig_3_4)", "rules"),
    Entry(("3.5",), "PASTIL's rules (Table 3.1)", "analysis/rule_figures.py (fig_3_5)", "rules"),
    Entry(("3.6", "3.7", "D.1", "D.2", "D.3"), "HA-PASTIL's rules (Table 3.2) after each previous segment",
          "analysis/rule_figures.py", "rules"),
    Entry(("4.2", "4.7", "4.8", "4.9"), "top-view schematics of Push and Policy Reuse Push from the task geometry",
          "analysis/geometry.py (schematics)"),
    Entry(("4.3", "4.5", "4.10"), "the initial reference of Push, Lift, Reuse",
          "analysis/geometry.py (initial_trajectories)"),
    Entry(("5.1", "5.2", "5.5", "5.6", "5.9", "5.10", "5.15", "5.16", "5.19", "H.8"),
          "learned trajectory and stiffness, mean ± sd over seeds, with the recorded events",
          "analysis/learning.py (learned_policies)"),
    Entry(("5.3", "5.7", "5.11", "5.12", "5.17", "5.20") + _numbers("H", 1, 6) + _numbers("H", 9, 15),
          "weighted cost components per round, mean over seeds (H.15: of mean-var's corrected executions)",
          "analysis/learning.py (cost_breakdowns)"),
    Entry(("5.4", "5.8", "5.13", "5.14", "5.18", "5.21", "H.7"),
          "total cost per round, learners or variants compared, mean ± sd over seeds",
          "analysis/learning.py (comparisons)"),
    Entry(("5.22",), "the learned Reuse trajectory with constant and learned stiffness",
          "analysis/learning.py (constant_stiffness_executions)"),
    Entry(_numbers("A", 1, 5), "DMP weight increments and their effect", "analysis/increment_figures.py",
          "dmp-increments"),
    Entry(("B.1",), "repeatability: 20 executions of one trajectory", "analysis/controller_figures.py",
          "repeatability"),
    Entry(("B.2",), "response to an impulse along X", "analysis/controller_figures.py", "impulse"),
    Entry(("B.3",), "executions driven by the PD oracle", "analysis/controller_figures.py", "oracle"),
    Entry(("C.3", "C.4"), "deviation against held force for each stiffness", "analysis/controller_figures.py",
          "interaction-forces"),
)

#: Every figure number the reproduction regenerates, in gallery order.
FIGURES: tuple[str, ...] = tuple(n for entry in GALLERY for n in entry.numbers)
#: Tables 5.1-5.3 (final cost against HA-PASTIL) and 5.4 (cost breakdown at three stiffnesses).
TABLES: tuple[str, ...] = ("5.1", "5.2", "5.3", "5.4")


#: The tasks of which ``pastil reproduce`` animates one run of ours (:data:`REPLAY_RUN`): round 0's ξ_nc beside the
#: final execution (``pastil render --compare``), into :func:`replay_file`. They are replayed with the simulator's
#: camera, which the analysis never runs, so they are not among :func:`expected_files`, which ``pastil figures``
#: redraws from the files alone.
REPLAYS: tuple[str, ...] = ("push", "lift", "reuse")
#: The run each replay shows: (learner, variant, seed).
REPLAY_RUN = ("ha-pastil", "default", 0)


def replay_file(out: Path, task: str) -> Path:
    """Where the reproduction in ``out`` writes its animation of ``task``: ``figures/replay_<task>.gif``."""
    return Path(out) / "figures" / f"replay_{task}.gif"


def stem(number: str, kind: str = "fig") -> str:
    """The file name of a figure or table without suffix: ``stem("5.1") == "fig_5_1"``."""
    return f"{kind}_{number.replace('.', '_')}"


def expected_files(out: Path) -> list[Path]:
    """Every file :func:`pastil.experiments.reproduce.reproduce` promises under ``out``: figures as PNG and PDF (run
    figures in ``figures/``, the studies' in ``studies/figures/``), tables and the claims' scorecard as CSV and Markdown
    in ``tables/``."""
    out = Path(out)
    files = []
    for entry in GALLERY:
        folder = out / "figures" if entry.source == "runs" else out / "studies" / "figures"
        files += [folder / f"{stem(n)}.{ext}" for n in entry.numbers for ext in ("png", "pdf")]
    files += [out / "tables" / f"{name}.{ext}" for name in (*(stem(n, "table") for n in TABLES), "scorecard")
              for ext in ("csv", "md")]
    return files
