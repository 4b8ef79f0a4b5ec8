"""Execute one episode: a reference pose trajectory and a stiffness schedule through the impedance controller.

The loop runs at the control rate of the world (1 kHz): read state and model, compute the impedance torques
(:func:`pastil.sim.impedance.impedance_torque`), clamp them to the Panda's limits, apply the external force of
``force_fn`` (the oracle) at the end effector, step. Every ``log_every``-th step is recorded, since PyBullet does not
report commanded torques or applied forces. Instability raises :class:`pastil.errors.UnstableSimulationError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from pastil.errors import UnstableSimulationError
from pastil.policy import PolicyConfig
from pastil.run_config import ControllerConfig
from pastil.sim import panda
from pastil.sim.impedance import clamp_torque, impedance_torque, task_model
from pastil.sim.rotations import check_quaternion, orientation_error_one, pose_from_position_quat, quat_from_pose
from pastil.sim.world import World


@dataclass(frozen=True)
class EpisodeRecord:
    """One executed episode at the log rate (N samples; every ``log_every``-th control step).

    Attributes
    ----------
    t_s : (N,) time of each sample, s.
    pose : (N, 6) executed end-effector pose (position m, rotation vector rad relative to ``q_nominal``).
    reference : (N, 6) reference pose at the same steps.
    stiffness : (N, 3) translational stiffness used, N/m.
    force_n : (N, 3) external force applied to the end effector, N (world frame).
    torque_nm : (N, 7) commanded (clamped) joint torques, N·m.
    q : (N, 9) joint positions: the seven arm joints (rad), then the two fingers (m); with the scene's bodies they
        replay the execution (:mod:`pastil.render`).
    bodies : name -> (N, 3) positions of the tracked bodies, m.
    max_torque_ratio : largest absolute torque / limit over all control steps (1 means saturated).
    max_joint_speed_ratio : largest absolute joint speed / velocity limit over all control steps.
    """

    t_s: np.ndarray
    pose: np.ndarray
    reference: np.ndarray
    stiffness: np.ndarray
    force_n: np.ndarray
    torque_nm: np.ndarray
    q: np.ndarray
    bodies: dict = field(default_factory=dict)
    max_torque_ratio: float = 0.0
    max_joint_speed_ratio: float = 0.0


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
) -> EpisodeRecord:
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
        refresh, the feedforward, and when to declare the simulation unstable.
    force_fn : callable ``(t_s, ee_pos (3,), ee_vel (3,)) -> (3,)``, optional
        External force on the end effector (world frame, N) at each step: the oracle.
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
    """
    ref, k_trans = _check_inputs(reference_pose, stiffness_n_per_m, stiffness_range_n_per_m)
    q_nominal = check_quaternion(q_nominal)
    if log_every < 1:
        raise ValueError(f"log_every must be >= 1, got {log_every}")
    gains = controller
    dynamics_every = controller.dynamics_every
    dt = world.dt_s
    n_steps = ref.shape[0]
    quat_d = quat_from_pose(ref, q_nominal)
    if controller.feedforward and n_steps > 2:
        vel_d = np.gradient(ref, dt, axis=0)
        acc_d = np.gradient(vel_d, dt, axis=0)
    else:
        vel_d = np.zeros_like(ref)
        acc_d = np.zeros_like(ref)
    stiffness6 = np.empty((n_steps, 6))
    stiffness6[:, :3] = k_trans
    stiffness6[:, 3:] = controller.rotational_stiffness_nm_per_rad
    tau_limit = panda.TORQUE_LIMITS_NM
    inv_speed_limit = 1.0 / panda.VELOCITY_LIMITS_RAD_S
    max_saturated_steps = np.inf if controller.max_saturation_s is None else controller.max_saturation_s / dt
    max_speed = controller.max_joint_speed_ratio
    tracked = dict(tracked_bodies or {})
    # The per-step pose error is built from Python floats (see rotations.orientation_error_one).
    position_d = ref[:, :3].tolist()
    quat_d = quat_d.tolist()

    n_log = (n_steps + log_every - 1) // log_every
    log_pos = np.empty((n_log, 3))
    log_quat = np.empty((n_log, 4))
    log_force = np.zeros((n_log, 3))
    log_tau = np.empty((n_log, 7))
    log_q = np.empty((n_log, 9))
    log_bodies = {name: np.empty((n_log, 3)) for name in tracked}

    state = world.state()
    posture = state.q.copy() if posture_q7 is None else np.asarray(posture_q7, dtype=float)
    max_tau_ratio = 0.0
    max_speed_ratio = 0.0
    saturated_steps = 0
    force = None
    model = None
    world.apply_end_effector_force(None)
    for k in range(n_steps):
        t_s = k * dt
        if k:
            state = world.state(mass_matrix=k % dynamics_every == 0)
        if state.mass_matrix is not None:
            model = task_model(state.jacobian, state.mass_matrix)
        dq = state.dq
        # One reduction catches both NaN (it propagates through max) and overspeed; the reason is worked out only
        # when it fails. Likewise for the torque ratio below, and the clamp runs only when some torque is at its limit.
        # np.maximum.reduce rather than .max(): the latter's Python wrapper costs ~0.7 us a call here.
        speed_ratio = np.maximum.reduce(np.abs(dq) * inv_speed_limit)
        if not speed_ratio <= max_speed:
            if not np.all(np.isfinite(dq)):
                raise UnstableSimulationError("non-finite joint velocity", t_s)
            speed, speed_limit = np.abs(dq), panda.VELOCITY_LIMITS_RAD_S * max_speed
            j = int(np.argmax(speed / speed_limit))
            raise UnstableSimulationError(
                f"joint {j + 1} speed {speed[j]:.2f} rad/s beyond {speed_limit[j]:.2f} rad/s", t_s)
        x, y, z = state.ee_pos.tolist()
        xd, yd, zd = position_d[k]
        pose_error = np.array((xd - x, yd - y, zd - z, *orientation_error_one(quat_d[k], state.ee_quat.tolist())))
        tau = impedance_torque(
            state.jacobian, model, state.bias, pose_error, vel_d[k] - state.ee_twist, acc_d[k], stiffness6[k],
            posture - state.q, dq, gains,
        )
        ratio = np.maximum.reduce(np.abs(tau) / tau_limit)
        if ratio < 1.0:
            saturated_steps = 0
        else:
            if not ratio < np.inf:
                raise UnstableSimulationError("non-finite torque command (state or model not finite)", t_s)
            tau = clamp_torque(tau, tau_limit)
            ratio = 1.0
            saturated_steps += 1
            if saturated_steps > max_saturated_steps:
                raise UnstableSimulationError(
                    f"joint torques saturated for more than {controller.max_saturation_s:g} s", t_s)
        max_tau_ratio = max(max_tau_ratio, ratio)
        max_speed_ratio = max(max_speed_ratio, speed_ratio)
        if force_fn is not None:
            force = np.asarray(force_fn(t_s, state.ee_pos, state.ee_twist[:3]), dtype=float)
            force_xyz = force.tolist()
            if force.shape != (3,) or not all(map(math.isfinite, force_xyz)):
                raise ValueError(f"force_fn: expected a finite force of shape (3,), got {force!r}")
            world.apply_end_effector_force(force_xyz)
        if k % log_every == 0:
            i = k // log_every
            log_pos[i] = state.ee_pos
            log_quat[i] = state.ee_quat
            log_tau[i] = tau
            log_q[i] = state.q9
            if force is not None:
                log_force[i] = force
            for name, body in tracked.items():
                log_bodies[name][i] = world.body_position(body)
        world.step(tau)
        if on_step is not None:
            on_step(k, t_s + dt, world)
    world.apply_end_effector_force(None)

    logged = slice(0, n_steps, log_every)
    return EpisodeRecord(
        t_s=np.arange(n_steps)[logged] * dt,
        pose=pose_from_position_quat(log_pos, log_quat, q_nominal),
        reference=ref[logged].copy(),
        stiffness=k_trans[logged].copy(),
        force_n=log_force,
        torque_nm=log_tau,
        q=log_q,
        bodies=log_bodies,
        max_torque_ratio=float(max_tau_ratio),
        max_joint_speed_ratio=float(max_speed_ratio),
    )
