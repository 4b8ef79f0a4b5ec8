"""Execute one episode: a reference pose trajectory and a stiffness schedule through the impedance controller.

The loop (:func:`execute`) runs at the control rate of the world (1 kHz): read state and model, compute the impedance
torques (:func:`pastil.sim.impedance.impedance_torque`), have the :class:`SafetyMonitor` check the joint speeds and
clamp the torques to the Panda's limits, apply the teacher's force (``force_fn``) at the end effector, log every
``log_every``-th step in the :class:`EpisodeLog` (PyBullet does not report commanded torques or applied forces),
step. Instability raises :class:`pastil.errors.UnstableSimulationError`.

The loop runs every 1 ms of every execution, so its parts keep numpy calls few: each costs more than its
arithmetic on these 6- and 7-vectors.
"""

from __future__ import annotations

import math
from operator import mul, truediv
from typing import Callable, Mapping

import numpy as np

from pastil.errors import UnstableSimulationError
from pastil.policy import PolicyConfig
from pastil.records import ExecutionRecord
from pastil.sim import panda
from pastil.sim.command_link import CommandLink
from pastil.sim.impedance import ControllerConfig, clamp_torque, impedance_torque, task_model
from pastil.sim.protocol import RobotState, World
from pastil.sim.rotations import check_quaternion, orientation_error_one, pose_from_position_quat, quat_from_pose

#: The stiffness bounds of a run, defined once, in :class:`pastil.policy.PolicyConfig` (thesis 4.1).
STIFFNESS_BOUNDS_N_PER_M = (PolicyConfig.stiffness_min_n_per_m, PolicyConfig.stiffness_max_n_per_m)


def _check_inputs(reference_pose, stiffness_n_per_m, stiffness_range) -> tuple[np.ndarray, np.ndarray]:
    ref = np.asarray(reference_pose, dtype=float)
    if ref.ndim != 2 or ref.shape[1] != 6 or ref.shape[0] < 1:
        raise ValueError(f"reference_pose: expected an array of shape (T, 6), got shape {ref.shape}")
    if not np.all(np.isfinite(ref)):
        raise ValueError("reference_pose: expected finite values of shape (T, 6), got NaN or inf")
    k = np.asarray(stiffness_n_per_m, dtype=float)
    if k.shape != (ref.shape[0], 3):
        raise ValueError(f"stiffness_n_per_m: expected shape ({ref.shape[0]}, 3) (T, 3), got shape {k.shape}")
    lo, hi = stiffness_range
    if not np.all(np.isfinite(k)) or k.min() < lo or k.max() > hi:
        bad = k[~(np.isfinite(k) & (k >= lo) & (k <= hi))]
        raise ValueError(f"stiffness_n_per_m: expected values in [{lo:g}, {hi:g}] N/m, got {bad.flat[0]!r}")
    return ref, k


def _feedforward(ref: np.ndarray, dt_s: float, enabled: bool) -> tuple[np.ndarray, np.ndarray]:
    """The reference's velocity and acceleration (T, 6) by central differences, or zeros without feedforward."""
    if enabled and ref.shape[0] > 2:
        vel_d = np.gradient(ref, dt_s, axis=0)
        return vel_d, np.gradient(vel_d, dt_s, axis=0)
    return np.zeros_like(ref), np.zeros_like(ref)


