"""pydmps mode against loops written from pydmps's published equations (studywolf/pydmps: cs.py, dmp.py,
dmp_discrete.py) with the thesis's phase floor (section 3.1), raw increments (Algorithm 1) and the goal offset."""

import dataclasses
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from pastil.policy import Policy, PolicyConfig, circle_arc, dmp
from pastil.policy.features import pydmps_phase_and_features

AX, AY, FLOOR = 1.0, 25.0, 0.4
BY = AY / 4.0


@pytest.fixture(autouse=True)
def fresh_warnings(monkeypatch):
    """Each test sees the goal-offset warning as a fresh process would."""
    monkeypatch.setattr(dmp, "_warned_dofs", set())


def _pydmps_policy(t, xi, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dmp.GoalOffsetWarning)
        return Policy.from_demonstration(t, xi, config=PolicyConfig(forcing="pydmps-hybrid", **kw))


def _basis(n):
    c = np.exp(-AX * np.linspace(0.0, 1.0, n))  # gen_centers
    return c, n**1.5 / c / AX  # h


def _check_offset(y0, goal):
    goal = np.array(goal, dtype=float)
    for d in range(goal.size):
        if abs(y0[d] - goal[d]) < 1e-4:
            goal[d] += 1e-4
    return goal


def _phase_loop(n_steps, h):
    """cs.rollout's x_track with the floor: x before step k, i.e. after k steps."""
    x, out = 1.0, []
    for _ in range(n_steps):
        out.append(x)
        x += -AX * x * h
        x = max(x, FLOOR)
    return np.array(out)


def _rollout_loop(n_steps, h, y0, dy0, goal, w):
    """pydmps's step (canonical first, then psi, front term, ddy, dy, y) per sample; sample 0 is the start."""
    c, hw = _basis(w.shape[0])
    x, y, dy = 1.0, np.array(y0, dtype=float), np.array(dy0, dtype=float)
    out = [y.copy()]
    for _ in range(n_steps - 1):
        x += -AX * x * h
        x = max(x, FLOOR)
        psi = np.exp(-hw * (x - c) ** 2)
        for d in range(y.size):
            f = x * (goal[d] - y0[d]) * (psi @ w[:, d]) / np.sum(psi)
            ddy = AY * (BY * (goal[d] - y[d]) - dy[d]) + f
            dy[d] += ddy * h
            y[d] += dy[d] * h
        out.append(y.copy())
    return np.array(out)


def _gen_weights_loop(x, f_target, y0, goal, n):
    c, hw = _basis(n)
    psi = np.exp(-hw * (x[:, None] - c) ** 2)
    w = np.zeros((n, f_target.shape[1]))
    for d in range(f_target.shape[1]):
        k = goal[d] - y0[d]
        for b in range(n):
            w[b, d] = np.sum(x * psi[:, b] * f_target[:, d]) / np.sum(x**2 * psi[:, b])
            if abs(k) > 1e-5:
                w[b, d] /= k
    return np.nan_to_num(w)


def _demo(n_samples, spans):
    """Minimum-jerk moves from 0.3 by ``spans`` per DOF, plus a bump so every DOF has a shape to fit."""
    t = np.linspace(0.0, 5.2, n_samples)
    s = t / t[-1]
    mj = s**3 * (10 - 15 * s + 6 * s * s)
    xi = 0.3 + np.asarray(spans)[None, :] * mj[:, None] + 0.01 * np.sin(np.pi * s)[:, None] ** 2
    xi[:, 3:] -= 0.3
    xi[-1] = xi[0] + np.asarray(spans)  # exact ends: g - y0 is the span to the last bit
    return t, xi


# x, y ordinary; z start == goal; rx tiny (1e-8, offset); ry small without offset; rz offset to k = 5e-6 < 1e-5.
SPANS = [0.2, -0.15, 0.0, 1e-8, 3e-4, -1e-4 + 5e-6]


