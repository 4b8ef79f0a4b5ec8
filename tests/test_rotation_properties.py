"""Properties of the rotation conventions over random rotations (hypothesis): round trips and the agreement of the
control loop's float version of the orientation error with the vectorised one."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pastil.sim.rotations import (
    orientation_error,
    orientation_error_one,
    pose_from_position_quat,
    quat_from_pose,
    quat_from_rotvec,
    rotvec_from_quat,
)

# rotation vectors of angle below pi (above it the short way round is another vector of the same rotation)
angles = st.floats(0.0, np.pi - 1e-3)
axes = st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 1e-3)
quats = st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(lambda q: np.linalg.norm(q) > 1e-2).map(
    lambda q: np.asarray(q) / np.linalg.norm(q))


def rotvec(axis, angle):
    return np.asarray(axis) / np.linalg.norm(axis) * angle


@settings(max_examples=200, deadline=None)
@given(axes, angles)
def test_a_rotation_vector_survives_the_round_trip_through_its_quaternion_and_its_negative(axis, angle):
    r = rotvec(axis, angle)
    q = quat_from_rotvec(r)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    np.testing.assert_allclose(rotvec_from_quat(q), r, atol=1e-9)
    np.testing.assert_allclose(rotvec_from_quat(-q), r, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quats, quats)
def test_the_loops_float_orientation_error_is_the_vectorised_one_and_takes_the_short_way(a, b):
    one = np.array(orientation_error_one(a.tolist(), b.tolist()))
    np.testing.assert_allclose(one, orientation_error(a[None], b[None])[0], atol=1e-9)
    assert np.linalg.norm(one) <= np.pi + 1e-9
    # rotating b by the error gives a, up to the quaternion's sign
    back = quat_from_pose(np.r_[0.0, 0.0, 0.0, one][None], b)[0]
    assert min(np.abs(back - a).max(), np.abs(back + a).max()) < 1e-9


@settings(max_examples=100, deadline=None)
@given(axes, angles, quats)
def test_a_pose_survives_the_round_trip_through_position_and_quaternion(axis, angle, nominal):
    pose = np.r_[0.1, -0.2, 0.3, rotvec(axis, angle)][None]
    again = pose_from_position_quat(pose[:, :3], quat_from_pose(pose, nominal), nominal)
    np.testing.assert_allclose(again, pose, atol=1e-9)
