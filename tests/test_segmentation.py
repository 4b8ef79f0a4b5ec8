"""Segmentation of the correction space (eqs. 3.2-3.3) on hand-built cases, boundaries and mirror symmetry."""

import warnings

import numpy as np
import pytest

from pastil.learning.segmentation import SEGMENT_NAMES, Segment, errors_from, segment


def _one(ref, nc, corr, threshold=0.005):
    e = errors_from(np.array([[ref]]), np.array([[nc]]), np.array([[corr]]))
    return SEGMENT_NAMES[int(segment(e, threshold)[0, 0])], float(e.lambda_seg[0, 0])


@pytest.mark.parametrize(
    "corr, name, lam",
    [
        (0.005, "Beyond", -0.5),  # past the reference, on the far side from nc
        (-0.004, "Towards", 0.4),  # between nc (-1 cm) and ref, |E_a| = 6 mm
        (0.0, "Towards", 0.0),  # lambda = 0: lands on the reference
        (-0.02, "Away", 2.0),  # past nc, away from the reference
        (-0.012, "None", 1.2),  # |E_a| = 2 mm <= 5 mm threshold
    ],
)
def test_hand_cases_with_ref_0_and_nc_minus_1_cm(corr, name, lam):
    got, got_lam = _one(0.0, -0.01, corr)
    assert got == name
    assert got_lam == pytest.approx(lam)


def test_lambda_one_is_none_even_without_threshold():
    assert _one(0.0, -0.01, -0.01, threshold=0.0)[0] == "None"


def test_threshold_boundary_is_none():
    assert _one(0.0, -0.01, -0.005 + 1e-12, threshold=0.005)[0] == "Towards"
    assert _one(0.0, 0.0, 0.005, threshold=0.005)[0] == "None"


def test_nc_equal_to_ref_is_away_without_division_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _one(0.1, 0.1, 0.13) == ("Away", np.inf)
        assert _one(0.1, 0.1, 0.07) == ("Away", np.inf)
        assert _one(0.1, 0.1, 0.1) == ("None", 1.0)


def test_segments_are_mirror_symmetric_and_vectorised():
    rng = np.random.default_rng(3)
    ref, nc, corr = (rng.normal(0.0, 0.02, (200, 6)) for _ in range(3))
    seg = segment(errors_from(ref, nc, corr), 0.005)
    np.testing.assert_array_equal(seg, segment(errors_from(-ref, -nc, -corr), 0.005))
    assert seg.dtype == np.int8 and seg.shape == (200, 6)
    assert set(np.unique(seg)) == {Segment.BEYOND, Segment.TOWARDS, Segment.AWAY, Segment.NONE}


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError, match=r"xi_nc of shape \(3, 6\)"):
        errors_from(np.zeros((3, 6)), np.zeros((4, 6)), np.zeros((3, 6)))
    with pytest.raises(ValueError, match="finite"):
        errors_from(np.zeros((3, 6)), np.zeros((3, 6)), np.full((3, 6), np.inf))
    with pytest.raises(ValueError, match="none_threshold_m"):
        segment(errors_from(*(np.zeros((3, 6)),) * 3), -1.0)
