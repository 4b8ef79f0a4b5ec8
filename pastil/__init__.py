"""pastil: Position And Stiffness Teaching with Interactive Learning, reproduced in PyBullet.

Layers, from the ground up (each imports only from layers below it):

- ``pastil.policy``, ``pastil.learning``: DMPs, stiffness profiles, segmentation and update rules (pure numpy).
- ``pastil.sim``: the only code that calls PyBullet (``world``), and the impedance control law (pure).
- ``pastil.episode``: one execution of a reference under impedance control, with optional external forces.
- ``pastil.tasks``: the thesis's tasks, their oracles and costs.
- ``pastil.studies``: the appendix studies; ``pastil.bench``: the benchmark; ``pastil.cli``: the command line.
"""

import os as _os

# The math here is thousands of tiny matrix products; BLAS worker threads only add contention (measured 10x
# slower on a shared 2-core machine), and sweeps parallelise over processes instead. Set before numpy loads;
# a user's explicit setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
