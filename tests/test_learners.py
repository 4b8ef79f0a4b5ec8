"""The four learners: the conformance checker for all (and on a learner that fails it), then each learner's own
behaviour on hand-computed cases."""

import dataclasses

import numpy as np
import pytest

from pastil.checks import CheckError, check_learner
from pastil.learning import LEARNERS, SEGMENT_NAMES, Segment, Update, learner_config, make_learner
from pastil.policy import Policy, PolicyConfig, circle_arc


@pytest.fixture(scope="module")
def setup():
    t, xi = circle_arc()
    policy = Policy.from_demonstration(t, xi, config=PolicyConfig())
    ref = policy.rollout(t)
    nc = ref.copy()
    nc[:, :3] -= 0.02  # 2 cm tracking error under a load
    return t, policy, ref, nc


def _triple(setup, shift_m):
    t, policy, ref, nc = setup
    corr = nc.copy()
    corr[:, 0] += shift_m
    return t, ref, nc, corr, policy


@pytest.mark.parametrize("name", list(LEARNERS))
def test_every_registered_learner_passes_the_checker(name, setup):
    check_learner(name)
    t, ref, nc, corr, policy = _triple(setup, 0.012)
    u = make_learner(name).update(t, ref, nc, corr, policy)
    assert SEGMENT_NAMES[int(u.segment[0, 0])] == "Towards"
    assert policy.updated(u) is not policy


class _Careless:
    """A learner that breaks the contract four ways: random, the wrong shapes, it edits xi_nc, it accepts NaN."""

    def __init__(self):
        self.rng = np.random.default_rng()

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy):
        xi_nc[0, 0] += 1e-3
        dK = self.rng.normal(size=(t_s.size, 6))
        segment = np.zeros((t_s.size, 6), np.int64)
        return Update(dK=dK, dP=dK[:, :3], segment=segment, prev_segment=segment, dw_k=policy.w_k.copy(),
                      dw_p=policy.w_p.copy())

    def state(self):
        return {"history": [1, 2]}


def test_the_learner_checker_lists_every_failure_one_per_line():
    with pytest.raises(CheckError) as caught:
        check_learner(_Careless)
    lines = caught.value.failures
    assert str(caught.value).splitlines()[0] == f"learner _Careless fails {len(lines)} check(s):"
    for expected in ("round 0: dP has shape (521, 3), expected (521, 6)", "round 0: segment is int64, expected int8",
                     "round 0: a second fresh learner's update differs in dK", "state() is not a dict",
                     "update changed its arguments", "a round with a NaN in xi_nc was accepted"):
        assert any(line.startswith(expected) for line in lines), (expected, lines)
    with pytest.raises(CheckError, match="update or state.. on valid rounds raised: AttributeError"):
        check_learner(object)
    with pytest.raises(ValueError, match="unknown learner 'coach'"):
        check_learner("coach")


def test_registry_refuses_unknown_names_and_fields():
    with pytest.raises(ValueError,
                       match="unknown learner 'coach'; expected one of: pastil, ha-pastil, position-only, mean-var"):
        make_learner("coach")
    with pytest.raises(ValueError, match="unknown field"):
        make_learner("pastil", {"gamma": 1.0})
    with pytest.raises(ValueError, match="expected a PastilConfig"):
        make_learner("pastil", learner_config("ha-pastil"))


def test_configs_serialise_and_override_by_name():
    cfg = learner_config("ha-pastil", {"beta": 0.3})
    d = dataclasses.asdict(cfg)
    assert d["beta"] == 0.3 and d["away_beyond_slope"] == 2.0 and d["away_beyond_saturation_m"] == -3.0
    assert make_learner("ha-pastil", d).config == cfg
    assert cfg.rates().gamma == pytest.approx(0.15)


def test_pastil_towards_correction_of_1_cm_raises_stiffness_by_25_n_per_m(setup):
    t, ref, nc, corr, policy = _triple(setup, 0.01)  # x: 1 cm back toward the reference, 2 cm away
    u = make_learner("pastil", {"alpha_n_per_m2": 2500.0}).update(t, ref, nc, corr, policy)
    assert np.all(u.segment[:, 0] == Segment.TOWARDS) and np.all(u.segment[:, 1:] == Segment.NONE)
    np.testing.assert_allclose(u.dK[:, 0], 25.0)
    np.testing.assert_allclose(policy.updated(u).stiffness(t)[:, 0], 75.0, atol=1e-9)
    np.testing.assert_array_equal(u.dP, 0.0)


