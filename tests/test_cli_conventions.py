"""Unix conventions: --version, data on stdout and diagnostics on stderr, a closed pipe is no error, one seed
syntax, and ``inspect`` of a plain folder and as JSON."""

from __future__ import annotations

import dataclasses
import io
import json
import os
import sys
import types

import numpy as np
import pytest

import analysis.attribution_table
import analysis.figures
import analysis.sensitivity
import analysis.tables
from pastil import __version__
from pastil.cli import main
from pastil.dataset import write_run
from pastil.errors import PastilError
from pastil.experiments.sweep.grid import parse_seeds
from pastil.io import manifest
from pastil.run import Execution, Stage
from test_dataset import synthetic_run


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out == f"pastil {__version__}\n"


def test_a_closed_pipe_ends_quietly_with_status_0(tmp_path, monkeypatch, capsys):
    path = write_run(tmp_path / "run.h5", synthetic_run())
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader left, as `head -1` does
    stdout = os.fdopen(write_end, "w")
    monkeypatch.setattr(sys, "stdout", stdout)
    try:
        assert main(["inspect", str(path), str(path)]) == 0
        stdout.write("more")
        stdout.flush()  # now goes nowhere instead of raising again at the interpreter's exit
    finally:
        stdout.close()
    assert capsys.readouterr().err == ""


def test_every_seeds_option_takes_the_sweep_syntax(tmp_path, monkeypatch):
    import pastil.experiments.attribution
    import pastil.experiments.sweep
    import pastil.run

    seen = {}
    summary = types.SimpleNamespace(interrupted=False, failed=[], lines=lambda: ["done"])

    def sweep(grid, *args, **kwargs):
        seen["sweep"] = grid.blocks[0].seeds
        return summary

    def run(task, learner, cfg, seed, **kwargs):
        seen["run"] = seed
        return synthetic_run()

    monkeypatch.setattr(pastil.experiments.sweep, "run_sweep", sweep)
    monkeypatch.setattr(pastil.run, "run_experiment", run)
    monkeypatch.setattr(pastil.experiments.attribution, "run_attribution",
                        lambda out, seeds, **k: seen.update(attribution=seeds))
    monkeypatch.setattr(analysis.attribution_table, "write_attribution", lambda *a: [])
    out = ["--out", str(tmp_path)]
    assert main(["sweep", "--tasks", "push", "--seeds", "0-19,3", *out]) == 0
    assert main(["attribution", "--seeds", "0,5-7", *out]) == 0
    assert main(["run", "push", "--seed", "7-7", *out]) == 0
    assert seen == {"sweep": parse_seeds("0-19,3"), "attribution": (0, 5, 6, 7), "run": 7}


def test_a_bad_seed_is_one_line_and_a_run_takes_one(tmp_path, capsys):
    for argv in (["run", "push", "--seed", "0-2"], ["tune", "--seeds", "1000-"], ["attribution", "--seeds", "x"]):
        assert main([*argv, "--out", str(tmp_path)]) == 1
        err = capsys.readouterr().err
        assert err.startswith("pastil: error: ") and err.count("\n") == 1, err
    assert main(["run", "push", "--seed", "0-2", "--out", str(tmp_path)]) == 1
    assert "a run has one seed, got '0-2'; for several: pastil sweep --seeds 0-2" in capsys.readouterr().err


def test_tune_hands_the_parsed_seeds_to_the_tuning(tmp_path, monkeypatch, capsys):
    import pandas as pd

    import pastil.experiments.tuning

    seen = {}

    def tune(learners, tasks, seeds, **kwargs):
        seen["seeds"] = seeds
        return pd.DataFrame()

    monkeypatch.setattr(pastil.experiments.tuning, "tune", tune)
    best = pd.DataFrame({"score": [0.5]}, index=pd.Index(["pastil"], name="learner"))
    monkeypatch.setattr(pastil.experiments.tuning, "best", lambda table: best)
    monkeypatch.setattr(analysis.sensitivity, "sensitivity", lambda csv, out: [])
    assert main(["tune", "--seeds", "1000-1001,1005", "--out", str(tmp_path)]) == 0
    assert seen["seeds"] == [1000, 1001, 1005]
    captured = capsys.readouterr()
    assert captured.out.split() == ["learner", "score", "pastil", "0.5"] and "wrote tuning.csv" in captured.err


