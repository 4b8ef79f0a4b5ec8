"""The pydmps-0.2 formulation against the real pydmps 0.2 from PyPI, and pydmps-master against loops written from
pydmps's later GitHub code (studywolf/pydmps master: central differences, no offset, the 1e-5 and 1e-6 guards).

Compared on pydmps's own grid (its ``timesteps``), so that the check is of the equations, not of sampling, with the
phase floor off (pydmps has none): weights, forcing target and rollout to 1e-9 relative (1e-12 where near zero).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from pastil.policy import Policy, PolicyConfig, formulations
from pastil.policy import pydmps_release as rel
from pastil.policy.dmp import GoalOffsetWarning
from pastil.run import resolve_config
from pastil.tasks import make_task

pydmps = pytest.importorskip("pydmps")  # the test extra pins pydmps==0.2
NO_FLOOR = 1e-12  # PolicyConfig needs a positive floor; the phase never falls below 0.36 in 100 steps


def _task_demo(task: str, **task_overrides: float) -> np.ndarray:
    cfg = resolve_config(task, "pastil", assignments=[f"task.{k}={v}" for k, v in task_overrides.items()])
    return make_task(task, cfg.task).demonstration(rate_hz=100.0)[1]


def _degenerate_demo(span: float) -> np.ndarray:
    """Push's demonstration with z replaced by a DOF that moves ``span`` in all (0: start == goal)."""
    xi = _task_demo("push").copy()
    s = np.linspace(0.0, 1.0, xi.shape[0])
    xi[:, 2] = 0.5 + span * (3 * s**2 - 2 * s**3)
    return xi


INPUTS = {
    "push": lambda: _task_demo("push"),
    "lift with its Z rise": lambda: _task_demo("lift", demo_z_rise_m=0.005),
    "lift without": lambda: _task_demo("lift", demo_z_rise_m=0.0),
    "reuse": lambda: _task_demo("reuse"),
    "start == goal": lambda: _degenerate_demo(0.0),
    "g - y0 = 3e-5": lambda: _degenerate_demo(3e-5),
    "g - y0 = 1e-12": lambda: _degenerate_demo(1e-12),
}


def _library(xi: np.ndarray, dt: float = 0.01):
    """pydmps 0.2 fitted to ``xi``: the object, the forcing target its imitate_path computed, its rollout."""
    dmp = pydmps.DMPs_discrete(n_dmps=6, n_bfs=50, dt=dt, ay=np.full(6, 25.0))
    targets = []
    fit = dmp.gen_weights
    dmp.gen_weights = lambda f_target: (targets.append(f_target.copy()), fit(f_target))[1]
    dmp.imitate_path(xi.T.copy())
    return dmp, targets[0], dmp.rollout()[0]


def _policy(xi: np.ndarray, forcing: str, **kw) -> Policy:
    t = np.arange(xi.shape[0]) * 0.01
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Policy.from_demonstration(t, xi, config=PolicyConfig(forcing=forcing, phase_floor=NO_FLOOR, **kw))


def _grid_times(policy: Policy, n: int) -> np.ndarray:
    """The times of pydmps's rollout samples: after 1, ..., n steps (its y_track starts one step in)."""
    return np.arange(1, n + 1) * policy.grid_dt * policy.duration_s


def _close(ours, theirs, scale_atol=1e-12):
    np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=scale_atol)


@pytest.mark.parametrize("name", INPUTS)
def test_pydmps_0_2_weights_target_and_rollout_equal_the_library(name):
    xi = INPUTS[name]()
    dmp, target, y_track = _library(xi)
    p = _policy(xi, "pydmps-0.2")
    np.testing.assert_array_equal(p.goal, dmp.goal)  # check_offset: the same goal, to the bit
    c = p.config
    path = rel.resample(xi, p.grid_dt)
    _close(rel.forcing_target(path, p.goal, p.grid_dt, c.alpha_z, rel.RELEASES["0.2"]), target)
    _close(p.w_p, dmp.w.T, scale_atol=1e-12 * np.abs(dmp.w).max())
    assert p.grid_dt == dmp.dt and rel.n_steps(p.grid_dt) == dmp.timesteps == 100
    _close(p.rollout(_grid_times(p, dmp.timesteps)), y_track)


