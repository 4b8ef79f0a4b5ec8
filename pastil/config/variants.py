"""Named variants of a run (the ablations of section 5.3.3) and the default number of rounds per task.

Kept apart from :mod:`pastil.run` so the command line can list them without loading the simulator.
"""

from __future__ import annotations

from typing import Any

#: Default number of rounds per task (Push and Lift converge within about 5 in the thesis; Reuse needs 15).
DEFAULT_ROUNDS = {"push": 10, "lift": 10, "reuse": 15}

#: The ablations of section 5.3.3 as configuration overrides applied before the user's.
VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "high-initial-stiffness": {"policy.initial_stiffness_n_per_m": 1000.0},
    "no-stiffness-learning": {"policy.initial_stiffness_n_per_m": 100.0, "policy.learn_stiffness": False},
    "constant-stiffness-eval": {"constant_stiffness_evaluations_n_per_m": (50.0, 1500.0)},
}
