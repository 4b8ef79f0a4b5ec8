"""Cost functions (eqs. 4.1-4.3) against hand-computed episodes (no simulator)."""

import numpy as np
import pytest

from pastil.tasks import make_task
from pastil.tasks.base import push_cost

T = np.arange(0.0, 5.2, 0.01)


def _box_falling_at(t_fall, final_y):
    box = np.tile([0.7, -0.1, 0.5], (T.size, 1))
    box[T >= t_fall, 2] = 0.1
    box[-1, 1] = final_y
    return box


def test_push_cost_hand_computed():
    stiffness = np.full((T.size, 3), 150.0)
    c = push_cost(T, _box_falling_at(3.6, 0.45), stiffness, edge_y_m=0.25)
    assert c["c_y"] == pytest.approx(0.20)
    assert c["c_t"] == pytest.approx((3.6 - 2.0) / 3.2, abs=0.01 / 3.2)
    assert c["c_s"] == pytest.approx(0.1)
    assert c["total"] == pytest.approx((2 * 0.2 + c["c_t"] + 0.1) / 4)
    assert c["penalty"] == 0.0


def test_push_cost_when_the_box_never_falls_has_full_time_cost_and_the_penalty():
    box = np.tile([0.7, 0.1, 0.5], (T.size, 1))
    c = push_cost(T, box, np.full((T.size, 3), 50.0), edge_y_m=0.25, penalty=0.5)
    assert c["c_t"] == 1.0 and c["penalty"] == 0.5
    assert c["total"] == pytest.approx((2 * 0.15 + 1.0 + 50 / 1500) / 4 + 0.5)


def test_lift_cost_hand_computed():
    task = make_task("lift")
    pose = np.zeros((T.size, 6))
    pose[:, 2] = 0.45
    pose[T >= 1.6, 2] = 0.40
    c = task.cost(T, pose, np.full((T.size, 3), 300.0), {})
    frac = np.mean(T >= 1.6)
    assert c["c_mse"] == pytest.approx(frac * 0.05**2 / 0.1)
    assert c["c_maxz"] == pytest.approx(0.05 / 0.45)
    assert c["c_s"] == pytest.approx(0.2)
    assert c["total"] == pytest.approx((c["c_mse"] + c["c_maxz"] + 0.2) / 3)


def test_reuse_cost_scores_each_cube_against_its_own_edge():
    task = make_task("reuse")
    left = _box_falling_at(3.0, -0.6)
    right = np.tile([0.7, 0.15, 0.5], (T.size, 1))
    c = task.cost(T, np.zeros((T.size, 6)), np.full((T.size, 3), 50.0), {"cube_left": left, "cube_right": right})
    assert c["penalty"] == 0.0 and c["initial_penalty"] == 0.5
    assert c["c_y"] == pytest.approx(0.1) and c["initial_c_y"] == pytest.approx(0.35)
    assert c["total"] < c["initial_total"]


def test_reuse_oracle_mirrors_after_the_switch():
    task = make_task("reuse")
    n = task.config.switch_after_rounds
    t0, before = task.oracle_trajectory(n - 1)
    t1, after = task.oracle_trajectory(n)
    np.testing.assert_array_equal(t0, t1)
    np.testing.assert_allclose(after[:, 1], -before[:, 1])
    assert before[-1, 1] > 0.3 and t0[-1] == pytest.approx(5.2 / 1.5, abs=0.01)


def test_reuse_cube_placement_is_drawn_within_its_jitter_and_differs_between_seeds():
    task = make_task("reuse")
    a, b = task.draw(np.random.default_rng(0)), task.draw(np.random.default_rng(1))
    assert set(a) == {"right_dx_m", "right_dy_m", "left_dx_m", "left_dy_m"} and a != b
    assert all(abs(v) <= task.config.cube_jitter_m for v in (*a.values(), *b.values()))
