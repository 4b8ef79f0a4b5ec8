"""Quaternion and rotation-vector helpers, pure numpy, quaternions as ``(x, y, z, w)`` like PyBullet.

Every function accepts arrays of shape ``(..., 4)`` or ``(..., 3)`` and works over the leading axes.

The project's 6-DOF pose convention: a pose ``xi`` of shape ``(..., 6)`` is ``[x, y, z, rx, ry, rz]``, the position
in metres in the world frame followed by the rotation vector (radians, world frame) of the orientation relative to a
fixed nominal orientation ``q_nominal``: ``q = quat_from_rotvec(xi[3:]) * q_nominal``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "check_quaternion",
    "quat_multiply",
    "quat_conjugate",
    "quat_from_rotvec",
    "rotvec_from_quat",
    "orientation_error",
    "orientation_error_one",
    "pose_from_position_quat",
    "quat_from_pose",
]


def check_quaternion(q) -> np.ndarray:
    """Return ``q`` as a float array of shape ``(..., 4)`` with unit norm; raise ValueError otherwise."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f"expected a quaternion of shape (..., 4) in xyzw order, got shape {q.shape}")
    norm = np.linalg.norm(q, axis=-1)
    if not np.all(np.isfinite(norm)) or np.any(np.abs(norm - 1.0) > 1e-6):
        raise ValueError(f"expected unit quaternions, got norms {norm}")
    return q


def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``), xyzw, shape ``(..., 4)``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_conjugate(q) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion), xyzw, shape ``(..., 4)``."""
    q = np.asarray(q, dtype=float)
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def quat_from_rotvec(r) -> np.ndarray:
    """Unit quaternion of the rotation vector ``r`` (axis times angle, rad), shape ``(..., 3)`` -> ``(..., 4)``."""
    r = np.asarray(r, dtype=float)
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(a/2)/a -> 1/2 as a -> 0; the series keeps small angles exact to machine precision.
    small = angle < 1e-6
    scale = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([r * scale, np.cos(half)], axis=-1)


def rotvec_from_quat(q) -> np.ndarray:
    """Rotation vector (rad) of the shortest rotation equal to ``q``: ``q`` and ``-q`` give the same vector.

    Parameters
    ----------
    q : array, shape (..., 4)
        Quaternions, xyzw.

    Returns
    -------
    array, shape (..., 3)
        Axis times angle, angle in [0, pi].
    """
    q = np.asarray(q, dtype=float)
    # Double cover: flip to w >= 0 so the angle is the short way round.
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    v = q[..., :3]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., 3:4])
    small = s < 1e-9
    scale = np.where(small, 2.0 / np.maximum(q[..., 3:4], 1e-12), angle / np.where(small, 1.0, s))
    return v * scale


def orientation_error(q_target, q) -> np.ndarray:
    """World-frame rotation vector taking orientation ``q`` to ``q_target`` (shortest way), shape ``(..., 3)``.

    This is the rotational part of the pose error ``Delta x_de`` of thesis eq. 2.2: ``q_target * conj(q)``,
    with the double-cover sign flip so that the error never exceeds pi. A single pair (shape (4,)) goes through
    :func:`orientation_error_one`.
    """
    if np.ndim(q_target) == 1 and np.ndim(q) == 1:
        return np.array(orientation_error_one(np.asarray(q_target, float).tolist(), np.asarray(q, float).tolist()))
    return rotvec_from_quat(quat_multiply(q_target, quat_conjugate(q)))


def orientation_error_one(q_target, q) -> tuple[float, float, float]:
    """:func:`orientation_error` of one pair of xyzw quaternions given as sequences of 4 Python floats.

    The control loop calls this every 1 ms step, where a dozen numpy calls on 4-vectors would cost more than the
    physics step; with floats in and out it is plain arithmetic.
    """
    ax, ay, az, aw = q_target
    bx, by, bz, bw = q
    # e = a * conj(b), written out.
    ex = -aw * bx + ax * bw - ay * bz + az * by
    ey = -aw * by + ax * bz + ay * bw - az * bx
    ez = -aw * bz - ax * by + ay * bx + az * bw
    ew = aw * bw + ax * bx + ay * by + az * bz
    if ew < 0.0:
        ex, ey, ez, ew = -ex, -ey, -ez, -ew
    s = math.sqrt(ex * ex + ey * ey + ez * ez)
    scale = 2.0 * math.atan2(s, ew) / s if s > 1e-9 else 2.0 / max(ew, 1e-12)
    return ex * scale, ey * scale, ez * scale


def pose_from_position_quat(position, quat, q_nominal) -> np.ndarray:
    """Pose ``(..., 6)`` in the project convention from positions ``(..., 3)`` and orientations ``(..., 4)``."""
    position = np.asarray(position, dtype=float)
    rel = quat_multiply(quat, quat_conjugate(q_nominal))
    return np.concatenate([position, rotvec_from_quat(rel)], axis=-1)


def quat_from_pose(pose, q_nominal) -> np.ndarray:
    """Orientations ``(..., 4)`` of poses ``(..., 6)`` in the project convention."""
    pose = np.asarray(pose, dtype=float)
    return quat_multiply(quat_from_rotvec(pose[..., 3:6]), q_nominal)
