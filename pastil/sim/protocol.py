"""What an engine gives the rest of pastil: the :class:`World` protocol and the :class:`RobotState` it reads.

Two engines follow it: :class:`pastil.sim.world.World` (PyBullet, the reference engine of the package and of every
table) and :class:`pastil.sim.mujoco_world.MujocoWorld` (MuJoCo, a second engine and a factor). The protocol is
the surface that the tasks, the episode loop, the studies and the bench call, and nothing more; what only the GUI,
the replays and the camera use (``end_effector_position``, ``end_effector_force_n``, ``reset_joints``,
``place_body``, ``camera``, ``image``, ``render``, ``GuiWindow``) stays on the PyBullet world, which those callers
build themselves: a replay reads the logged joint positions, so it draws any engine's file.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np


class RobotState(NamedTuple):
    """Robot state and model at one instant (arrays, SI units, world frame).

    Attributes
    ----------
    q, dq : (7,) joint positions (rad) and velocities (rad/s) of the arm.
    ee_pos : (3,) position of the control frame (``panda_grasptarget``), m.
    ee_quat : (4,) its orientation, xyzw.
    ee_twist : (6,) its linear (m/s) and angular (rad/s) velocity, J q̇.
    jacobian : (6, 7) geometric Jacobian of the control frame, linear rows first.
    mass_matrix : (7, 7) joint-space inertia M(q), or None if not requested.
    bias : (7,) gravity + Coriolis/centrifugal torques, inverse dynamics at q̈ = 0, N·m.
    q9 : (9,) all nine movable DOFs: the arm's joints (rad; ``q`` is a view of them), then the two fingers (m).
    """

    q: np.ndarray
    dq: np.ndarray
    ee_pos: np.ndarray
    ee_quat: np.ndarray
    ee_twist: np.ndarray
    jacobian: np.ndarray
    mass_matrix: np.ndarray | None
    bias: np.ndarray
    q9: np.ndarray


class World(Protocol):
    """A simulated Panda with a fixed base at the origin, a floor at z = 0 and the boxes a task adds.

    Who calls what (the whole surface; everything else is engine-specific):

    - the episode loop (:func:`pastil.episode.execute`): ``dt_s``, ``state``, ``step``,
      ``apply_end_effector_force``, ``body_position`` (the tracked bodies);
    - the tasks (:mod:`pastil.tasks`): ``add_box``, ``attach_to_end_effector`` (Lift), ``inverse_kinematics`` and
      ``reset_arm`` (the start configuration), and from their watchers ``in_contact`` with ``robot``, ``set_mass``
      and ``body_position``;
    - the studies (:mod:`pastil.studies`): ``inverse_kinematics``, ``reset_arm``, ``state``, and the episode loop;
    - the bench (:mod:`pastil.bench`): ``add_box``, ``reset_arm``, ``state``, ``step``, ``in_contact``, ``robot``;
    - the run (:func:`pastil.run.execute_task`): a world per execution, closed by its context manager.

    A body is named by the int the engine returns from :meth:`add_box`; ``robot`` is the Panda's.
    """

    #: Physics and control period, s.
    dt_s: float
    #: The robot's body id, for :meth:`in_contact`.
    robot: int

    def close(self) -> None:
        """Release the engine (idempotent)."""

    def __enter__(self) -> "World": ...

    def __exit__(self, *exc) -> None: ...

    def add_box(self, half_extents_m, position_m, mass_kg: float, rgba=(0.8, 0.5, 0.2, 1.0), fixed: bool = False,
                lateral_friction: float | None = None) -> int:
        """Add a box (static if ``fixed`` or massless); return its body id."""

    def set_mass(self, body: int, mass_kg: float) -> None:
        """Change a body's mass, kg."""

    def body_position(self, body: int) -> np.ndarray:
        """Base position of a body, (3,) m."""

    def attach_to_end_effector(self, body: int) -> int:
        """Weld ``body`` to the control frame at their current relative pose; return the weld's id."""

    def in_contact(self, body_a: int, body_b: int) -> bool:
        """Whether the two bodies touch after the last step."""

    def reset_arm(self, q7) -> None:
        """Teleport the arm to ``q7`` (7,) rad at rest, the fingers at their held width; no step is taken."""

    def inverse_kinematics(self, pos, quat_xyzw, rest_q7) -> np.ndarray:
        """Joint positions (7,) placing the control frame at ``pos``/``quat_xyzw``, near ``rest_q7``; the arm's
        state is left as it was."""

    def state(self, mass_matrix: bool = True) -> RobotState:
        """The robot's state and model now (M only if ``mass_matrix``)."""

    def apply_end_effector_force(self, f_world_n) -> None:
        """Apply ``f_world_n`` (3,) N at the control frame, world frame, at every step until changed (None
        clears)."""

    def step(self, tau7) -> None:
        """Command arm torques ``tau7`` (7,) N·m for one step, apply the end-effector force, advance ``dt_s``."""
