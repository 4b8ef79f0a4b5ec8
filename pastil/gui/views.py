"""What a person is shown of an execution, in world coordinates: each task's camera (its own ``camera_view``), the
stiffness axes and the force arrow. One definition for the two places that show them: the replays of
:mod:`pastil.gui.replay` (drawn by Pillow) and the live GUI of :mod:`pastil.gui.viewer` (drawn by PyBullet's debug
lines). Numpy, and the task registry for the cameras.

- The stiffness: three axes through the end effector along world X, Y and Z, longer and redder the stiffer, on a
  log scale from green at the run's lower stiffness bound to red at its upper one (the thesis's Appendix G.5
  coloured its spheres from green to red).
- The teacher's force on the end effector: an arrow of :data:`FORCE_M_PER_N`, at most :data:`FORCE_MAX_M` long.
"""

from __future__ import annotations

import numpy as np

from pastil.tasks import TASKS
from pastil.tasks.base import DEFAULT_CAMERA_VIEW, CameraView

__all__ = ["task_view", "stiffness_axes", "force_tips"]

#: Length of the force arrow per newton, m: the oracles' corrections are mostly a few newtons.
FORCE_M_PER_N = 0.01
#: The longest force arrow, m.
FORCE_MAX_M = 0.25
#: Half-length of a stiffness axis at the run's lower and upper stiffness bound, m.
AXIS_HALF_M = (0.03, 0.15)

REFERENCE_RGB = (30, 60, 200)
PATH_RGB = (255, 140, 0)
FORCE_RGB = (220, 0, 220)
SOFT_RGB, STIFF_RGB = np.array([0, 190, 0]), np.array([230, 0, 0])


def task_view(task_name: str) -> CameraView:
    """The camera of a registered task, a plugin's too: its class's ``camera_view``
    (:attr:`pastil.tasks.base.Task.camera_view`), else :data:`pastil.tasks.base.DEFAULT_CAMERA_VIEW`: (target m,
    distance m, yaw deg, pitch deg)."""
    # the class's, by name: the viewer and the teaching session know the task by its name alone
    task_class = TASKS[task_name][0] if task_name in TASKS else None
    return getattr(task_class, "camera_view", DEFAULT_CAMERA_VIEW)


def stiffness_axes(position_m: np.ndarray, stiffness: np.ndarray, bounds: tuple[float, float]):
    """The stiffness axes of end-effector positions ``position_m`` (T, 3) m under ``stiffness`` (T, 3) N/m: world
    end points (T, 3 axes, 2 ends, 3) m and colours (T, 3, 3) uint8 RGB, spanning ``bounds`` (N/m)."""
    lo, hi = bounds
    # on a log scale: the bounds span two decades, and a learned profile mostly stays in the lowest
    share = np.clip(np.log(stiffness / lo) / np.log(hi / lo), 0.0, 1.0)  # (T, 3)
    half = AXIS_HALF_M[0] + (AXIS_HALF_M[1] - AXIS_HALF_M[0]) * share
    offsets = half[:, :, None] * np.eye(3)[None]  # (T, axis, xyz)
    ends = position_m[:, None, None, :] + np.stack([-offsets, offsets], axis=2)
    colours = np.rint(SOFT_RGB + share[..., None] * (STIFF_RGB - SOFT_RGB)).astype(np.uint8)
    return ends, colours


def force_tips(position_m: np.ndarray, force_n: np.ndarray) -> np.ndarray:
    """The tips (T, 3) m of the force arrows from ``position_m`` (T, 3) m for forces ``force_n`` (T, 3) N."""
    magnitude = np.linalg.norm(force_n, axis=1)
    scale = np.minimum(FORCE_M_PER_N, FORCE_MAX_M / np.maximum(magnitude, 1e-9))
    return position_m + scale[:, None] * force_n