def test_pydmps_0_2_on_the_demonstration_s_own_grid_equals_the_library_at_that_dt():
    xi = INPUTS["lift with its Z rise"]()
    p = _policy(xi, "pydmps-0.2", pydmps_dt=None)
    dmp, _, y_track = _library(xi, dt=1.0 / (xi.shape[0] - 1))
    assert rel.n_steps(p.grid_dt) == dmp.timesteps
    _close(p.w_p, dmp.w.T, scale_atol=1e-12 * np.abs(dmp.w).max())
    _close(p.rollout(_grid_times(p, dmp.timesteps)), y_track)


class _Master:
    """pydmps master's DMPs_discrete, loop by loop as its code reads (imitate_path, gen_weights, step)."""

    def __init__(self, xi, dt=0.01, n=50, ay=25.0, ax=1.0):
        self.dt, self.ay, self.by, self.ax = dt, ay, ay / 4.0, ax
        self.c = np.exp(-ax * np.linspace(0, 1, n))
        self.h = n**1.5 / self.c / ax
        self.y0, self.goal = xi[0].copy(), xi[-1].copy()  # no check_offset in master's imitate_path
        steps = int(1.0 / dt)
        s = np.linspace(0, 1, xi.shape[0])
        path = np.array([[np.interp(k * dt, s, xi[:, d]) for k in range(steps)] for d in range(xi.shape[1])])
        dy = np.gradient(path, axis=1) / dt
        ddy = np.gradient(dy, axis=1) / dt
        self.f_target = (ddy - ay * (self.by * (self.goal[:, None] - path) - dy)).T
        x, xs = 1.0, []
        for _ in range(steps):
            xs.append(x)
            x += -ax * x * dt
        xs = np.array(xs)
        psi = np.exp(-self.h * (xs[:, None] - self.c) ** 2)
        self.w = np.zeros((xi.shape[1], n))
        for d in range(xi.shape[1]):
            k = self.goal[d] - self.y0[d]
            for b in range(n):
                self.w[d, b] = np.sum(xs * psi[:, b] * self.f_target[:, d]) / np.sum(xs**2 * psi[:, b])
                if abs(k) > 1e-5:
                    self.w[d, b] /= k
        self.w = np.nan_to_num(self.w)

    def rollout(self, steps):
        y, dy, x, out = self.y0.copy(), np.zeros_like(self.y0), 1.0, []
        for _ in range(steps):
            x += -self.ax * x * self.dt
            psi = np.exp(-self.h * (x - self.c) ** 2)
            for d in range(y.size):
                f = x * (self.goal[d] - self.y0[d]) * np.dot(psi, self.w[d])
                if abs(psi.sum()) > 1e-6:
                    f /= psi.sum()
                ddy = self.ay * (self.by * (self.goal[d] - y[d]) - dy[d]) + f
                dy[d] += ddy * self.dt
                y[d] += dy[d] * self.dt
            out.append(y.copy())
        return np.array(out)


@pytest.mark.parametrize("name", ["push", "lift with its Z rise", "start == goal", "g - y0 = 3e-5", "g - y0 = 1e-12"])
def test_pydmps_master_equals_loops_written_from_its_code(name):
    xi = INPUTS[name]()
    ref = _Master(xi)
    p = _policy(xi, "pydmps-master")
    np.testing.assert_array_equal(p.goal, ref.goal)
    c = p.config
    _close(rel.forcing_target(rel.resample(xi, p.grid_dt), p.goal, p.grid_dt, c.alpha_z, rel.RELEASES["master"]),
           ref.f_target)
    _close(p.w_p, ref.w.T, scale_atol=1e-12 * np.abs(ref.w).max())
    _close(p.rollout(_grid_times(p, 100)), ref.rollout(100))


