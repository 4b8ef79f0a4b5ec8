"""Sweeps: the grid, resume after a real SIGKILL or SIGINT, bit-identical data on 1 or 2 workers and on Dask,
failures reported, bad input refused in one line. Tiny runs (1 s episodes, 1 round) keep the file fast."""

from __future__ import annotations

import csv
import json
import multiprocessing
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from pastil.cli import main
from pastil.dataset import open_run
from pastil.errors import DataFileError, PastilError
from pastil.experiments.sweep import (
    PRESETS,
    Block,
    Grid,
    load_grid,
    parse_seeds,
    resolve_runs,
    run_sweep,
)
from pastil.experiments.sweep.executor import open_backend

#: Simulates whole runs or sweeps: the full tier only (`make test`), not `make test-fast`; on one xdist worker, so
#: that the module's sweeps (its fixtures) are made once, not once per worker (the reference sweep was made twice).
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group(__name__)]


GRID_TOML = """
[[block]]
tasks = ["push", "lift", "reuse"]
learners = ["ha-pastil"]
seeds = "0-1"
rounds = 1
set = ["task.duration_s=2.5"]

[[block]]
tasks = "reuse"
learners = ["ha-pastil"]
variants = ["constant-stiffness-eval"]
seeds = [0]
rounds = 1
set = ["task.duration_s=2.5"]
"""
N_RUNS = 7


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grid") / "tiny.toml"
    path.write_text(GRID_TOML)
    return path


@pytest.fixture(scope="module")
def reference(grid_file, tmp_path_factory) -> Path:
    """An uninterrupted sweep of the tiny grid on two local workers."""
    out = tmp_path_factory.mktemp("reference")
    summary = run_sweep(load_grid(grid_file), out, workers=2, progress=None)
    assert (summary.done, summary.skipped, summary.failed, summary.interrupted) == (N_RUNS, 0, [], False)
    return out


def _content(path: Path) -> dict:
    """Every dataset and attribute of a run file, but its creation time."""
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                items[name] = obj[()]
            for key, value in obj.attrs.items():
                items[f"{name}@{key}"] = value
        visit("/", f)
        f.visititems(visit)
    items.pop("/@created_utc")
    return items


def assert_same_runs(a: Path, b: Path, n_runs: int = N_RUNS) -> None:
    files_a = sorted(p.name for p in (a / "runs").iterdir())
    files_b = sorted(p.name for p in (b / "runs").iterdir())
    assert files_a == files_b and len(files_a) == n_runs  # every run exactly once, nothing else (no temp file)
    for name in files_a:
        ca, cb = _content(a / "runs" / name), _content(b / "runs" / name)
        assert ca.keys() == cb.keys(), name
        for key in ca:
            assert np.array_equal(ca[key], cb[key]), f"{name}: {key} differs"


def _statuses(out: Path) -> list[str]:
    return [r["status"] for r in json.loads((out / "manifest.json").read_text())["runs"]]


# ------------------------------------------------------------------------------------------------- the grid

def test_seed_ranges_expand_in_order_and_bad_ones_are_refused():
    assert parse_seeds("0-3,7,2") == (0, 1, 2, 3, 7)
    assert parse_seeds([4, 1]) == (4, 1) and parse_seeds(5) == (5,)
    bad_cases = [("5-2", "descending"), ("-1", ">= 0"), ("a", "integers"), ("1.5", "integers"), ("", "integers")]
    for bad, words in bad_cases:
        with pytest.raises(ValueError, match=words):
            parse_seeds(bad)


def test_thesis_preset_is_the_chapter_5_grid_with_the_ablations():
    runs = resolve_runs(PRESETS["thesis"])

    def count(**kw):
        return sum(all(getattr(r, k) == v for k, v in kw.items()) for r in runs)

    assert len(runs) == 2 * 4 * 20 + 4 * 10 + 3 * 10
    assert count(task="push") == count(task="lift") == 80 and count(task="reuse", variant="default") == 40
    for variant in ("high-initial-stiffness", "no-stiffness-learning", "constant-stiffness-eval"):
        assert count(task="reuse", learner="ha-pastil", variant=variant) == 10
    assert {r.seed for r in runs if r.task == "reuse"} == set(range(10))
    assert len({r.key for r in runs}) == len({r.file_name for r in runs}) == len(runs)
    # the variants' configurations differ, hence their keys' hashes
    ablation = {r.variant: r.config_hash for r in runs if r.task == "reuse" and r.learner == "ha-pastil"}
    assert len(set(ablation.values())) == 4
    # quick: the same runs with two seeds
    quick = resolve_runs(PRESETS["quick"])
    assert {r.key for r in quick} == {r.key for r in runs if r.seed < 2} and len(quick) == 30


