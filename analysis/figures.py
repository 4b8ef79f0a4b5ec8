"""Every figure the given files support: set-ups (chapter 4, Fig. 3.1) and learning results (chapter 5,
Appendix H) from run files, and the appendix studies' figures (Figs. 1.1, 3.3-3.7, 4.1, 4.4, 4.6, Appendices A-D)
from study files, each drawn from its file alone (the studies write their files and draw nothing)."""

from __future__ import annotations

from pathlib import Path

from analysis import controller_figures, geometry, increment_figures, learning, push_turn, rule_figures, scene_figures
from pastil.dataset import check_one_configuration, study_name


def all_figures(paths, out_dir: Path) -> list[Path]:
    """Draw every figure these run files support into ``out_dir``; return the files written (with the Push-turn
    analysis beyond the thesis's figures: :mod:`analysis.push_turn`, its figure and table).

    Raises
    ------
    pastil.errors.DataFileError
        The files mix configurations or repeat a seed (:func:`pastil.dataset.check_one_configuration`): a figure's
        mean over seeds is of one configuration.
    """
    paths = [Path(p) for p in paths]
    check_one_configuration(paths)
    return (geometry.all_figures(paths, out_dir) + learning.all_figures(paths, out_dir)
            + push_turn.fig_push_turn(paths, out_dir) + push_turn.write_turn_table(paths, out_dir))


def _each(*draws):
    def draw(path: Path, out_dir: Path) -> list[Path]:
        return [p for fn in draws for p in fn(path, out_dir)]
    return draw


#: Study name (``pastil study NAME``) -> what draws its figures from its file.
STUDY_FIGURES = {
    "repeatability": controller_figures.fig_B_1,
    "impulse": controller_figures.fig_B_2,
    "oracle": controller_figures.fig_B_3,
    "interaction-forces": _each(controller_figures.fig_C_3, controller_figures.fig_C_4),
    "dmp-increments": _each(increment_figures.fig_A_1, increment_figures.fig_A_2, increment_figures.fig_A_3,
                            increment_figures.fig_A_4, increment_figures.fig_A_5),
    "rules": _each(rule_figures.fig_3_3, rule_figures.fig_3_4, rule_figures.fig_3_5, rule_figures.fig_3_6,
                   rule_figures.fig_3_7, rule_figures.fig_D_1, rule_figures.fig_D_2, rule_figures.fig_D_3),
    "scenes": scene_figures.all_figures,
}


def study_figures(path: Path, out_dir: Path) -> list[Path]:
    """Draw the figures of one study file into ``out_dir``; return the files written.

    Raises
    ------
    pastil.errors.DataFileError
        ``path`` is not a complete pastil study file (each figure function then checks its study's schema).
    """
    return STUDY_FIGURES[study_name(path)](Path(path), Path(out_dir))
