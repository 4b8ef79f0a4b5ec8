"""Shared fixtures: one small reproduction, made once per test session, for the analysis and the docs."""

import contextlib
import io
import os

import pytest

from pastil._util.threads import limit_blas_threads

# The test session is pastil's own process, like the command line: one BLAS thread (set before numpy loads) and
# figures drawn into files only, for the tests and the sweep workers they start (the docs build, a user's program,
# gets the backend back: tests/test_docs.py).
limit_blas_threads()
os.environ.setdefault("MPLBACKEND", "Agg")

#: Rounds of every run of the small reproduction: the quick preset's grid (every task, learner and ablation, two
#: seeds) with short learning, so every figure and table has its data within a minute on two cores. Two rounds are
#: the fewest with a learning curve (round 0, round 1, the final execution after two updates).
SMOKE_ROUNDS = 2


@pytest.fixture(scope="session")
def reproduction(tmp_path_factory):
    """``pastil reproduce --rounds 2`` in a temporary folder: (folder, what it printed)."""
    from pastil.experiments.reproduce import reproduce

    out = tmp_path_factory.mktemp("reproduction")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        reproduce(out, rounds=SMOKE_ROUNDS, workers=2)
    return out, printed.getvalue()


def pytest_collection_modifyitems(items):
    """Tiers and workers (setup.cfg's markers): a test of the small reproduction, of the docs or of a display is
    slow wherever it is (plain ``pytest`` and ``make test-fast`` leave it out).

    Under pytest-xdist (``make test``: ``--dist loadgroup``) every user of the small reproduction runs on one worker,
    which makes it once (each worker would otherwise make its own). The display tests do not run under xdist at all
    (the Makefile runs them after, in one process): PyBullet's ``connect(GUI)`` never returns in an xdist worker,
    measured here, where the same tests pass in one process in 17 s.
    """
    for item in items:
        uses_reproduction = "reproduction" in getattr(item, "fixturenames", ())
        if uses_reproduction or item.get_closest_marker("docs") or item.get_closest_marker("gui"):
            item.add_marker(pytest.mark.slow)
        if uses_reproduction:
            item.add_marker(pytest.mark.xdist_group("reproduction"))