def test_figures_prints_only_the_files_written_on_stdout(tmp_path, monkeypatch, capsys):
    write_run(tmp_path / "data" / "run.h5", synthetic_run())
    figure = tmp_path / "figures" / "fig.png"

    def all_figures(runs, out):
        print("skip fig_4_2: needs a push run")  # as the analysis modules say it
        return [figure]

    monkeypatch.setattr(analysis.figures, "all_figures", all_figures)
    monkeypatch.setattr(analysis.tables, "write_tables", lambda runs, out: [])
    assert main(["figures", str(tmp_path / "data"), "--out", str(tmp_path / "figures")]) == 0
    captured = capsys.readouterr()
    scorecard = [tmp_path / "figures" / f"scorecard.{ext}" for ext in ("csv", "md")]  # the claims on the runs
    assert captured.out.splitlines() == [str(p) for p in (figure, *scorecard)] and "skip fig_4_2" in captured.err


def _folder_of_runs(folder):
    for seed in (0, 1, 2, 5):
        write_run(folder / f"push_ha-pastil_default_seed{seed:03d}.h5", dataclasses.replace(synthetic_run(), seed=seed))
    (folder / "notes.h5").write_text("not hdf5")


def test_inspect_summarises_a_plain_folder_of_run_files(tmp_path, capsys):
    _folder_of_runs(tmp_path)
    assert main(["inspect", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "4 complete run files, 1 other .h5 files" in out
    assert "push / ha-pastil / default: 0-2,5, 0.2" in out
    assert f"{tmp_path / 'notes.h5'}: not a readable HDF5 file" in out


def test_inspect_json_is_one_machine_readable_list(tmp_path, capsys):
    _folder_of_runs(tmp_path)
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    runs = [{"key": "k", "file": "runs/a.h5", "task": "push", "learner": "pastil", "variant": "default", "seed": 0,
             "status": manifest.FAILED, "reason": "unstable"}]
    manifest.save(sweep, manifest.new({"block": [{}]}, runs))
    one = tmp_path / "push_ha-pastil_default_seed005.h5"
    assert main(["inspect", "--json", str(tmp_path), str(one), str(sweep), str(tmp_path / "missing.h5")]) == 1
    captured = capsys.readouterr()
    folder, run, swept = json.loads(captured.out)
    assert folder["kind"] == "folder" and folder["groups"][0]["seeds"] == [0, 1, 2, 5]
    assert run["kind"] == "run" and run["seed"] == 5 and run["final"]["cost"] == synthetic_run().final.cost
    assert swept["kind"] == "sweep" and swept["status"]["failed"] == 1 and swept["runs"][0]["reason"] == "unstable"
    assert captured.err == f"pastil: error: {tmp_path / 'missing.h5'}: no such file\n"


def test_inspect_of_a_folder_without_runs_or_manifest_is_one_line(tmp_path, capsys):
    assert main(["inspect", str(tmp_path)]) == 1
    assert capsys.readouterr().err == f"pastil: error: {tmp_path}: no run files (*.h5) and no sweep manifest\n"


class _Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("where", ["pipe", "terminal", "notebook"])
def test_a_runs_progress_bar_is_drawn_on_a_terminal_or_in_a_notebook_not_in_a_pipe(where, monkeypatch, tmp_path,
                                                                                    capsys):
    import pastil.run as run_module

    def fake_run_to_file(*args, hooks=None, **kwargs):  # three executions announced, no simulation
        for stage, i in (("nc", 0), ("corr", 0), ("final", 1)):
            hooks.on_execution(Execution(Stage(stage, i, 1), "push", None, np.zeros((1, 6)), np.zeros((1, 3)),
                                         (10.0, 1000.0)))
        raise PastilError("stopped after the progress")

    monkeypatch.setattr(run_module, "run_to_file", fake_run_to_file)
    stream = _Terminal() if where == "terminal" else io.StringIO()
    if where != "pipe":
        monkeypatch.setattr(sys, "stderr", stream)
    if where == "notebook":  # a Jupyter kernel's output has no terminal
        monkeypatch.setitem(sys.modules, "ipykernel", types.ModuleType("ipykernel"))
    monkeypatch.setenv("COLUMNS", "100")
    assert main(["run", "push", "--out", str(tmp_path)]) == 1
    drawn = capsys.readouterr().err if where == "pipe" else stream.getvalue()
    if where != "pipe":
        assert "push ha-pastil seed 0" in drawn and "3/3" in drawn and "round 1/1 final" in drawn
    else:
        assert drawn == "pastil: error: stopped after the progress\n"
