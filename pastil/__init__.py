"""pastil: Position And Stiffness Teaching with Interactive Learning, reproduced in PyBullet.

Layers, from the ground up (each imports only from layers below it):

- ``pastil.policy``, ``pastil.learning``: DMPs, stiffness profiles, segmentation and update rules (pure numpy).
- ``pastil.sim``: the only code that calls PyBullet (``world``), and the impedance control law (pure).
- ``pastil.episode``: one execution of a reference under impedance control, with optional external forces.
- ``pastil.tasks``: the thesis's tasks, their oracles and costs.
- ``pastil.studies``: the appendix studies; ``pastil.bench``: the benchmark; ``pastil.cli``: the command line.

Importing pastil changes nothing around it: no environment variable, no matplotlib backend, no warning filter
(the command line sets those for its own process; see :mod:`pastil._util.threads`).
"""

__version__ = "0.1.0"
