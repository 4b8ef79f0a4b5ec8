"""What a task is: a scene built into a fresh world, an initial demonstration, an oracle, events and a cost.

A task never steps the simulation itself: :func:`pastil.episode.execute` does, calling the scene's ``on_step``
after every control step so the task can change a mass or note that a contact began.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from pastil.errors import ConfigError
from pastil.policy import PolicyConfig
from pastil.policy.demonstrations import circle_arc
from pastil.sim import panda
from pastil.sim.protocol import World
from pastil.sim.rotations import quat_from_rotvec, quat_multiply

#: A correction force on the end effector: (t_s, position_m (3,), velocity_m_per_s (3,)) -> force_n (3,).
Oracle = Callable[[float, np.ndarray, np.ndarray], np.ndarray]

#: Forward tilt of the gripper from straight down, rad (about world Y). Straight down, the thesis's poses at
#: X = 0.7-0.75 m, Z = 0.5 m are 4 cm beyond the Panda's reach (the wrist sits 0.21 m above the grasp point);
#: tilted 0.4 rad forward, every start and end pose of the three tasks is reached exactly.
GRIPPER_TILT_RAD = 0.4

#: Orientation the thesis's tasks hold (xyzw): the gripper pointing down (:data:`pastil.sim.panda.GRIPPER_DOWN_XYZW`,
#: Rx(pi)), turned a quarter about Z so its fingers open along world X and the hand's narrow side faces the boxes
#: it pushes along Y, and tilted forward by ``GRIPPER_TILT_RAD``: Ry(-tilt) Rz(pi/2) Rx(pi). The quarter turn is
#: written with sqrt(0.5) for both of its components, as the orientation has always been computed.
Q_GRIPPER_DOWN = tuple(quat_multiply(quat_from_rotvec([0.0, -GRIPPER_TILT_RAD, 0.0]),
                                     quat_multiply([0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)], panda.GRIPPER_DOWN_XYZW)))


#: A camera, as :meth:`pastil.sim.world.World.camera` takes it: (target m, distance m, yaw deg, pitch deg).
CameraView = tuple[tuple[float, float, float], float, float, float]

#: The camera of a task that declares none (:attr:`Task.camera_view`): the workspace in front of the robot.
DEFAULT_CAMERA_VIEW: CameraView = ((0.5, 0.0, 0.4), 1.3, 60.0, -30.0)


#: A ready posture of the Panda (rad) that seeds the inverse kinematics of every start configuration.
REST_Q = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def place_end_effector(world: World, position_m, quat_xyzw) -> np.ndarray:
    """Put the arm, at rest, in the joint configuration whose end effector is at the given pose; return it."""
    q = world.inverse_kinematics(np.asarray(position_m, float), np.asarray(quat_xyzw, float), np.asarray(REST_Q))
    world.reset_arm(q)
    return q


@dataclass
class Scene:
    """The bodies of one episode, what watches them, and the events seen while it ran.

    Attributes
    ----------
    bodies : dict of str to int
        Body ids whose positions the episode tracks (name -> id); a run stores those not among the task's
        ``static_bodies``.
    watchers : list of callable
        Each ``watcher(k, t_s, world, events)`` is called after every control step, in order.
    events : list of (str, float)
        ``(name, time_s)`` in the order they happened.
    """

    bodies: dict[str, int]
    watchers: list[Callable[[int, float, World, list], None]] = field(default_factory=list)
    events: list[tuple[str, float]] = field(default_factory=list)

    def on_step(self, k: int, t_s: float, world: World) -> None:
        """What :func:`pastil.episode.execute` calls after control step ``k``."""
        for watch in self.watchers:
            watch(k, t_s, world, self.events)


class ContactWatcher:
    """Notes when contact between the robot and a body begins and ends (``contact_start``/``contact_end``)."""

    def __init__(self, body: int, every_steps: int = 10):
        self.body = body
        self.every_steps = every_steps
        self.touching = False

    def __call__(self, k: int, t_s: float, world: World, events: list) -> None:
        if k % self.every_steps:
            return
        touching = world.in_contact(world.robot, self.body)
        if touching != self.touching:
            events.append(("contact_start" if touching else "contact_end", t_s))
            self.touching = touching


class MassChange:
    """Sets a body's mass once, at the first step where ``condition(t_s, world)`` holds (``mass_change``)."""

    def __init__(self, body: int, mass_kg: float, condition: Callable[[float, World], bool]):
        self.body = body
        self.mass_kg = mass_kg
        self.condition = condition
        self.done = False

    def __call__(self, k: int, t_s: float, world: World, events: list) -> None:
        if not self.done and self.condition(t_s, world):
            world.set_mass(self.body, self.mass_kg)
            events.append(("mass_change", t_s))
            self.done = True


