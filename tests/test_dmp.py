"""DMPs (shift mode): reproduction, start equals goal, increments equal across DOFs, exact rollout, rate
independence; the rotations switch (both modes) and the demonstration arc's end point."""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm

from pastil.policy import Policy, PolicyConfig, circle_arc
from pastil.policy.dmp import fit_weights, phase_gate


def _policy(t, xi, **kw):
    return Policy.from_demonstration(t, xi, config=PolicyConfig(**kw))


def _loop_rollout(t, u, y0, dy0, omega):
    """Plain step-by-step solution of y'' = w^2 (u - y) - 2 w y' with u linear between samples."""
    dt = t[1] - t[0]
    m = np.zeros((4, 4))
    m[0, 1] = 1.0
    m[1, 0], m[1, 1], m[1, 2] = -(omega**2), -2.0 * omega, omega**2
    m[2, 3] = 1.0
    phi = expm(m * dt)
    y = np.empty_like(u)
    for d in range(u.shape[1]):
        state = np.array([y0[d], dy0[d]])
        for k in range(len(t)):
            y[k, d] = state[0]
            if k + 1 < len(t):
                rate = (u[k + 1, d] - u[k, d]) / dt
                state = (phi @ np.array([state[0], state[1], u[k, d], rate]))[:2]
    return y


def test_reproduces_the_circle_demonstration_within_10_um():
    t, xi = circle_arc()
    p = _policy(t, xi)
    assert np.max(np.abs(p.rollout(t) - xi)) < 1e-5


def test_start_equal_to_goal_and_constant_dofs_reproduce():
    t = np.arange(520) / 100.0
    xi = np.zeros((520, 6))
    xi[:, 0] = 0.3 + 0.05 * np.sin(np.pi * t / t[-1]) ** 2  # leaves and returns: start == goal
    xi[:, 2] = 0.45  # constant height, the Lift task's case
    xi[:, 1] = np.linspace(0.0, 0.2, 520) ** 2
    err = np.abs(_policy(t, xi).rollout(t) - xi).max(axis=0)
    assert err[0] < 1e-4 and err[2] < 1e-12


def test_a_weight_increment_moves_every_dof_by_the_same_amount():
    t, xi = circle_arc()
    p = _policy(t, xi)
    dw = np.zeros_like(p.w_p)
    dw[20:30] = 0.01
    moved = p.updated(type("U", (), {"dw_p": np.repeat(dw[:, :1], 6, axis=1), "dw_k": np.zeros_like(p.w_k)})())
    diff = moved.rollout(t) - p.rollout(t)
    assert np.max(np.abs(diff[:, 0])) > 1e-3
    np.testing.assert_allclose(diff, np.repeat(diff[:, :1], 6, axis=1), atol=1e-12)


def test_uniform_increment_without_gate_is_a_critically_damped_step_of_the_same_size():
    t, xi = circle_arc()
    p = _policy(t, xi, phase_floor=1.0)
    dw = np.full_like(p.w_p, 0.01)
    diff = p.updated(type("U", (), {"dw_p": dw, "dw_k": np.zeros_like(p.w_k)})()).rollout(t) - p.rollout(t)
    omega = 25.0 / (2.0 * p.duration_s)
    step = 0.01 * (1.0 - (1.0 + omega * t) * np.exp(-omega * t))  # no overshoot: monotone, below 0.01
    np.testing.assert_allclose(diff, np.repeat(step[:, None], 6, axis=1), atol=1e-9)


def test_filtered_rollout_equals_a_plain_loop_to_1e_10():
    t, xi = circle_arc(rate_hz=1000.0)
    p = _policy(t[::10], xi[::10])
    u = p.attractor(t)
    omega = p.config.alpha_z / (2 * p.duration_s)
    np.testing.assert_allclose(p.rollout(t), _loop_rollout(t, u, p.y0, p.dy0, omega), rtol=0, atol=1e-10)