class SafetyMonitor:
    """Declares the simulation unstable, and clamps the torques, by the limits of ``controller``.

    Unstable: a non-finite joint velocity or torque command; a joint faster than ``max_joint_speed_ratio`` × its
    rated limit; the torques at their limits for longer than ``max_saturation_s``. It also keeps the largest
    speed and torque ratios of the episode.

    The checks run on Python floats (the 7 ratios, their max and their sum: about a fifth of the time of the numpy
    reductions on these 7-vectors, and the same ratios to the bit); the sum is finite only when every ratio is, so
    a non-finite input is caught as well. The reason is worked out only when a check fails.
    """

    def __init__(self, controller: ControllerConfig, dt_s: float):
        self.controller = controller
        self._inv_speed_limit = (1.0 / panda.VELOCITY_LIMITS_RAD_S).tolist()
        self._tau_limit = panda.TORQUE_LIMITS_NM
        self._tau_limit_list = panda.TORQUE_LIMITS_NM.tolist()
        self._max_speed = controller.max_joint_speed_ratio
        limit_s = controller.max_saturation_s
        self._max_saturated_steps = math.inf if limit_s is None else limit_s / dt_s
        self._saturated_steps = 0
        self.max_joint_speed_ratio = 0.0
        self.max_torque_ratio = 0.0

    def check_speed(self, dq: np.ndarray, t_s: float) -> None:
        """Refuse joint velocities ``dq`` (7,) rad/s at ``t_s`` beyond the limit, or not finite."""
        ratios = list(map(mul, map(abs, dq.tolist()), self._inv_speed_limit))
        ratio = max(ratios)
        if not (ratio <= self._max_speed and sum(ratios) < math.inf):
            if not np.all(np.isfinite(dq)):
                raise UnstableSimulationError("non-finite joint velocity", t_s)
            speed, limit = np.abs(dq), panda.VELOCITY_LIMITS_RAD_S * self._max_speed
            j = int(np.argmax(speed / limit))
            raise UnstableSimulationError(f"joint {j + 1} speed {speed[j]:.2f} rad/s beyond {limit[j]:.2f} rad/s", t_s)
        if ratio > self.max_joint_speed_ratio:
            self.max_joint_speed_ratio = ratio

    def limit_torque(self, tau: np.ndarray, t_s: float) -> np.ndarray:
        """``tau`` (7,) N·m clamped to the rated torques (the clamp runs only when some torque reaches them);
        refuse a non-finite command, or one saturated for too long."""
        ratios = list(map(truediv, map(abs, tau.tolist()), self._tau_limit_list))
        ratio = max(ratios)
        if ratio < 1.0 and sum(ratios) < math.inf:
            self._saturated_steps = 0
        else:
            if not sum(ratios) < math.inf:
                raise UnstableSimulationError("non-finite torque command (state or model not finite)", t_s)
            tau = clamp_torque(tau, self._tau_limit)
            ratio = 1.0
            self._saturated_steps += 1
            if self._saturated_steps > self._max_saturated_steps:
                raise UnstableSimulationError(
                    f"joint torques saturated for more than {self.controller.max_saturation_s:g} s", t_s)
        if ratio > self.max_torque_ratio:
            self.max_torque_ratio = ratio
        return tau


class EpisodeLog:
    """What an episode records at the log rate, preallocated: end-effector pose, torque, teacher's force, joints,
    the tracked bodies' positions."""

    def __init__(self, n_steps: int, log_every: int, tracked_bodies: Mapping[str, int]):
        self.log_every = log_every
        n = (n_steps + log_every - 1) // log_every
        self.position = np.empty((n, 3))
        self.quat = np.empty((n, 4))
        self.force = np.zeros((n, 3))  # no teacher: no force
        self.torque = np.empty((n, 7))
        self.q = np.empty((n, 9))
        self.tracked = dict(tracked_bodies)
        self.bodies = {name: np.empty((n, 3)) for name in self.tracked}

    def record(self, i: int, state: RobotState, tau: np.ndarray, force: np.ndarray | None, world: World) -> None:
        """Log sample ``i``: the state read before the step, its torque and force, the bodies now."""
        self.position[i] = state.ee_pos
        self.quat[i] = state.ee_quat
        self.torque[i] = tau
        self.q[i] = state.q9
        if force is not None:
            self.force[i] = force
        for name, body in self.tracked.items():
            self.bodies[name][i] = world.body_position(body)

    def episode(self, ref: np.ndarray, k_trans: np.ndarray, q_nominal: np.ndarray, dt_s: float,
                monitor: SafetyMonitor, *, taught: bool) -> ExecutionRecord:
        """The record of the logged episode of reference ``ref`` and stiffness ``k_trans`` (control rate), with the
        teacher's force if ``taught``."""
        logged = slice(0, ref.shape[0], self.log_every)
        return ExecutionRecord(
            pose=pose_from_position_quat(self.position, self.quat, q_nominal),
            stiffness=k_trans[logged].copy(), reference=ref[logged].copy(),
            teacher_force_n=self.force if taught else None, q=self.q, bodies=self.bodies,
            limits=np.array([float(monitor.max_joint_speed_ratio), float(monitor.max_torque_ratio)]),
            t_s=np.arange(ref.shape[0])[logged] * dt_s, torque_nm=self.torque,
        )


def _teacher_force(force_fn, t_s: float, state: RobotState) -> tuple[np.ndarray, list[float]]:
    """The teacher's force now, (3,) N, as an array (logged) and as Python floats (applied), checked."""
    force = np.asarray(force_fn(t_s, state.ee_pos, state.ee_twist[:3]), dtype=float)
    values = force.tolist()
    if force.shape != (3,) or not all(map(math.isfinite, values)):
        raise ValueError(f"force_fn: expected a finite force of shape (3,), got {force!r}")
    return force, values


