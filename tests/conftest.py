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
    """A test of the small reproduction is slow wherever it is (``make test-fast`` leaves it out): the fixture
    runs the whole smoke reproduction."""
    for item in items:
        if "reproduction" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)