def test_grid_file_with_an_unknown_key_or_conflicting_blocks_is_refused(tmp_path, grid_file):
    assert len(resolve_runs(load_grid(grid_file))) == N_RUNS
    bad = tmp_path / "bad.toml"
    bad.write_text('tasks = ["push"]\nseed = "0-3"\n')
    with pytest.raises(ValueError, match=r"unknown grid key\(s\) \['seed'\]"):
        load_grid(bad)
    clash = Grid((Block(tasks=("push",), learners=("pastil",)),
                  Block(tasks=("push",), learners=("pastil",), assignments=("task.duration_s=3.0",))))
    with pytest.raises(ValueError, match="two configurations"):
        resolve_runs(clash)


def test_command_line_refuses_bad_input_in_one_line(tmp_path, capsys, reference):
    cases = [
        (["--preset", "nope"], "unknown preset 'nope'"),
        (["--tasks", "push", "--seeds", "5-2"], "descending"),
        (["--tasks", "push", "--learners", "sgd"], "unknown learner"),
        (["--preset", "quick", "--seeds", "0-3"], "cannot change a preset"),
        # another sweep's manifest in the output directory
        (["--tasks", "push", "--out", str(reference)], "holds another sweep"),
    ]
    for argv, words in cases:
        code = main(["sweep", "--out", str(tmp_path / "x"), *argv] if "--out" not in argv else ["sweep", *argv])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 1 and len(err) == 1 and words in err[0], (argv, err)
    assert _statuses(reference) == ["done"] * N_RUNS  # the refused sweep left the reference untouched


def test_unreachable_scheduler_fails_with_one_clear_line_within_seconds():
    pytest.importorskip("distributed")
    start = time.perf_counter()
    message = r"cannot reach the Dask scheduler at tcp://127.0.0.1:9 within 2 s"
    with pytest.raises(PastilError, match=message), open_backend(1, "tcp://127.0.0.1:9", timeout_s=2.0):
        pass
    assert time.perf_counter() - start < 15  # a bounded wait, not a hang


def test_scheduler_without_dask_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(PastilError, match=r"pip install 'pastil\[cluster\]'"), open_backend(1, "local"):
        pass


# ---------------------------------------------------------------------------------------------- determinism

def test_one_worker_and_a_rerun_give_bit_identical_files(reference, grid_file, tmp_path):
    summary = run_sweep(load_grid(grid_file), tmp_path, workers=1, progress=None)
    assert summary.done == N_RUNS
    assert_same_runs(reference, tmp_path)
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "runs").iterdir()}
    again = run_sweep(load_grid(grid_file), tmp_path, workers=1, progress=None)
    assert (again.done, again.skipped) == (0, N_RUNS)
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "runs").iterdir()} == before


def test_dask_local_cluster_gives_bit_identical_files(reference, grid_file, tmp_path):
    pytest.importorskip("distributed")
    summary = run_sweep(load_grid(grid_file), tmp_path, workers=2, scheduler="local", progress=None)
    assert summary.done == N_RUNS and "Dask LocalCluster" in summary.backend
    assert_same_runs(reference, tmp_path)


# ------------------------------------------------------------------------------------------ kill and resume

def _start(grid_file: Path, out: Path, err_path: Path) -> subprocess.Popen:
    # Ctrl-C as on a terminal, even when the test session itself was started in the background (where a shell
    # without job control starts it with SIGINT ignored, which its children inherit)
    return subprocess.Popen([sys.executable, "-m", "pastil", "sweep", "--grid", str(grid_file), "--workers", "1",
                             "--out", str(out)], stdout=subprocess.DEVNULL, stderr=open(err_path, "w"),
                            preexec_fn=_default_sigint)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_files(proc: subprocess.Popen, out: Path, n: int) -> None:
    deadline = time.monotonic() + 60
    while len(list((out / "runs").glob("*.h5"))) < n and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)


