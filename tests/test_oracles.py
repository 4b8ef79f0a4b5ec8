"""The oracles against hand-computed PD forces, saturation and trajectory following (no simulator)."""

import numpy as np
import pytest

from pastil.tasks.oracles import PDGains, PointOracle, TrajectoryOracle, pd_force


def test_pd_force_matches_hand_computation_below_saturation():
    gains = PDGains(stiffness_n_per_m=100.0, damping_n_s_per_m=20.0, max_force_n=297.0)
    f = pd_force(gains, np.array([1.0, 0.0, 0.5]), np.zeros(3), np.array([0.9, 0.1, 0.5]), np.array([0.5, 0, 0]))
    # x: 100 * 0.1 - 20 * 0.5 = 0; y: 100 * -0.1 = -10; z: 0
    np.testing.assert_allclose(f, [0.0, -10.0, 0.0], atol=1e-12)


def test_pd_force_is_saturated_in_norm_keeping_its_direction():
    gains = PDGains(stiffness_n_per_m=1000.0, damping_n_s_per_m=0.0, max_force_n=148.5)
    f = pd_force(gains, np.array([3.0, 4.0, 0.0]), np.zeros(3), np.zeros(3), np.zeros(3))
    assert np.linalg.norm(f) == pytest.approx(148.5)
    np.testing.assert_allclose(f / np.linalg.norm(f), [0.6, 0.8, 0.0])


def test_unselected_axes_get_no_force():
    oracle = PointOracle(PDGains(axes=(False, False, True)), (0.0, 0.0, 0.45))
    f = oracle(0.3, np.array([0.5, 0.2, 0.40]), np.zeros(3))
    assert f[0] == 0.0 and f[1] == 0.0 and f[2] > 0.0


def test_trajectory_oracle_tracks_then_holds_the_last_point():
    t = np.array([0.0, 1.0, 2.0])
    p = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]])
    gains = PDGains(stiffness_n_per_m=10.0, damping_n_s_per_m=2.0, max_force_n=297.0)
    oracle = TrajectoryOracle(gains, t, p)
    # At t = 0.5 the target is (0, 0.5, 0) moving at (0, 1, 0) m/s: F = 10 * 0.5 + 2 * 1 = 7 along y.
    np.testing.assert_allclose(oracle(0.5, np.zeros(3), np.zeros(3)), [0.0, 7.0, 0.0])
    # After the end the last point is a static attractor: F = 10 * (p_last - x) - 2 v.
    np.testing.assert_allclose(oracle(5.0, np.zeros(3), np.array([0.0, 0.0, 1.0])), [0.0, 10.0, 8.0])


@pytest.mark.parametrize("bad", [dict(stiffness_n_per_m=float("nan")), dict(max_force_n=-1.0), dict(axes=(True,))])
def test_bad_gains_are_refused(bad):
    with pytest.raises(ValueError):
        PDGains(**bad)
