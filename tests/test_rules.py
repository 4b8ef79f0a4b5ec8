"""Tables 3.1 and 3.2 row by row on hand-built triples; mirror symmetry; where the rules join and where they jump."""

import itertools

import numpy as np
import pytest

from pastil.learning.rules import ANY, HA_PASTIL_TABLE, PASTIL_TABLE, Rates, apply_table
from pastil.learning.segmentation import SEGMENT_NAMES, Segment, errors_from, segment

B, T, A, N, U = (Segment[n] for n in ("BEYOND", "TOWARDS", "AWAY", "NONE", "UNINITIALIZED"))
RATES = Rates(alpha=2500.0, beta=0.5, gamma=0.25, slope=2.0, saturation_m=-3.0)
THRESHOLD = 0.005
# ref = 0, nc = -2 cm (offset 2 cm); a correction landing in each segment:
REF, NC = 0.0, -0.02
CORR = {B: 0.005, T: -0.008, A: -0.03, N: -0.018}
# By hand. Beyond: Er = 0.005, Ea = 0.025. Towards: Ea = 0.012. Away: Ea = -0.01.
#   offset - |Er| = 0.015 -> 2500 * 0.015 = 37.5;  2 offset - |Er| = 0.035 -> 87.5
#   beta Er = 0.0025, gamma Er = 0.00125; alpha |Ea| = 30 (Towards), 25 (Away); beta Ea = -0.005, gamma Ea = -0.0025
HA_EXPECTED = {
    (B, B): (37.5, 0.0025), (T, B): (37.5, 0.0025), (A, B): (87.5, 0.00125), (N, B): (37.5, 0.00125),
    (U, B): (37.5, 0.0025),
    (B, T): (30.0, 0.0), (T, T): (30.0, 0.0), (A, T): (30.0, 0.0), (N, T): (30.0, 0.0), (U, T): (30.0, 0.0),
    (B, A): (-25.0, -0.0025), (T, A): (-25.0, -0.0025), (A, A): (0.0, -0.005), (N, A): (-25.0, -0.0025),
    (U, A): (0.0, -0.005),
}
# PASTIL, Table 3.1: Beyond alpha|Ea| = 62.5 and beta Er; Towards alpha|Ea|; Away beta Ea.
PASTIL_EXPECTED = {B: (62.5, 0.0025), T: (30.0, 0.0), A: (0.0, -0.005), N: (0.0, 0.0)}


def _apply(table, prev, ref, nc, corr, rates=RATES):
    e = errors_from(np.array([[ref]]), np.array([[nc]]), np.array([[corr]]))
    cur = segment(e, THRESHOLD)
    dK, dP = apply_table(table, e, cur, np.array([[prev]], np.int8), rates)
    return int(cur[0, 0]), float(dK[0, 0]), float(dP[0, 0])


@pytest.mark.parametrize("table", [PASTIL_TABLE, HA_PASTIL_TABLE], ids=["table_3_1", "table_3_2"])
def test_every_previous_current_pair_is_covered_exactly_once(table):
    for prev, cur in itertools.product(ANY, (B, T, A, N)):
        assert sum(prev in r.previous and r.current == cur for r in table) == 1, (prev, cur)


def test_table_3_2_has_the_thesis_sixteen_rows():
    assert len(HA_PASTIL_TABLE) == 16 and HA_PASTIL_TABLE[-1].previous == ANY


@pytest.mark.parametrize("row", HA_PASTIL_TABLE,
                         ids=lambda r: f"{'Any' if len(r.previous) > 1 else SEGMENT_NAMES[r.previous[0]]}-"
                                       f"{SEGMENT_NAMES[r.current]}")
def test_table_3_2_row_by_row(row):
    for prev in row.previous:
        cur, dK, dP = _apply(HA_PASTIL_TABLE, prev, REF, NC, CORR[row.current])
        assert cur == row.current
        expected = (0.0, 0.0) if row.current == N else HA_EXPECTED[(prev, row.current)]
        assert (dK, dP) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("row", PASTIL_TABLE, ids=lambda r: SEGMENT_NAMES[r.current])
def test_table_3_1_row_by_row(row):
    for prev in ANY:
        cur, dK, dP = _apply(PASTIL_TABLE, prev, REF, NC, CORR[row.current])
        assert cur == row.current
        assert (dK, dP) == pytest.approx(PASTIL_EXPECTED[row.current], abs=1e-12)


