"""Stiffness profile: uniform start, bounds after any updates, no wind-up, learning switch, rate independence."""

from types import SimpleNamespace

import numpy as np
import pytest

from pastil.policy import Policy, PolicyConfig, circle_arc


def _policy(**kw):
    t, xi = circle_arc()
    return t, Policy.from_demonstration(t, xi, config=PolicyConfig(**kw))


def _increment(p, t, dK, dP=None):
    dw_k, dw_p = p.increments(t, dK, np.zeros_like(dK) if dP is None else dP)
    return SimpleNamespace(dw_k=dw_k, dw_p=dw_p)


def test_initial_stiffness_is_uniform():
    t, p = _policy()
    np.testing.assert_allclose(p.stiffness(t), 50.0, atol=1e-12)
    assert p.stiffness(t).shape == (t.size, 3)


def test_stiffness_stays_within_bounds_after_random_update_sequences():
    t, p = _policy()
    rng = np.random.default_rng(7)
    for _ in range(100):
        dK = rng.normal(0.0, 1.0, (t.size, 6)) * rng.choice([10.0, 1e3, 1e5])
        p = p.updated(_increment(p, t, np.cumsum(dK, axis=0) / 20.0))
        raw = p.features(t) @ p.w_k  # before the output clamp
        assert raw.min() >= 10.0 - 1e-9 and raw.max() <= 1500.0 + 1e-9


def test_no_wind_up_at_the_upper_bound():
    t, p = _policy()
    for _ in range(10):
        p = p.updated(_increment(p, t, np.full((t.size, 6), 1e5)))
    np.testing.assert_allclose(p.stiffness(t), 1500.0)
    p = p.updated(_increment(p, t, np.full((t.size, 6), -100.0)))
    np.testing.assert_allclose(p.stiffness(t), 1400.0, atol=1e-9)


def test_constant_intended_update_raises_the_profile_by_exactly_that_much():
    t, p = _policy()
    dK = np.zeros((t.size, 6))
    dK[:, 1] = 25.0
    q = p.updated(_increment(p, t, dK))
    np.testing.assert_allclose(q.stiffness(t), [[50.0, 75.0, 50.0]] * t.size, atol=1e-9)


def test_weight_increments_do_not_depend_on_the_log_rate():
    _, p = _policy()

    def profile(t):
        return np.tile((300.0 * np.exp(-0.5 * ((t - 2.5) / 0.4) ** 2))[:, None], (1, 6))

    slow, fast = np.arange(520) / 100.0, np.arange(5200) / 1000.0
    dw_slow, _ = p.increments(slow, profile(slow), np.zeros((520, 6)))
    dw_fast, _ = p.increments(fast, profile(fast), np.zeros((5200, 6)))
    np.testing.assert_allclose(dw_slow, dw_fast, rtol=0, atol=0.3)  # 0.1 % of the 300 N/m peak


def test_learning_switch_keeps_stiffness_weights_and_updates_positions():
    t, p = _policy(learn_stiffness=False, initial_stiffness_n_per_m=100.0)
    q = p.updated(_increment(p, t, np.full((t.size, 6), 50.0), np.full((t.size, 6), 0.01)))
    np.testing.assert_array_equal(q.w_k, p.w_k)
    assert np.max(np.abs(q.w_p - p.w_p)) > 1e-3
    np.testing.assert_allclose(p.w_p, Policy.from_demonstration(*circle_arc(), config=p.config).w_p)  # not mutated


def test_bad_bounds_and_initial_values_are_refused():
    with pytest.raises(ValueError, match="min <= max"):
        PolicyConfig(stiffness_min_n_per_m=1500.0, stiffness_max_n_per_m=10.0)
    with pytest.raises(ValueError, match="initial stiffness"):
        PolicyConfig(initial_stiffness_n_per_m=5.0)


def test_increments_of_the_wrong_shape_are_refused():
    t, p = _policy()
    with pytest.raises(ValueError, match=r"dw_p of shape \(50, 6\)"):
        p.updated(SimpleNamespace(dw_p=np.zeros((49, 6)), dw_k=np.zeros((50, 3))))