def test_the_releases_differ_where_the_issue_says_and_the_hybrid_is_neither():
    xi = INPUTS["lift with its Z rise"]()
    r02, master, hybrid = (_policy(xi, f) for f in ("pydmps-0.2", "pydmps-master", "pydmps-hybrid"))
    # 0.2's zero start velocity: its target at sample 1 carries the whole first step's acceleration
    t02 = rel.forcing_target(rel.resample(xi, 0.01), r02.goal, 0.01, 25.0, rel.RELEASES["0.2"])
    tm = rel.forcing_target(rel.resample(xi, 0.01), master.goal, 0.01, 25.0, rel.RELEASES["master"])
    assert np.abs(t02[:3] - tm[:3]).max() > 0.1
    assert not np.allclose(r02.w_p, master.w_p, rtol=1e-3) and not np.allclose(hybrid.w_p, master.w_p, rtol=1e-3)
    const = INPUTS["start == goal"]()
    assert _policy(const, "pydmps-0.2").goal[2] == const[-1, 2] + 1e-4  # check_offset on exact equality
    assert _policy(const, "pydmps-master").goal[2] == const[-1, 2]  # master has no offset
    tiny = INPUTS["g - y0 = 3e-5"]()
    assert _policy(tiny, "pydmps-0.2").goal[2] == tiny[-1, 2]  # 0.2 does not offset a near-equal goal
    assert _policy(tiny, "pydmps-hybrid").goal[2] == tiny[-1, 2] + 1e-4  # the hybrid did, within 1e-4


def test_a_constant_stiffness_update_sums_over_pydmps_s_grid_not_over_the_learning_times():
    xi = INPUTS["push"]()
    t = np.arange(xi.shape[0]) * 0.01
    dK = np.full((t.size, 6), 2.0)
    for forcing, samples in (("pydmps-0.2", 100), ("pydmps-hybrid", t.size), ("shift", None)):
        p = _policy(xi, forcing)
        dw_k, _ = p.increments(t, dK, np.zeros_like(dK))
        # features are a partition of unity, so the raw increments sum to 2 N/m per sample they run over
        expected = 2.0 * samples if samples else 2.0 * p.config.n_features
        np.testing.assert_allclose(dw_k.sum(axis=0), expected, rtol=1e-12)


def test_pydmps_0_2_warns_once_in_one_line_where_it_offsets_or_divides_by_a_tiny_span(monkeypatch):
    monkeypatch.setattr(formulations, "_warned", set())
    for name, category in (("start == goal", GoalOffsetWarning), ("g - y0 = 3e-5", formulations.TinySpanWarning)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            xi = INPUTS[name]()
            for _ in range(2):
                Policy.from_demonstration(np.arange(xi.shape[0]) * 0.01, xi, config=PolicyConfig(forcing="pydmps-0.2"))
        mine = [w for w in caught if issubclass(w.category, category)]
        assert len(mine) == 1 and "\n" not in str(mine[0].message) and " on z" in str(mine[0].message)
        assert mine[0].filename == __file__


def test_older_files_pydmps_reads_as_the_hybrid_and_the_thesis_profile_runs_0_2():
    assert PolicyConfig(forcing="pydmps").forcing == "pydmps-hybrid"
    assert resolve_config("lift", "position-only", profile="thesis").policy.forcing == "pydmps-0.2"
    with pytest.raises(ValueError, match="unknown forcing mode 'pydmps-0.3'"):
        PolicyConfig(forcing="pydmps-0.3")
    with pytest.raises(ValueError, match="pydmps_dt"):
        PolicyConfig(forcing="pydmps-0.2", pydmps_dt=0.0)


def test_the_0_2_reference_between_its_grid_samples_is_as_smooth_as_the_euler_steps_at_1_khz():
    xi = INPUTS["push"]()
    t_ctrl = np.arange(5200) * 0.001

    def max_acceleration(forcing):
        t = np.arange(xi.shape[0]) * 0.01
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = Policy.from_demonstration(t, xi, config=PolicyConfig(forcing=forcing)).rollout(t_ctrl)[:, :3]
        return np.abs(np.gradient(np.gradient(ref, 0.001, axis=0), 0.001, axis=0)).max()

    # straight lines between the 100 grid states (52 ms apart) would reach 3.1 m/s² at their kinks
    assert max_acceleration("pydmps-0.2") < 1.5 * max_acceleration("pydmps-hybrid") < 0.3