def test_max_and_saturation_terms_bind_where_the_thesis_says():
    # Beyond far past the reference: |Er| = 3 cm > offset 2 cm.
    assert _apply(HA_PASTIL_TABLE, B, REF, NC, 0.03)[1] == pytest.approx(0.0)  # max(0, -0.01)
    assert _apply(HA_PASTIL_TABLE, U, REF, NC, 0.03)[1] == pytest.approx(0.0)
    assert _apply(HA_PASTIL_TABLE, T, REF, NC, 0.03)[1] == pytest.approx(-25.0)  # 2500 * (0.02 - 0.03)
    assert _apply(HA_PASTIL_TABLE, N, REF, NC, 0.03)[1] == pytest.approx(-25.0)
    # Away-Beyond saturates at -3 (units of E, metres): offset 0.1, Er = 3.5 -> max(-3, 0.2 - 3.5) = -3.
    assert _apply(HA_PASTIL_TABLE, A, 0.0, -0.1, 3.5)[1] == pytest.approx(-3.0 * 2500.0)
    assert _apply(HA_PASTIL_TABLE, A, 0.0, -0.1, 0.25)[1] == pytest.approx(2500.0 * (0.2 - 0.25))


@pytest.mark.parametrize("table", [PASTIL_TABLE, HA_PASTIL_TABLE], ids=["table_3_1", "table_3_2"])
def test_mirror_symmetry_same_dK_opposite_dP(table):
    rng = np.random.default_rng(11)
    ref, nc, corr = (rng.normal(0.0, 0.03, (400, 6)) for _ in range(3))
    prev = rng.integers(0, 5, (400, 6)).astype(np.int8)

    def run(sign):
        e = errors_from(sign * ref, sign * nc, sign * corr)
        return apply_table(table, e, segment(e, THRESHOLD), prev, RATES)

    (dK, dP), (dK_m, dP_m) = run(1.0), run(-1.0)
    assert np.abs(dK).max() > 1.0
    np.testing.assert_allclose(dK_m, dK, atol=1e-9)
    np.testing.assert_allclose(dP_m, -dP, atol=1e-12)


def _limits(table, prev, at, eps=1e-9):
    """dK and dP just below and just above corr = ``at`` with ref 0, nc -2 cm, no None band."""
    e = errors_from(np.zeros((2, 1)), np.full((2, 1), NC), np.array([[at - eps], [at + eps]]))
    dK, dP = apply_table(table, e, segment(e, 0.0), np.full((2, 1), prev, np.int8), RATES)
    return dK[:, 0], dP[:, 0]


@pytest.mark.parametrize("prev", ANY, ids=lambda p: SEGMENT_NAMES[p])
def test_rules_join_without_a_jump_at_the_execution(prev):
    dK, dP = _limits(HA_PASTIL_TABLE, prev, NC)  # Towards (above) meets Away (below); both vanish with E_a
    np.testing.assert_allclose(dK, 0.0, atol=1e-5)
    np.testing.assert_allclose(dP, 0.0, atol=1e-9)


@pytest.mark.parametrize("prev", [B, T, N, U], ids=lambda p: SEGMENT_NAMES[p])
def test_rules_join_without_a_jump_at_the_reference(prev):
    dK, dP = _limits(HA_PASTIL_TABLE, prev, 0.0)  # Towards (below) meets Beyond (above): alpha * offset
    np.testing.assert_allclose(dK, 2500.0 * 0.02, atol=1e-4)
    np.testing.assert_allclose(dP, 0.0, atol=1e-9)


def test_away_then_beyond_jumps_at_the_reference_by_alpha_offset():
    # Documented, not hidden: Towards gives alpha*offset, Beyond 2*alpha*offset (Fig. 3.6's slope of 2).
    dK, dP = _limits(HA_PASTIL_TABLE, A, 0.0)
    np.testing.assert_allclose(dK, [2500.0 * 0.02, 2 * 2500.0 * 0.02], atol=1e-4)
    np.testing.assert_allclose(dP, 0.0, atol=1e-9)


def test_pastil_joins_at_reference_and_execution():
    for at, value in ((0.0, 2500.0 * 0.02), (NC, 0.0)):
        dK, dP = _limits(PASTIL_TABLE, U, at)
        np.testing.assert_allclose(dK, value, atol=1e-4)
        np.testing.assert_allclose(dP, 0.0, atol=1e-9)


def test_none_band_edge_jumps_by_alpha_threshold():
    # Entering the None band from Towards, dK drops from alpha * threshold to 0 (a small, documented jump).
    edge = NC + THRESHOLD
    _, dK_in, _ = _apply(HA_PASTIL_TABLE, T, REF, NC, edge - 1e-9)
    _, dK_out, _ = _apply(HA_PASTIL_TABLE, T, REF, NC, edge + 1e-9)
    assert dK_in == 0.0 and dK_out == pytest.approx(2500.0 * THRESHOLD, abs=1e-4)