class Task(Protocol):
    """The protocol every registered task follows (see :mod:`pastil.tasks.push` for the smallest example)."""

    name: str
    config: Any
    #: The cost components that ``config.cost_weights`` weigh, in its order (:func:`named_weights`).
    weight_names: tuple[str, ...]
    #: Inclusive range of each cost component, by name; the conformance test checks them.
    cost_ranges: dict[str, tuple[float, float]]
    #: The orientation the gripper holds through every execution (xyzw): the controller's nominal orientation.
    nominal_orientation_xyzw: tuple[float, float, float, float]
    #: Names in the scene's ``bodies`` that never move (a table): tracked, but not stored with the run.
    static_bodies: tuple[str, ...]
    #: Optional, a class attribute: where a person watches it from in replays (``pastil render``), ``--gui`` and
    #: ``pastil teach`` (:data:`CameraView`); a task without one is seen from :data:`DEFAULT_CAMERA_VIEW`.
    camera_view: CameraView

    def demonstration(self, rate_hz: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
        """The initial demonstration: times (T,) from 0 at ``rate_hz`` and poses (T, 6)."""

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """The random quantities of one round (drawn once, used by both executions of the round)."""

    def build(self, world: World, draws: dict[str, float]) -> Scene:
        """Add the task's bodies to a fresh world and put the arm at its start configuration."""

    def oracle(self, round_index: int) -> Oracle:
        """The teacher's correction force for a round."""

    def cost(self, t_s: np.ndarray, pose: np.ndarray, stiffness: np.ndarray, bodies: dict[str, np.ndarray], *,
             stiffness_max_n_per_m: float = PolicyConfig.stiffness_max_n_per_m) -> dict[str, float]:
        """Cost components of one execution, by name, and their weighted ``total``; c_s is normalised by the
        run's upper stiffness bound."""


def arc_through(start_m, sweep_rad: float, duration_s: float, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """The demonstration of 4.3.5/4.5.4: an arc of the circle around the base through ``start_m``, at its height.

    Returns times (T,) and poses (T, 6) of :func:`pastil.policy.demonstrations.circle_arc`.
    """
    x, y, z = start_m
    return circle_arc(radius_m=float(np.hypot(x, y)), height_m=z, start_angle_rad=float(np.arctan2(y, x)),
                      sweep_rad=sweep_rad, duration_s=duration_s, rate_hz=rate_hz)


def check_mass_range(range_kg: tuple[float, float]) -> None:
    """Refuse a mass range that is not 0 < low <= high (kg)."""
    lo, hi = range_kg
    if not 0 < lo <= hi:
        raise ConfigError(f"heavy_mass_range_kg must satisfy 0 < low <= high, got {range_kg}")


def first_time_below(t_s: np.ndarray, z_m: np.ndarray, level_m: float) -> float | None:
    """First time at which ``z_m`` is below ``level_m``, or None if it never is."""
    below = np.flatnonzero(z_m < level_m)
    return float(t_s[below[0]]) if below.size else None


def stiffness_cost(stiffness: np.ndarray, max_stiffness_n_per_m: float) -> float:
    """c_s: the mean of the X, Y and Z stiffness over the episode, divided by the maximum allowed (4.3.3), the
    run's upper stiffness bound (1500 N/m by default)."""
    return float(np.mean(stiffness[:, :3]) / max_stiffness_n_per_m)


def named_weights(task: Task) -> dict[str, float]:
    """The weight of each weighted cost component of ``task`` (eqs. 4.1 and 4.3), by name."""
    return dict(zip(task.weight_names, map(float, task.config.cost_weights), strict=True))


def weighted_total(components: dict[str, float], weights: dict[str, float]) -> float:
    """Eqs. 4.1 and 4.3: the weighted mean of the named components."""
    return sum(weights[k] * components[k] for k in weights) / sum(weights.values())


#: t_min of the time cost, eq. 4.2: the thesis's "empirically determined" fastest fall, s.
TIME_COST_MIN_S = 2.0


def check_push_duration(duration_s: float) -> None:
    """Refuse a Push-type episode no longer than t_min: eq. 4.2 normalises by t_max - t_min (t_max = duration)."""
    if not duration_s > TIME_COST_MIN_S:
        raise ConfigError(f"duration_s must exceed {TIME_COST_MIN_S} s, the t_min of the time cost (eq. 4.2), "
                         f"got {duration_s}")


def push_cost(t_s: np.ndarray, box_m: np.ndarray, stiffness: np.ndarray, *, edge_y_m: float,
              weights: tuple[float, float, float] = (2.0, 1.0, 1.0), fall_level_m: float = 0.15,
              t_min_s: float = TIME_COST_MIN_S, t_max_s: float = 5.2, penalty: float = 0.0,
              stiffness_max_n_per_m: float = PolicyConfig.stiffness_max_n_per_m) -> dict[str, float]:
    """Cost of a Push-type execution, eqs. 4.1-4.2, plus the Policy Reuse Push penalty (4.5.2).

    Parameters
    ----------
    t_s : ndarray, shape (N,)
    box_m : ndarray, shape (N, 3)
        The box's centre over the episode.
    stiffness : ndarray, shape (N, 3)
        Translational stiffness used, N/m.
    edge_y_m : float
        Y of the table edge the box must go over.
    penalty : float
        Added to the weighted total when the box never fell below ``fall_level_m`` (0 for Push, 0.5 for Reuse).

    Returns
    -------
    dict
        ``c_y`` (distance of the final box centre from the edge / 1 m), ``c_t`` ((t - t_min)/(t_max - t_min),
        clipped to [0, 1]; 1 when the box never falls), ``c_s``, ``penalty`` and ``total``.
    """
    t_fall = first_time_below(t_s, box_m[:, 2], fall_level_m)
    fell = t_fall is not None
    c = {
        "c_y": float(abs(box_m[-1, 1] - edge_y_m) / 1.0),
        "c_t": float(np.clip(((t_fall if fell else t_max_s) - t_min_s) / (t_max_s - t_min_s), 0.0, 1.0)),
        "c_s": stiffness_cost(stiffness, stiffness_max_n_per_m),
    }
    c["penalty"] = 0.0 if fell else float(penalty)
    c["total"] = weighted_total(c, dict(zip(("c_y", "c_t", "c_s"), weights))) + c["penalty"]
    return c
