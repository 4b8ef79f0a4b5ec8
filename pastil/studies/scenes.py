"""Figs. 1.1, 4.1, 4.4 and 4.6: each task's scene, rendered by PyBullet's camera at its start.

The images are written to ``scenes.h5`` (one uint8 dataset per view) and drawn from that file by
:mod:`analysis.scene_figures`, like every other figure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pastil.dataset import write_study
from pastil.sim.world import World
from pastil.tasks import make_task

SCHEMA_VERSION = 1

#: Figure -> (task, camera target m, distance m, yaw deg, pitch deg).
VIEWS = {
    "fig_1_1": ("push", (0.45, 0.0, 0.35), 1.6, 50.0, -30.0),
    "fig_4_1": ("push", (0.6, 0.0, 0.4), 1.5, 90.0, -35.0),
    "fig_4_4": ("lift", (0.45, 0.0, 0.35), 1.3, 0.0, -25.0),
    "fig_4_6": ("reuse", (0.6, 0.0, 0.4), 1.5, 90.0, -35.0),
}


def render_all(width: int = 640, height: int = 480, seed: int = 0) -> dict[str, np.ndarray]:
    """One image per view, each of its task's scene in a fresh world at the start configuration."""
    images = {}
    for name, (task_name, target, distance, yaw, pitch) in VIEWS.items():
        task = make_task(task_name)
        with World(visuals=True) as world:
            task.build(world, task.draw(np.random.default_rng(seed)))
            images[name] = world.render(target, distance, yaw, pitch, width, height)
    return images


def run(out_dir: Path, *, seed: int = 0, gui: bool = False, force: bool = False) -> Path:
    """Write ``<out_dir>/scenes.h5`` (drawn as the four figures); return its path."""
    config = {"study": "scenes", "seed": seed, "views": {k: list(map(str, v)) for k, v in VIEWS.items()}}
    return write_study(Path(out_dir) / "scenes.h5", config, render_all(seed=seed), schema_version=SCHEMA_VERSION,
                       force=force, compress=True)
