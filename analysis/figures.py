"""Every figure the given files support: set-ups (chapter 4, Fig. 3.1) and learning results (chapter 5,
Appendix H) from run files, and the appendix studies' figures (Figs. 1.1, 3.3-3.7, 4.1, 4.4, 4.6, Appendices A-D)
from study files, each drawn from its file alone (the studies write their files and draw nothing)."""

from __future__ import annotations

from pathlib import Path

from analysis import controller, dmp, geometry, learning, push_turn, rules, scenes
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
    "repeatability": controller.fig_B_1,
    "impulse": controller.fig_B_2,
    "oracle": controller.fig_B_3,
    "interaction-forces": _each(controller.fig_C_3, controller.fig_C_4),
    "dmp-increments": _each(dmp.fig_A_1, dmp.fig_A_2, dmp.fig_A_3, dmp.fig_A_4, dmp.fig_A_5),
    "rules": _each(rules.fig_3_3, rules.fig_3_4, rules.fig_3_5, rules.fig_3_6, rules.fig_3_7,
                   rules.fig_D_1, rules.fig_D_2, rules.fig_D_3),
    "scenes": scenes.all_figures,
}


def study_figures(path: Path, out_dir: Path) -> list[Path]:
    """Draw the figures of one study file into ``out_dir``; return the files written.

    Raises
    ------
    pastil.errors.DataFileError
        ``path`` is not a complete pastil study file (each figure function then checks its study's schema).
    """
    return STUDY_FIGURES[study_name(path)](Path(path), Path(out_dir))
