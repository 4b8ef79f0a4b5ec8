"""Cartesian impedance control in torque mode (thesis eq. 2.1-2.3), a pure function of state, model and targets.

Nothing here calls PyBullet: the model matrices (J, M, bias) come in as arrays, so the law is tested against a fake
model as well as in simulation. The closed loop keeps the robot's own Cartesian inertia (no inertia shaping,
K_M = Λ in eq. 2.2), which needs no force/torque sensor and makes K a physical stiffness:

.. math::
    \\tau = J^T \\left( \\Lambda \\dot v_d + D (v_d - v) + \\mathrm{sat}(K \\Delta x) \\right) + g(q) + c(q, \\dot q)
            + N^T \\left( k_n (q_n - q) - d_n \\dot q \\right)

with Λ = (J M⁻¹ Jᵀ)⁻¹ (eq. 2.3 writes J M Jᵀ, which is not the Cartesian inertia), the damping design
D = ζ (Λ^½ K^½ + K^½ Λ^½) (Albu-Schäffer et al. 2003; ζ = 1 is critical) and the dynamically consistent nullspace
projector Nᵀ = I − Jᵀ Λ J M⁻¹.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: Translational stiffness range the policy may set, N/m (thesis 4.1).
STIFFNESS_RANGE_N_PER_M = (10.0, 1500.0)


@dataclass(frozen=True)
class ImpedanceGains:
    """Fixed controller gains (the translational stiffness comes from the policy at every step).

    Attributes
    ----------
    rotational_stiffness_nm_per_rad : float
        Stiffness holding the orientation, the same about x, y, z.
    damping_ratio : float
        ζ of the damping design; 1 is critical.
    nullspace_stiffness_nm_per_rad, nullspace_damping_nms_per_rad : float
        Joint-space posture spring and damper, acting only in the nullspace of the task.
    max_spring_force_n : float
        Largest norm of the translational spring force K Δx. Below it K is the physical stiffness (a static force F
        deflects the end effector by F/K); beyond it the robot yields like a human-safe, torque-feasible spring
        instead of commanding K Δx: a stiffness raised while far from the reference, or a teacher pulling hard
        against a stiff reference, would otherwise command hundreds of newtons, saturate the joints and whip the
        arm past its speed limits. 100 N is where the Panda still holds F/K at the tasks' poses (Appendix C study)
        and below Appendix C's safe human level (148.5 N).
    """

    rotational_stiffness_nm_per_rad: float = 50.0
    damping_ratio: float = 1.0
    nullspace_stiffness_nm_per_rad: float = 10.0
    nullspace_damping_nms_per_rad: float = 2.0
    max_spring_force_n: float = 100.0

    def __post_init__(self):
        for name in ("rotational_stiffness_nm_per_rad", "damping_ratio", "nullspace_stiffness_nm_per_rad",
                     "nullspace_damping_nms_per_rad", "max_spring_force_n"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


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
        spring force K Δx is capped in norm at ``gains.max_spring_force_n``.
    twist_error : (6,) Δv = v_d − v.
    accel_ff : (6,) desired acceleration v̇_d (feedforward through Λ, eq. 2.1).
    stiffness : (6,) diagonal of K: translational N/m, rotational N·m/rad.
    posture_error : (7,) q_n − q, rad.
    dq : (7,) joint velocities, rad/s.
    gains : the fixed gains (damping ratio, nullspace spring and damper).
    """
    # D Δv = ζ (Λ^½ (K^½ Δv) + K^½ (Λ^½ Δv)) without forming D (the same D as damping_matrix, tested): the law runs
    # every 1 ms step on 6-vectors, where each numpy call costs more than its arithmetic, so it uses few calls and
    # ``.dot`` (half the overhead of ``@`` at this size).
    k_sqrt = np.sqrt(stiffness)
    s = model.inertia_sqrt
    spring = stiffness * pose_error
    f2 = spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2]
    if f2 > gains.max_spring_force_n * gains.max_spring_force_n:
        spring[:3] *= gains.max_spring_force_n / np.sqrt(f2)
    wrench = (spring + model.inertia.dot(accel_ff)
              + gains.damping_ratio * (s.dot(k_sqrt * twist_error) + k_sqrt * s.dot(twist_error)))
    posture = gains.nullspace_stiffness_nm_per_rad * posture_error - gains.nullspace_damping_nms_per_rad * dq
    return wrench.dot(jacobian) + model.nullspace_t.dot(posture) + bias


def clamp_torque(tau: np.ndarray, limits_nm: np.ndarray) -> np.ndarray:
    """Clip torques to ± ``limits_nm`` (the Panda's 87/12 N·m; PyBullet enforces none)."""
    return np.minimum(np.maximum(tau, -limits_nm), limits_nm)
