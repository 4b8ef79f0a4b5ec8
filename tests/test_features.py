"""Features: partition of unity, centres in normalised time, a well-conditioned design matrix."""

import numpy as np
import pytest

from pastil.policy.dmp import phase_gate
from pastil.policy.features import check_time_grid, features_at, rbf_features


def test_rows_sum_to_one_and_uniform_weights_give_uniform_profile():
    phi = rbf_features(np.linspace(-0.2, 1.2, 301), 50)
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(phi @ np.full(50, 73.0), 73.0, atol=1e-10)


def test_at_each_centre_in_normalised_time_its_own_feature_dominates():
    n = 11
    phi = rbf_features(np.linspace(0.0, 1.0, n), n)
    np.testing.assert_array_equal(np.argmax(phi, axis=1), np.arange(n))


def test_design_matrix_is_well_conditioned_despite_phase_floor():
    # 100 Hz over 5.19 s, as the run learns; the gated design matrix of the fit.
    t = np.arange(520) / 100.0
    tau = t[-1]
    gate = phase_gate(t, tau, 1.0, 0.4)
    design = gate[:, None] * features_at(t, tau, 50)
    assert np.linalg.cond(design) < 1e3
    # Centres spaced in the phase x = exp(-4.6 t / tau) collapse where the floor holds x at 0.4: every centre
    # below 0.4 sees the same constant input, so those features coincide and the matrix is singular.
    x = np.maximum(np.exp(-4.6 * t / tau), 0.4)
    centres = np.exp(-4.6 * np.linspace(0, 1, 50))
    psi = np.exp(-0.5 * ((x[:, None] - centres[None, :]) / 0.02) ** 2) + 1e-300
    assert np.linalg.cond(psi / psi.sum(axis=1, keepdims=True)) > 1e12


def test_cached_grid_features_equal_direct_and_are_read_only():
    t = np.arange(5200) / 1000.0
    phi = features_at(t, 5.19, 50)
    np.testing.assert_allclose(phi, rbf_features(t / 5.19, 50), atol=1e-13)
    assert features_at(t, 5.19, 50) is phi and not phi.flags.writeable


@pytest.mark.parametrize(
    "t, match",
    [
        (np.array([0.0, np.nan, 0.2]), "finite"),
        (np.array([0.0, 0.2, 0.1]), "increasing"),
        (np.zeros((3, 2)), "shape"),
    ],
)
def test_bad_time_grids_are_refused(t, match):
    with pytest.raises(ValueError, match=match):
        check_time_grid(t)


def test_rollout_grid_must_be_uniform_from_zero():
    with pytest.raises(ValueError, match="uniformly"):
        check_time_grid(np.array([0.0, 0.1, 0.3]), uniform=True)
    with pytest.raises(ValueError, match="starting at 0"):
        check_time_grid(np.array([0.1, 0.2, 0.3]), uniform=True)


def test_bad_feature_count_is_refused():
    with pytest.raises(ValueError, match="n_features"):
        rbf_features(np.zeros(3), 1)
