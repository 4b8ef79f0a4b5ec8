"""The thesis's appendix studies, each a module with ``run(out_dir, *, seed, gui, force) -> Path`` (and ``setup``, a
:class:`pastil.studies.setup.StudySetup` of an engine and a profile, for those of :data:`SIMULATED`).

Each study simulates (or computes) and writes one HDF5 file ``<out_dir>/<name>.h5`` through
:func:`pastil.dataset.write_study`; it draws nothing. The figures are drawn from that file alone by
:func:`analysis.figures.study_figures`, which the command line and ``pastil reproduce`` call, so the layers only
point down. Modules are imported only when their study runs, so the command line starts fast and a study's
dependencies stay its own.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from pastil.errors import ConfigError
from pastil.sim.engines import DEFAULT_ENGINE, check_gui_engine
from pastil.studies.setup import DEFAULT_PROFILE, StudySetup

#: Study name on the command line -> (module, what it reproduces). Longest first: a pool of few workers
#: (``pastil reproduce``) then runs the interaction forces (140 trials of 3 s, about a minute) on one worker while
#: the others fill the rest, instead of starting it last.
STUDIES: dict[str, tuple[str, str]] = {
    "interaction-forces": (
        "pastil.studies.interaction_forces",
        "Appendix C, Figs. C.3-C.4: deviation under a held force vs stiffness",
    ),
    "repeatability": ("pastil.studies.repeatability", "Appendix B.1.1, Fig. B.1: 20 executions of one trajectory"),
    "impulse": ("pastil.studies.impulse", "Appendix B.1.2, Fig. B.2: a 500 N, 0.05 s impulse along X"),
    "oracle": ("pastil.studies.oracle", "Appendix B.2, Fig. B.3: a PD oracle toward [0.6, 0, 0.45]"),
    "dmp-increments": ("pastil.studies.dmp_increments", "Appendix A, Figs. A.1-A.5: DMP weight increments"),
    "rules": ("pastil.studies.rules", "Figs. 3.3-3.7 and D.1-D.3: segmentation and rule dependency plots"),
    "scenes": ("pastil.studies.scenes", "Figs. 1.1, 4.1, 4.4, 4.6: the tasks' scenes rendered by PyBullet's camera"),
}
#: The studies that simulate the arm, in the engine and under the profile they are given
#: (:class:`pastil.studies.setup.StudySetup`). Of the others, ``scenes`` draws with PyBullet's camera, and
#: ``dmp-increments`` and ``rules`` simulate nothing (dmp-increments computes both profiles' DMP formulations).
SIMULATED = ("interaction-forces", "repeatability", "impulse", "oracle")


def run_study(name: str, out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False,
              engine: str = DEFAULT_ENGINE, profile: str = DEFAULT_PROFILE) -> Path:
    """Run the study called ``name`` (in ``engine`` and under ``profile``'s law and robot, for one of
    :data:`SIMULATED`); return the file it wrote, ``<out_dir>/<name>.h5``.

    With ``gui``, its worlds are built in the process's one study window; a person closing that window stops the
    study with :class:`pastil.errors.PastilError` (one line, nothing written), as it stops a watched run. Another
    engine than the default is refused in one line, before anything runs, by a study outside :data:`SIMULATED` and
    with ``gui`` (the window is PyBullet's); so is another profile than the default.
    """
    from pastil.run import check_seed

    if name not in STUDIES:
        raise ConfigError(f"unknown study {name!r}; expected one of: {', '.join(sorted(STUDIES))}")
    check_seed(seed)  # numpy's own refusal of a negative seed would name no option
    setup = StudySetup(engine, profile)  # refuses an unknown engine or profile
    if gui:
        check_gui_engine(engine, "--gui")
    for option, value, default in (("engine", engine, DEFAULT_ENGINE), ("profile", profile, DEFAULT_PROFILE)):
        if name not in SIMULATED and value != default:
            raise ConfigError(f"the study {name} takes no {option} ({option}={value}); the studies that simulate the "
                              f"arm: {', '.join(SIMULATED)}")
    # the other studies' files stay as they were: they depend on no engine and no profile
    setup_kw = {"setup": setup} if name in SIMULATED else {}
    module = importlib.import_module(STUDIES[name][0])
    if not gui:
        return module.run(Path(out_dir), seed=seed, gui=False, force=force, **setup_kw)
    # watched: the simulator is imported here only, so that a headless study keeps its dependencies its own
    from pastil.errors import PastilError
    from pastil.sim.world import SimulatorError
    from pastil.studies.repeatability import study_window_closed

    try:
        return module.run(Path(out_dir), seed=seed, gui=True, force=force, **setup_kw)
    except SimulatorError:  # PyBullet's at every call once a person closed the window; else a bug to see
        if not study_window_closed():
            raise
        raise PastilError(f"the window was closed before the end of the study {name}; nothing written") from None