def execute(
    world: World,
    reference_pose,
    stiffness_n_per_m,
    *,
    q_nominal,
    controller: ControllerConfig = ControllerConfig(),
    force_fn: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
    on_step: Callable[[int, float, World], None] | None = None,
    tracked_bodies: Mapping[str, int] | None = None,
    log_every: int = 10,
    posture_q7=None,
    stiffness_range_n_per_m: tuple[float, float] = STIFFNESS_BOUNDS_N_PER_M,
    command_rng: np.random.Generator | None = None,
) -> ExecutionRecord:
    """Run ``reference_pose`` with ``stiffness_n_per_m`` from the world's current state; return the record.

    Parameters
    ----------
    world : World
        The simulation, in the state the episode starts from (rebuild it per episode for bit-identical runs).
    reference_pose : array, shape (T, 6)
        Reference pose ξ at the control rate (project convention, see :mod:`pastil.sim.rotations`).
    stiffness_n_per_m : array, shape (T, 3)
        Translational stiffness along world x, y, z at each step, within ``stiffness_range_n_per_m``.
    q_nominal : array, shape (4,)
        Nominal orientation (xyzw) the rotation vectors of ξ are relative to.
    controller : ControllerConfig
        The law (closed-loop inertia, damping ratio, rotational and nullspace gains, spring-force cap), its model
        refresh, the feedforward, and when to declare the simulation unstable (:class:`SafetyMonitor`).
    force_fn : callable ``(t_s, ee_pos (3,), ee_vel (3,)) -> (3,)``, optional
        External force on the end effector (world frame, N) at each step: the teacher's (:mod:`pastil.teachers`).
    on_step : callable ``(k, t_s, world)``, optional
        Called after control step ``k``, with ``t_s`` the time reached.
    tracked_bodies : dict name -> body id, optional
        Bodies whose positions are logged.
    log_every : int
        Log one sample per this many control steps (10 -> 100 Hz).
    posture_q7 : array (7,), optional
        Nullspace posture; the arm's configuration at the start by default.
    stiffness_range_n_per_m : (float, float)
        Allowed stiffness; the run's policy bounds, [10, 1500] N/m by default.
    command_rng : numpy.random.Generator, optional
        Draws the command delays when ``controller`` models a periodic, delayed command link
        (:class:`pastil.sim.command_link.CommandLink`); required then, unused by the ideal loop.
    """
    ref, k_trans = _check_inputs(reference_pose, stiffness_n_per_m, stiffness_range_n_per_m)
    q_nominal = check_quaternion(q_nominal)
    if log_every < 1:
        raise ValueError(f"log_every must be >= 1, got {log_every}")
    dt, dynamics_every = world.dt_s, controller.dynamics_every
    vel_d, acc_d = _feedforward(ref, dt, controller.feedforward)
    stiffness6 = np.empty((ref.shape[0], 6))
    stiffness6[:, :3] = k_trans
    stiffness6[:, 3:] = controller.rotational_stiffness_nm_per_rad
    # the pose error is built from Python floats (see rotations.orientation_error_one)
    position_d, quat_d = ref[:, :3].tolist(), quat_from_pose(ref, q_nominal).tolist()
    monitor, log = SafetyMonitor(controller, dt), EpisodeLog(ref.shape[0], log_every, tracked_bodies or {})
    link = None
    if controller.command_period_steps != 1 or controller.max_command_delay_s > 0.0:
        if command_rng is None:
            raise ValueError("a periodic or delayed command link draws its delays: pass command_rng")
        link = CommandLink(controller.command_period_steps, controller.max_command_delay_s, dt, command_rng)

    state = world.state()
    posture = state.q.copy() if posture_q7 is None else np.asarray(posture_q7, dtype=float)
    force = model = None
    # bound once: the loop's attribute lookups cost as much as the checks themselves
    check_speed, limit_torque, state_of, step = monitor.check_speed, monitor.limit_torque, world.state, world.step
    world.apply_end_effector_force(None)
    for k in range(ref.shape[0]):
        t_s = k * dt
        if k:
            state = state_of(mass_matrix=k % dynamics_every == 0)
        if state.mass_matrix is not None:
            model = task_model(state.jacobian, state.mass_matrix)
        check_speed(state.dq, t_s)
        if link is None or link.computes_at(k):
            x, y, z = state.ee_pos.tolist()
            xd, yd, zd = position_d[k]
            pose_error = np.array((xd - x, yd - y, zd - z, *orientation_error_one(quat_d[k], state.ee_quat.tolist())))
            tau = limit_torque(impedance_torque(
                state.jacobian, model, state.bias, pose_error, vel_d[k] - state.ee_twist, acc_d[k], stiffness6[k],
                posture - state.q, state.dq, controller,
            ), t_s)
            if link is not None:
                link.send(k, tau)
        if link is not None:
            tau = link.applied(k)
        if force_fn is not None:
            force, values = _teacher_force(force_fn, t_s, state)
            world.apply_end_effector_force(values)
        if k % log_every == 0:
            log.record(k // log_every, state, tau, force, world)
        step(tau)
        if on_step is not None:
            on_step(k, t_s + dt, world)
    world.apply_end_effector_force(None)
    return log.episode(ref, k_trans, q_nominal, dt, monitor, taught=force_fn is not None)