def test_rollout_at_1_khz_and_500_hz_agree_within_1_um():
    t, xi = circle_arc()
    p = _policy(t, xi)
    fast = p.rollout(np.arange(5201) / 1000.0)
    slow = p.rollout(np.arange(2601) / 500.0)
    assert np.max(np.abs(fast[::2] - slow)) < 1e-6
    assert np.max(np.abs(fast[::10] - p.rollout(t))) < 1e-5


@pytest.mark.parametrize("forcing", ["shift", "pydmps-hybrid", "pydmps-0.2", "pydmps-master"])
def test_without_learn_rotations_only_translations_learn_positions(forcing):
    t, xi = circle_arc(start_angle_rad=0.0)
    p = _policy(t, xi, forcing=forcing, learn_rotations=False)
    dw = np.random.default_rng(0).normal(0.0, 0.01, p.w_p.shape)
    moved = p.updated(type("U", (), {"dw_p": dw, "dw_k": np.zeros_like(p.w_k)})())
    np.testing.assert_array_equal(moved.w_p[:, 3:], p.w_p[:, 3:])
    np.testing.assert_array_equal(moved.w_p[:, :3], p.w_p[:, :3] + dw[:, :3])
    both = dataclasses.replace(p, config=dataclasses.replace(p.config, learn_rotations=True))
    np.testing.assert_array_equal(both.updated(type("U", (), {"dw_p": dw, "dw_k": np.zeros_like(p.w_k)})()).w_p,
                                  p.w_p + dw)


def test_circle_arc_ends_at_its_end_point_at_the_duration():
    t, xi = circle_arc(radius_m=0.5, start_angle_rad=-np.pi / 8, sweep_rad=np.pi / 4, duration_s=5.2, rate_hz=100.0)
    assert t.size == 521 and t[-1] == 5.2 and t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 0.01, rtol=1e-12)
    np.testing.assert_allclose(xi[-1, :3], [0.5 * np.cos(np.pi / 8), 0.5 * np.sin(np.pi / 8), 0.4], atol=1e-15)
    np.testing.assert_allclose(xi[0, :3], [0.5 * np.cos(np.pi / 8), -0.5 * np.sin(np.pi / 8), 0.4], atol=1e-15)
    np.testing.assert_allclose(np.gradient(xi, t, axis=0)[[0, -1]], 0.0, atol=1e-3)  # rest to rest


def test_fit_is_least_squares_of_the_attractor_shift():
    # A trajectory that is exactly representable: the DMP's own rollout with known weights.
    t, xi = circle_arc()
    p = _policy(t, xi, ridge=0.0)
    w = fit_weights(
        t, p.rollout(t), p.features(t), phase_gate(t, p.duration_s, 1.0, 0.4), p.goal,
        np.ones(6), p.duration_s, 25.0, 0.0,
    )
    # finite differences of a smooth rollout: weights agree to the derivative error
    assert np.max(np.abs(w - p.w_p)) < 1e-3


@pytest.mark.parametrize(
    "demo, match",
    [
        (np.full((520, 6), np.nan), "finite"),
        (np.zeros((520, 5)), r"shape \(520, 6\)"),
        (np.zeros((519, 6)), r"shape \(520, 6\)"),
    ],
)
def test_bad_demonstrations_are_refused(demo, match):
    with pytest.raises(ValueError, match=match):
        Policy.from_demonstration(np.arange(520) / 100.0, demo, config=PolicyConfig())


def test_fewer_samples_than_features_is_refused():
    with pytest.raises(ValueError, match="at least n_features = 50 samples, got 40"):
        Policy.from_demonstration(np.arange(40) / 10.0, np.zeros((40, 6)), config=PolicyConfig())


def test_bad_policy_configs_are_refused():
    with pytest.raises(ValueError, match="forcing"):
        PolicyConfig(forcing="pydmp")
    with pytest.raises(ValueError, match="phase_floor"):
        PolicyConfig(phase_floor=0.0)
