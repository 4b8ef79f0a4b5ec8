"""Shared fixtures: one small reproduction, made once per test session, for the analysis and the docs."""

import contextlib
import fcntl
import importlib.util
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
#: seeds) with short learning, so every figure and table has its data. One round is the fewest with a learning curve
#: (round 0, then the final execution after one update); measured against two rounds: the same 144 promised files,
#: the same two claims left undecided (they need later rounds), in 335 s instead of about 470 s on 2 cores.
SMOKE_ROUNDS = 1


#: Both engines of :data:`pastil.sim.engines.ENGINES`; MuJoCo's cases skip where the mujoco extra is missing.
ENGINES = ("pybullet", pytest.param("mujoco", marks=pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None, reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")))


@pytest.fixture(params=ENGINES)
def engine(request) -> str:
    """The name of a physics engine: a test taking it runs on each."""
    return request.param


@pytest.fixture(scope="session")
def reproduction(tmp_path_factory):
    """``pastil reproduce --rounds 1`` in a temporary folder, on a coarser interaction-force study
    (:data:`SMOKE_FORCES_N`) and fewer repeated executions (:data:`SMOKE_REPETITIONS`): (folder, what it printed).

    Made once per test session, however many pytest-xdist workers run it: the first worker to need it makes it
    under a lock in the folder the workers share, the others wait for it and read it. Its users only read it (a test
    that reruns the reproduction does so on a copy).
    """
    from pastil.experiments.reproduce import reproduce

    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    out, printed_file = shared / "reproduction", shared / "reproduction.printed"
    with open(shared / "reproduction.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not printed_file.is_file():  # written last: a reproduction that failed is made again, and fails again
            for studies, profile in ((out / "studies", "default"), (out / "profile-thesis" / "studies", "thesis")):
                _smaller_studies(studies, profile)
            printed = io.StringIO()
            with contextlib.redirect_stdout(printed):
                reproduce(out, rounds=SMOKE_ROUNDS, workers=2)
            printed_file.write_text(printed.getvalue())
    return out, printed_file.read_text()


#: The interaction-force trials of the small reproduction: 4 forces x 4 stiffnesses at both poses instead of the
#: study's 10 x 7, with what its claims read (297 N with stiffness in [50, 1500] N/m; trials off the floor at both
#: poses) and a stiffness above the policy's bound, as the study has. The full study is the reproduction's costliest
#: (140 trials of 3 s, over a minute of one core); the interrupt tests start it, and tests/test_controller_studies.py
#: checks its file on a small grid.
SMOKE_FORCES_N = (1.0, 50.0, 297.0, 500.0)
SMOKE_STIFFNESS_N_PER_M = (50.0, 500.0, 1500.0, 2000.0)
#: Executions in a row of the small reproduction's repeatability study: 3 instead of 20 (each 5.2 s), a spread over
#: repetitions all the same, as its claim and figure read it; tests/test_controller_studies.py checks the whole study.
SMOKE_REPETITIONS = 3


def _smaller_studies(studies, profile: str):
    """The interaction-force study on :data:`SMOKE_FORCES_N` x :data:`SMOKE_STIFFNESS_N_PER_M` and the repeatability
    study of :data:`SMOKE_REPETITIONS` under ``profile``, and their figures, in ``studies``: the reproduction keeps a
    complete study file (as after an interrupted run) and draws the rest."""
    from analysis.figures import study_figures
    from pastil.studies import interaction_forces, repeatability
    from pastil.studies.setup import StudySetup

    setup = StudySetup(profile=profile)
    for path in (interaction_forces.run(studies, forces_n=SMOKE_FORCES_N, stiffness_n_per_m=SMOKE_STIFFNESS_N_PER_M,
                                        setup=setup),
                 repeatability.run(studies, repetitions=SMOKE_REPETITIONS, setup=setup)):
        study_figures(path, studies / "figures")


def pytest_collection_modifyitems(items):
    """Tiers and workers (setup.cfg's markers): a test of the small reproduction, of the docs or of a display is
    slow wherever it is (plain ``pytest`` and ``make test-fast`` leave it out).

    Under pytest-xdist (``make test``: ``--dist loadgroup``) the docs' tests run on one worker, which builds the site
    once. The display tests do not run under xdist at all (the Makefile runs them after, in one process): they share
    one virtual display, which two workers would each start and stop.
    """
    for item in items:
        if ("reproduction" in getattr(item, "fixturenames", ()) or item.get_closest_marker("docs")
                or item.get_closest_marker("gui")):
            item.add_marker(pytest.mark.slow)
        if item.get_closest_marker("docs"):
            item.add_marker(pytest.mark.xdist_group("docs"))