def test_ha_pastil_history_is_kept_per_timestep_and_updated_every_round(setup):
    t, ref, nc, corr, policy = _triple(setup, 0.01)
    learner = make_learner("ha-pastil", {"alpha_n_per_m2": 2500.0})
    first = learner.update(t, ref, nc, corr, policy)
    assert np.all(first.prev_segment == Segment.UNINITIALIZED)
    np.testing.assert_array_equal(learner.state()["prev_segment"], first.segment)
    corr_none = corr.copy()
    corr_none[260:, 0] = nc[260:, 0]  # no correction in the second half
    second = learner.update(t, ref, nc, corr_none, policy)
    np.testing.assert_array_equal(second.prev_segment, first.segment)
    third = learner.update(t, ref, nc, corr, policy)
    assert np.all(third.prev_segment[260:, 0] == Segment.NONE)
    np.testing.assert_allclose(third.dK[:, 0], 25.0)  # Towards after Towards / after None: alpha |E_a|


def test_ha_pastil_refuses_rounds_of_another_length(setup):
    t, ref, nc, corr, policy = _triple(setup, 0.01)
    learner = make_learner("ha-pastil")
    learner.update(t, ref, nc, corr, policy)
    with pytest.raises(ValueError, match="like the previous ones"):
        learner.update(t[:300], ref[:300], nc[:300], corr[:300], policy)


def test_position_only_rate_follows_consistency(setup):
    t, ref, nc, corr, policy = _triple(setup, 0.01)
    learner = make_learner("position-only")
    # m: 0.5 after one correction (rate 0.5 * (0.5 + 0.25)), 0.75 after two consistent ones; E_a = 1 cm.
    u1 = learner.update(t, ref, nc, corr, policy)
    u2 = learner.update(t, ref, nc, corr, policy)
    np.testing.assert_allclose(u1.dP[:, 0], 0.5 * 0.75 * 0.01)
    np.testing.assert_allclose(u2.dP[:, 0], 0.5 * 0.875 * 0.01)
    learner.update(t, ref, nc, nc, policy)  # an uncorrected round still decays the history: m = 0.375
    opposite = nc.copy()
    opposite[:, 0] -= 0.01
    u4 = learner.update(t, ref, nc, opposite, policy)  # m = 0.1875 - 0.5 = -0.3125
    np.testing.assert_allclose(u4.dP[:, 0], 0.5 * (0.5 + 0.5 * 0.3125) * -0.01)
    assert np.all(u1.dK == 0.0) and np.all(u1.dw_k == 0.0)


def test_mean_var_mean_reference_and_inverse_variance_stiffness(setup):
    t, policy, ref, _ = setup
    corr = ref.copy()
    corr[:, 0] += 0.02
    u = make_learner("mean-var", {"stiffness_variance_n_m": 0.01}).update(t, ref, ref, corr, policy)
    new = policy.updated(u)
    # database {ref, corr}: x mean ref + 1 cm, sigma 1 cm -> K = 0.01 / (1e-4 + 1e-6); y, z agree -> 1500 N/m.
    np.testing.assert_allclose(new.stiffness(t), np.tile([0.01 / 1.01e-4, 1500.0, 1500.0], (t.size, 1)), atol=1e-6)
    mean = ref.copy()
    mean[:, 0] += 0.01
    # The DMP keeps the demonstration's start, so the refit reaches the mean with the spring-damper's lag
    # (omega = 2.4 rad/s): the 1 cm start offset decays without overshoot, to < 10 um after 4 s.
    err = (new.rollout(t) - mean)[:, 0]
    assert err[0] == pytest.approx(-0.01) and np.all(err < 1e-6) and np.max(np.abs(err[400:])) < 1e-5
    np.testing.assert_allclose(new.rollout(t)[:, 1:], mean[:, 1:], atol=1e-5)
    np.testing.assert_allclose(u.dP[:, 0], 0.01)


@pytest.mark.parametrize("name", list(LEARNERS))
def test_bad_triples_are_refused(name, setup):
    t, ref, nc, corr, policy = _triple(setup, 0.01)
    bad = nc.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="finite"):
        make_learner(name).update(t, ref, bad, corr, policy)
    with pytest.raises(ValueError, match="shape"):
        make_learner(name).update(t, ref, nc[:-1], corr, policy)


def test_a_learner_that_forgets_its_loaded_state_is_caught_by_the_checker():
    from pastil.learning.ha_pastil import HaPastil

    class Forgetful(HaPastil):
        def load_state(self, state):
            pass  # continues as if no round had been seen: Table 3.2's previous segments are lost

    with pytest.raises(CheckError, match="round 1: a learner loaded with the state after round 0 differs in .*"
                                         "prev_segment"):
        check_learner(Forgetful)
