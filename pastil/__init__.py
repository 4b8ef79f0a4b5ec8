"""pastil: Position And Stiffness Teaching with Interactive Learning, reproduced in PyBullet.

Floors, from the ground up (each imports only from floors below it; ``.importlinter`` is the checked list):

- ``pastil.errors``, ``pastil._util`` (writing files, progress, threads), ``pastil.plugins``: the ground.
- ``pastil.policy``, ``pastil.learning``, ``pastil.sim``: DMPs, stiffness, segmentation and rules (pure numpy);
  the only code that calls PyBullet (``sim.world``) and the impedance law with its ``ControllerConfig`` (pure).
- ``pastil.episode``, ``pastil.tasks``, ``pastil.teachers``, ``pastil.records``: one execution under impedance
  control, the thesis's tasks, the teachers, the in-memory records.
- ``pastil.config``: configuration as frozen dataclasses, a run's resolved configuration, profiles and variants.
- ``pastil.dataset``: the public face of the files (``pastil.io`` behind it is private).
- ``pastil.run``: Algorithm 1; ``pastil.checks``: the conformance checkers.
- ``pastil.gui``, ``pastil.studies``: what a person sees and does; the appendix studies.
- ``pastil.experiments``: sweeps, the tuning, the attribution (below ``analysis``, which reads their grids), and
  the reproduction (above it: it draws).
- ``pastil.bench``: the benchmark; ``pastil.cli``: the command line.

Importing pastil changes nothing around it: no environment variable, no matplotlib backend, no warning filter
(the command line sets those for its own process; see :mod:`pastil._util.threads`). It only lets the module paths
of before the packages by layer import, with a DeprecationWarning, until pastil 0.2 (:mod:`pastil._util.moved`).
"""

from pastil._util.moved import install as _install_old_paths

__version__ = "0.1.0"

_install_old_paths()