def test_sigkill_part_way_then_rerun_completes_each_run_once_identical(reference, grid_file, tmp_path):
    out = tmp_path / "sweep"
    proc = _start(grid_file, out, tmp_path / "err")
    _wait_for_files(proc, out, 2)
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(timeout=10) == -signal.SIGKILL
    complete = sorted((out / "runs").glob("*.h5"))
    assert 2 <= len(complete) < N_RUNS, "the sweep was not killed part-way"
    # what a crash can leave: a temporary file, and (worse than atomic writes allow) a torn run file
    (out / "runs" / ".lift_ha-pastil_default_seed001.h5.partial-99999").write_bytes(b"\x89HDF half")
    torn = complete[0]
    torn.write_bytes(torn.read_bytes()[: torn.stat().st_size // 2])
    with pytest.raises(DataFileError):
        open_run(torn).close()
    summary = run_sweep(load_grid(grid_file), out, workers=2, progress=None)
    assert summary.skipped == len(complete) - 1 and summary.done == N_RUNS - summary.skipped
    assert _statuses(out) == ["done"] * N_RUNS
    assert_same_runs(reference, out)


def test_sigint_stops_cleanly_with_exit_130_and_the_rerun_completes_identical(reference, grid_file, tmp_path):
    out = tmp_path / "sweep"
    proc = _start(grid_file, out, tmp_path / "err")
    _wait_for_files(proc, out, 1)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 130
    last = (tmp_path / "err").read_text().strip().splitlines()[-1]
    assert last.startswith("pastil: interrupted;") and "rerun the same command to resume" in last
    files = sorted((out / "runs").iterdir())
    assert 1 <= len(files) < N_RUNS, "the sweep was not interrupted part-way"
    for path in files:  # nothing partial left, nothing looking complete that is not
        assert path.suffix == ".h5"
        open_run(path).close()
    manifest = json.loads((out / "manifest.json").read_text())
    done = {r["file"] for r in manifest["runs"] if r["status"] == "done"}
    assert done <= {f"runs/{p.name}" for p in files} and "pending" in _statuses(out)
    assert main(["sweep", "--grid", str(grid_file), "--workers", "2", "--out", str(out)]) == 0
    assert_same_runs(reference, out)


def test_stopping_the_local_pool_ends_a_running_task_at_once():
    # after Ctrl-C the running runs' results are not wanted: their workers must not compute on to the end
    with open_backend(workers=1) as backend:
        future = backend.executor.submit(time.sleep, 600)
        deadline = time.monotonic() + 30
        while not future.running() and time.monotonic() < deadline:
            time.sleep(0.05)
        workers = multiprocessing.active_children()  # the pool's worker processes
        assert workers
        backend.stop_now()
        for proc in workers:
            # the executor's own thread may reap the ended worker first, leaving proc.exitcode None although the
            # process is gone, so the test looks for the process itself
            deadline = time.monotonic() + 30
            while proc.exitcode is None and Path(f"/proc/{proc.pid}").exists() and time.monotonic() < deadline:
                time.sleep(0.05)
            assert proc.exitcode is not None or not Path(f"/proc/{proc.pid}").exists(), "a worker was left computing"


# ------------------------------------------------------------------------------------- failures and inspect

def test_a_failing_run_is_reported_and_the_sweep_goes_on(tmp_path, capsys):
    # a parameter that only fails in the run itself: a stiffness bound of 1e7 N/m is honoured (by the policy, the
    # controller and c_s), and the arm held at 1e7 N/m diverges
    grid = tmp_path / "grid.toml"
    grid.write_text('[[block]]\ntasks = "push"\nlearners = "ha-pastil"\nseeds = "0-1"\nrounds = 1\n'
                    'set = ["task.duration_s=2.5"]\n'
                    '[[block]]\ntasks = "push"\nlearners = "pastil"\nseeds = [0]\nrounds = 1\n'
                    'set = ["task.duration_s=2.5", "policy.stiffness_max_n_per_m=1e7", '
                    '"policy.initial_stiffness_n_per_m=1e7"]\n')
    out = tmp_path / "sweep"
    assert main(["sweep", "--grid", str(grid), "--workers", "2", "--out", str(out)]) == 1
    text = capsys.readouterr().out
    assert "2 done, 0 skipped (already complete), 1 failed of 3" in text
    assert "push_pastil_default_seed000.h5: UnstableSimulationError: unstable simulation" in text
    with open(out / "failures.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["file"], r["seed"]) for r in rows] == [("runs/push_pastil_default_seed000.h5", "0")]
    assert "round 0, xi_nc" in rows[0]["reason"]
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["push_ha-pastil_default_seed000.h5",
                                                                 "push_ha-pastil_default_seed001.h5"]
    assert main(["inspect", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "2 done, 1 failed, 0 pending" in shown and "push / pastil     0/1/0" in shown
    assert "push_pastil_default_seed000.h5: UnstableSimulationError" in shown
    # the analysis of the folder names the missing run and averages over the runs that exist, saying how many
    assert main(["figures", str(out), "--out", str(tmp_path / "figures")]) == 0
    err = capsys.readouterr().err
    assert "1 of the sweep's 3 runs have no complete file and are left out: runs/push_pastil_default_seed000.h5" in err
    table = (tmp_path / "figures" / "table_5_1.md").read_text()
    assert [row.split(" | ")[:2] for row in table.splitlines()[2:]] == [["| ha-pastil", "2"]]


def test_a_sweep_an_older_pastil_made_resumes_with_every_run_kept(reference, grid_file, tmp_path):
    # what a pastil before the engine setting left: files whose configurations lack it, and a manifest whose run
    # keys hash those configurations
    import shutil

    out = Path(shutil.copytree(reference, tmp_path / "older"))
    for path in sorted((out / "runs").glob("*.h5")):
        with h5py.File(path, "r+") as f:
            config = json.loads(f.attrs["config"])
            del config["engine"]
            f.attrs["config"] = json.dumps(config)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["grid_hash"] = "0123456789abcdef"
    for run in manifest["runs"]:
        run["config_hash"], run["key"] = "000000000000", run["key"][:-12] + "000000000000"
    (out / "manifest.json").write_text(json.dumps(manifest))
    summary = run_sweep(load_grid(grid_file), out, workers=1, progress=None)
    assert (summary.done, summary.skipped, summary.failed) == (0, N_RUNS, [])
    resumed = json.loads((out / "manifest.json").read_text())
    assert resumed["created_utc"] == manifest["created_utc"] and resumed["grid_hash"] != manifest["grid_hash"]
    assert [r["wall_s"] for r in resumed["runs"]] == [r["wall_s"] for r in manifest["runs"]]  # measurements kept
    # another grid in the same folder is still another sweep
    with pytest.raises(PastilError, match="holds another sweep"):
        run_sweep(load_grid(grid_file).with_overrides(rounds=2), out, workers=1, progress=None)


def test_a_file_written_before_a_setting_existed_counts_as_made_with_its_default():
    from pastil import config as cfgmod
    from pastil.config.run_config import resolve_config
    from pastil.dataset import same_config

    def stored(**assign):
        cfg = resolve_config("push", "pastil", assignments=[f"{k}={v}" for k, v in assign.items()])
        return json.loads(json.dumps(cfgmod.to_dict(cfg) | {"task_name": "push", "learner_name": "pastil"}))

    wanted, old = stored(), stored()
    del old["teacher"], old["controller"]["damping_ratio"]  # an older pastil had neither setting
    assert same_config(old, wanted, "push", "pastil")
    # ... but not when the run asks for another value of the missing setting, or the file has a setting it lacks
    assert not same_config(old, stored(**{"controller.damping_ratio": 0.5}), "push", "pastil")
    removed = dict(wanted)
    del removed["teacher"]
    assert not same_config(wanted, removed, "push", "pastil")
    assert not same_config(old | {"rounds": 3}, wanted, "push", "pastil")