@pytest.mark.parametrize("rate_hz, dy0", [(100.0, 0.0), (1000.0, 0.05)])
def test_rollout_equals_the_pydmps_loop_for_random_weights(rate_hz, dy0):
    t, xi = _demo(521, SPANS)
    p = _pydmps_policy(t, xi)
    goal = _check_offset(xi[0], xi[-1])
    np.testing.assert_array_equal(p.goal, goal)
    w = np.random.default_rng(3).normal(0.0, 300.0, p.w_p.shape)
    p = dataclasses.replace(p, w_p=w, dy0=np.full(6, dy0))
    grid = np.arange(int(round(5.2 * rate_hz)) + 1) / rate_hz
    h = (grid[1] - grid[0]) / 5.2
    expected = _rollout_loop(grid.size, h, xi[0], 5.2 * dy0 * np.ones(6), goal, w)
    np.testing.assert_allclose(p.rollout(grid), expected, rtol=0, atol=1e-9)
    # the phase, features and attractor come from the same floored Euler phase
    x = _phase_loop(grid.size, h)
    c, hw = _basis(50)
    psi = np.exp(-hw * (x[:, None] - c) ** 2)
    np.testing.assert_allclose(p.gate(grid), x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.features(grid), psi / psi.sum(axis=1, keepdims=True), rtol=0, atol=1e-12)
    assert x.min() == FLOOR


