r"""Cartesian impedance control in torque mode (thesis eq. 2.1-2.3), a pure function of state, model and targets.

Nothing here calls PyBullet: the model matrices (J, M, bias) come in as arrays, so the law is tested against a fake
model as well as in simulation. Two closed-loop inertias are available, each a function of :data:`INERTIAS` chosen once
by name (``ImpedanceGains.inertia``), as the DMP formulations are (:data:`pastil.policy.formulations.FORMULATIONS`):

``"robot"`` (ours, the default): the robot keeps its own Cartesian inertia (K_M = Λ in eq. 2.2), which needs no
force/torque sensor and makes K a physical stiffness (a static force F deflects the end effector by F/K):

.. math::
    \tau = J^T \left( \Lambda \dot v_d + D (v_d - v) + \mathrm{sat}(K \Delta x) \right) + g(q) + c(q, \dot q)
            + N^T \left( k_n (q_n - q) - d_n \dot q \right), \qquad D = \zeta (\Lambda^½ K^½ + K^½ \Lambda^½)

``"unit"`` (the thesis's): K_M = I in eq. 2.2 with h_e unmeasured (no F/T sensor), so the commanded wrench is
Λ (v̇_d + D_u Δv + K Δx) with D_u = 2 ζ K^½, critical for the unit closed-loop inertia. A static force F then
deflects the end effector by (Λ K)⁻¹ F: one K number is a stiffer spring wherever Λ exceeds 1 kg.

Λ = (J M⁻¹ Jᵀ)⁻¹ (eq. 2.3 writes J M Jᵀ, which is not the Cartesian inertia; Albu-Schäffer et al. 2003 for the
damping design) and the dynamically consistent nullspace projector is Nᵀ = I − Jᵀ Λ J M⁻¹.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from pastil.errors import ConfigError


@dataclass(frozen=True)
class ImpedanceGains:
    """Fixed controller gains (the translational stiffness comes from the policy at every step).

    Attributes
    ----------
    inertia : str
        Closed-loop inertia: ``"robot"`` (K_M = Λ, K in N/m) or ``"unit"`` (K_M = I, the thesis's eq. 2.2).
    rotational_stiffness_nm_per_rad : float
        Stiffness holding the orientation, the same about x, y, z.
    damping_ratio : float
        ζ of the damping design; 1 is critical.
    nullspace_stiffness_nm_per_rad, nullspace_damping_nms_per_rad : float
        Joint-space posture spring and damper, acting only in the nullspace of the task.
    max_spring_force_n : float or None
        None: no cap (the thesis's law). Otherwise the largest norm of the translational spring force K Δx. Below it K
        is the physical stiffness (a static force F deflects the end effector by F/K); beyond it the robot yields like a
        human-safe, torque-feasible spring instead of commanding K Δx: a stiffness raised while far from the reference,
        or a teacher pulling hard against a stiff reference, would otherwise command hundreds of newtons, saturate the
        joints and whip the arm past its speed limits. 100 N is where the Panda still holds F/K at the tasks' poses
        (Appendix C study) and below Appendix C's safe human level (148.5 N). Under the unit inertia the capped force is
        the commanded translational spring wrench (Λ K Δx)[:3], so the cap means the same newtons under both laws.
    """

    inertia: str = "robot"
    rotational_stiffness_nm_per_rad: float = 50.0
    damping_ratio: float = 1.0
    nullspace_stiffness_nm_per_rad: float = 10.0
    nullspace_damping_nms_per_rad: float = 2.0
    max_spring_force_n: float | None = 100.0

    def __post_init__(self):
        if self.inertia not in INERTIAS:
            raise ConfigError(f"unknown inertia {self.inertia!r}; expected one of: {', '.join(INERTIAS)}")
        for name in ("rotational_stiffness_nm_per_rad", "damping_ratio", "nullspace_stiffness_nm_per_rad",
                     "nullspace_damping_nms_per_rad", "max_spring_force_n"):
            value = getattr(self, name)
            if value is None and name == "max_spring_force_n":
                continue
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name} must be a finite number >= 0, got {value!r}")

    @functools.cached_property
    def task_wrench(self) -> "TaskWrench":
        """The closed-loop inertia's task wrench, looked up once in :data:`INERTIAS` by :attr:`inertia`."""
        return INERTIAS[self.inertia]


@dataclass(frozen=True)
class ControllerConfig(ImpedanceGains):
    """Everything the controller of an episode depends on: the law's gains (:class:`ImpedanceGains`), how often
    its model is refreshed, and when an execution counts as unstable. The run file stores it (``controller``).

    Attributes
    ----------
    dynamics_every : int
        Refresh M, Λ, Λ^½ and Nᵀ every this many control steps (J, bias and state are read every step); see
        docs/reproduction-notes.md for the measured effect.
    feedforward : bool
        Use the reference velocity and acceleration (finite differences of ξ) as in eq. 2.1-2.2.
    max_joint_speed_ratio : float
        Largest allowed joint speed magnitude as a multiple of the Panda's joint velocity limits.
    max_saturation_s : float or None
        Longest allowed continuous time with some joint torque at its limit, s; None for no limit.
    command_period_steps : int
        The controller computes a torque every this many physics steps (1: every step, the ideal loop); the
        thesis's ROS node had a period it does not give (:mod:`pastil.sim.command_link`).
    max_command_delay_s : float
        Each command reaches the plant after a delay drawn uniformly from [0, this] s, from the run's seed (0: at
        once); the thesis gives none.

    The defaults are the task runs': divergence (NaN/inf, or joints at ten times their rated speed, which no
    physical push produces), not the Panda's rated limits. A teacher dragging the arm up to 0.8 m from a stiff
    reference (Reuse, after the switch), or jamming the hand against a cube until it twists and slips, or a heavy
    box pulling a compliant arm to the floor (Lift), exceeds the rated joint speeds and holds the 12 N·m wrist at
    its limit for seconds: physics that the thesis's experiments contain (the teacher can overpower the robot,
    Appendix C), resolved by the torque clamp. How close each execution came is stored with it, so an analysis
    can set its own threshold.
    """

    dynamics_every: int = 10
    feedforward: bool = True
    max_joint_speed_ratio: float = 10.0
    max_saturation_s: float | None = None
    command_period_steps: int = 1
    max_command_delay_s: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        if isinstance(self.command_period_steps, bool) or int(self.command_period_steps) != self.command_period_steps \
                or self.command_period_steps < 1:
            raise ConfigError(f"command_period_steps must be an integer >= 1, got {self.command_period_steps!r}")
        if not 0.0 <= self.max_command_delay_s <= 0.1:
            raise ConfigError(f"max_command_delay_s must be in [0, 0.1] s, got {self.max_command_delay_s!r}")
        if isinstance(self.dynamics_every, bool) or int(self.dynamics_every) != self.dynamics_every \
                or self.dynamics_every < 1:
            raise ConfigError(f"dynamics_every must be an integer >= 1, got {self.dynamics_every!r}")
        if not self.max_joint_speed_ratio > 0.0:
            raise ConfigError(f"max_joint_speed_ratio must be > 0, got {self.max_joint_speed_ratio!r}")
        if self.max_saturation_s is not None and not self.max_saturation_s > 0.0:
            raise ConfigError(f"max_saturation_s must be > 0 s or None, got {self.max_saturation_s!r}")


class TaskModel(NamedTuple):
    """Task-space quantities derived from (J, M); refreshed together.

    Attributes
    ----------
    inertia : (6, 6) Λ = (J M⁻¹ Jᵀ)⁻¹.
    inertia_sqrt : (6, 6) its symmetric square root Λ^½.
    nullspace_t : (7, 7) Nᵀ = I − Jᵀ Λ J M⁻¹.
    """

    inertia: np.ndarray
    inertia_sqrt: np.ndarray
    nullspace_t: np.ndarray


def task_model(jacobian: np.ndarray, mass_matrix: np.ndarray) -> TaskModel:
    """Cartesian inertia, its square root and the nullspace projector from J (6, 7) and M (7, 7).

    One eigendecomposition of J M⁻¹ Jᵀ = V diag(w) Vᵀ gives Λ^½ = V diag(w^-½) Vᵀ and Λ = Λ^½ Λ^½.
    """
    m_inv = np.linalg.inv(mass_matrix)
    jm = jacobian.dot(m_inv)
    w, v = np.linalg.eigh(jm.dot(jacobian.T))
    inertia_sqrt = (v / np.sqrt(w)).dot(v.T)
    inertia = inertia_sqrt.dot(inertia_sqrt)
    nullspace_t = np.eye(jacobian.shape[1]) - jacobian.T.dot(inertia.dot(jm))
    return TaskModel(inertia, inertia_sqrt, nullspace_t)


def damping_matrix(inertia_sqrt: np.ndarray, stiffness: np.ndarray, damping_ratio: float = 1.0) -> np.ndarray:
    """D = ζ (Λ^½ K^½ + K^½ Λ^½) for diagonal K given as its diagonal ``stiffness`` (6,); (6, 6).

    For Λ = m I this is 2 ζ √(k m), critical damping of every axis at ζ = 1 (thesis eq. 2.3 with Λ).
    """
    k_sqrt = np.sqrt(stiffness)
    return damping_ratio * (inertia_sqrt * k_sqrt + k_sqrt[:, None] * inertia_sqrt)


#: The task wrench of a closed-loop inertia: ``(model, spring, k_sqrt, twist_error, accel_ff, gains) -> (6,)``, from
#: the TaskModel, the spring K Δx (which it may cap in place), K^½, Δv, v̇_d and the gains.
TaskWrench = Callable[["TaskModel", np.ndarray, np.ndarray, np.ndarray, np.ndarray, ImpedanceGains], np.ndarray]


def robot_inertia_wrench(model: TaskModel, spring: np.ndarray, k_sqrt: np.ndarray, twist_error: np.ndarray,
                         accel_ff: np.ndarray, gains: ImpedanceGains) -> np.ndarray:
    """K_M = Λ (ours): Λ v̇_d + D Δv + sat(K Δx), the translational spring force capped in norm."""
    cap = gains.max_spring_force_n
    if cap is not None:
        x, y, z = spring.tolist()[:3]  # Python floats: the same products as numpy's scalars, at a fifth of the cost
        f2 = x * x + y * y + z * z
        if f2 > cap * cap:
            spring[:3] *= cap / math.sqrt(f2)
    # D Δv = ζ (Λ^½ (K^½ Δv) + K^½ (Λ^½ Δv)) without forming D (the same D as damping_matrix, tested): the law runs
    # every 1 ms step on 6-vectors, where each numpy call costs more than its arithmetic, so it uses few calls and
    # ``.dot`` (half the overhead of ``@`` at this size).
    s = model.inertia_sqrt
    return (spring + model.inertia.dot(accel_ff)
            + gains.damping_ratio * (s.dot(k_sqrt * twist_error) + k_sqrt * s.dot(twist_error)))


def unit_inertia_wrench(model: TaskModel, spring: np.ndarray, k_sqrt: np.ndarray, twist_error: np.ndarray,
                        accel_ff: np.ndarray, gains: ImpedanceGains) -> np.ndarray:
    """K_M = I (the thesis's eq. 2.1-2.2 with h_e = 0): every term an acceleration, mapped to a wrench by Λ; the cap
    on the commanded translational spring wrench (Λ K Δx)[:3]."""
    cap = gains.max_spring_force_n
    if cap is not None:
        f = model.inertia[:3].dot(spring)
        f2 = f.dot(f)
        if f2 > cap * cap:
            spring = spring * (cap / np.sqrt(f2))
    return model.inertia.dot(accel_ff + 2.0 * gains.damping_ratio * k_sqrt * twist_error + spring)


#: Every closed-loop inertia by name: the robot's own Λ (ours, the default) or the unit inertia of eq. 2.2 (thesis).
INERTIAS: dict[str, TaskWrench] = {"robot": robot_inertia_wrench, "unit": unit_inertia_wrench}


def impedance_torque(
    jacobian: np.ndarray,
    model: TaskModel,
    bias: np.ndarray,
    pose_error: np.ndarray,
    twist_error: np.ndarray,
    accel_ff: np.ndarray,
    stiffness: np.ndarray,
    posture_error: np.ndarray,
    dq: np.ndarray,
    gains: ImpedanceGains,
) -> np.ndarray:
    """Joint torques (7,) of the impedance law (unclamped; see :func:`clamp_torque`).

    Parameters
    ----------
    jacobian : (6, 7) J at the control frame, linear rows first.
    model : TaskModel of (J, M).
    bias : (7,) gravity + Coriolis torques g + c, N·m.
    pose_error : (6,) Δx = [x_d − x, orientation error as a world-frame rotation vector]; the translational
        spring force is capped in norm at ``gains.max_spring_force_n`` (None: uncapped).
    twist_error : (6,) Δv = v_d − v.
    accel_ff : (6,) desired acceleration v̇_d (feedforward through Λ, eq. 2.1).
    stiffness : (6,) diagonal of K: translational N/m, rotational N·m/rad.
    posture_error : (7,) q_n − q, rad.
    dq : (7,) joint velocities, rad/s.
    gains : the fixed gains (damping ratio, nullspace spring and damper).
    """
    wrench = gains.task_wrench(model, stiffness * pose_error, np.sqrt(stiffness), twist_error, accel_ff, gains)
    posture = gains.nullspace_stiffness_nm_per_rad * posture_error - gains.nullspace_damping_nms_per_rad * dq
    return wrench.dot(jacobian) + model.nullspace_t.dot(posture) + bias


def clamp_torque(tau: np.ndarray, limits_nm: np.ndarray) -> np.ndarray:
    """Clip torques to ± ``limits_nm`` (the Panda's 87/12 N·m; PyBullet enforces none)."""
    return np.minimum(np.maximum(tau, -limits_nm), limits_nm)