def test_fit_reproduces_gen_weights_on_imitate_paths_target():
    t, xi = _demo(521, SPANS)
    p = _pydmps_policy(t, xi)
    goal = _check_offset(xi[0], xi[-1])
    h = (t[1] - t[0]) / t[-1]
    dy = np.gradient(xi, axis=0) / h
    ddy = np.gradient(dy, axis=0) / h
    f_target = ddy - AY * (BY * (goal - xi) - dy)
    expected = _gen_weights_loop(_phase_loop(t.size, h), f_target, xi[0], goal, 50)
    assert abs(goal[5] - xi[0, 5]) < 1e-5 and abs(goal[3] - xi[0, 3]) > 1e-5  # both branches of the division
    np.testing.assert_allclose(p.w_p, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(p.dy0, 0.0)  # pydmps's reset_state


def test_increments_are_raw_sums_and_a_constant_dK_raises_stiffness_by_c_phi_sum_phi():
    t, xi = _demo(12, [0.1, 0.2, 0.0, 0.0, 0.0, 0.0])
    p = _pydmps_policy(t, xi, n_features=5)
    rng = np.random.default_rng(0)
    dK, dP = rng.normal(0.0, 30.0, (12, 6)), rng.normal(0.0, 0.01, (12, 6))
    dw_k, dw_p = p.increments(t, dK, dP)
    phi = p.features(t)
    hand_k, hand_p = np.zeros((5, 3)), np.zeros((5, 6))
    for k in range(12):
        for i in range(5):
            hand_k[i] += phi[k, i] * dK[k, :3]
            hand_p[i] += phi[k, i] * dP[k]
    np.testing.assert_allclose(dw_k, hand_k, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dw_p, hand_p, rtol=1e-12, atol=1e-12)
    # A constant dK = c raises K(s) by c * phi(s) . sum_t phi(t): rate-dependent, not c.
    t, xi = circle_arc()
    p = _pydmps_policy(t, xi)
    c = 2.0
    dw_k, dw_p = p.increments(t, np.full((t.size, 6), c), np.zeros((t.size, 6)))
    raised = p.updated(SimpleNamespace(dw_k=dw_k, dw_p=dw_p)).stiffness(t) - p.stiffness(t)
    phi = p.features(t)
    np.testing.assert_allclose(raised, np.repeat((c * phi @ phi.sum(axis=0))[:, None], 3, axis=1), atol=1e-9)
    assert 8.0 * c < raised.min() and raised.max() < 12.0 * c  # about c * T / n = 10.4 c at 100 Hz, 50 features


def test_an_increment_moves_each_dof_in_proportion_to_its_goal_minus_start():
    t, xi = circle_arc(start_angle_rad=0.0)  # x and y move (x towards -), z and the rotations constant
    p = _pydmps_policy(t, xi)
    dP = np.tile((0.02 * np.exp(-0.5 * ((t - 2.6) / 0.4) ** 2))[:, None], (1, 6))
    dw_k, dw_p = p.increments(t, np.zeros_like(dP), dP)
    np.testing.assert_array_equal(dw_p, np.repeat(dw_p[:, :1], 6, axis=1))  # the same raw increment on every DOF
    diff = p.updated(SimpleNamespace(dw_k=dw_k, dw_p=dw_p)).rollout(t) - p.rollout(t)
    span = p.goal - p.y0  # z and the rotations: the 1e-4 goal offset
    np.testing.assert_allclose(span[2:], 1e-4, rtol=1e-9)
    k = np.argmax(np.abs(diff[:, 1]))
    assert diff[k, 1] > 1e-4 and diff[k, 0] < 0.0  # x moves against its update: its g - y0 is negative
    tol = 1e-9 * diff[k, 1]  # rounding of the rollouts themselves (positions of 0.5 m)
    np.testing.assert_allclose(diff[:, 0], diff[:, 1] * span[0] / span[1], rtol=0, atol=tol)
    np.testing.assert_allclose(diff[:, 2:], diff[:, 1:2] * span[2:] / span[1], rtol=0, atol=tol)
    assert np.max(np.abs(diff[:, 2])) < 1e-7  # the constant Lift height barely learns (4.4.5, H.2)


def test_start_equal_to_goal_is_fitted_through_the_offset_goal():
    t = np.arange(520) / 100.0
    xi = np.zeros((520, 6))
    xi[:, 0] = 0.3 + 0.05 * np.sin(np.pi * t / t[-1]) ** 2  # leaves and returns: start == goal
    xi[:, 2] = 0.45
    p = _pydmps_policy(t, xi)
    err = np.abs(p.rollout(t) - xi).max(axis=0)
    assert err[0] < 5e-3 and err[2] < 1e-5  # held against the offset goal by weights of order alpha beta / x


def test_goal_offset_warns_once_per_process_in_one_line_naming_the_dofs():
    t, xi = circle_arc()  # symmetric about the x axis: x ends where it starts, like z and the rotations
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(3):
            Policy.from_demonstration(t, xi, config=PolicyConfig(forcing="pydmps-hybrid"))
        Policy.from_demonstration(t, xi, config=PolicyConfig())  # shift mode never offsets
    offsets = [w for w in caught if issubclass(w.category, dmp.GoalOffsetWarning)]
    assert len(offsets) == 1 and len(caught) == 1
    message = str(offsets[0].message)
    assert "\n" not in message and "on x, z, rx, ry, rz;" in message
    assert offsets[0].filename == __file__  # points at the caller, not at pastil
    t2, xi2 = _demo(521, [0.2, 0.0, 0.0, 0.0, 0.0, 0.0])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        Policy.from_demonstration(t2, xi2, config=PolicyConfig(forcing="pydmps-hybrid"))
    assert [str(w.message).split(";")[0] for w in caught] == ["pydmps goal offset: |g - y0| < 0.0001 on y"]


def test_pydmps_mode_refuses_non_uniform_grids_and_zero_phase_decay():
    t, xi = circle_arc()
    with pytest.raises(ValueError, match="uniformly"):
        _pydmps_policy(t**1.1, xi)
    with pytest.raises(ValueError, match="phase_decay > 0"):
        PolicyConfig(forcing="pydmps-hybrid", phase_decay=0.0)
    p = _pydmps_policy(t, xi)
    with pytest.raises(ValueError, match="starting at 0"):
        p.rollout(t + 0.01)


def test_cached_grid_is_read_only():
    x, phi = pydmps_phase_and_features(np.arange(5201) / 1000.0, 5.2, 50, 1.0, 0.4)
    assert not x.flags.writeable and not phi.flags.writeable
    assert pydmps_phase_and_features(np.arange(5201) / 1000.0, 5.2, 50, 1.0, 0.4)[1] is phi
