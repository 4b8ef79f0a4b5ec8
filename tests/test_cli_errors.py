"""What the command line makes of an error: bad input (a PastilError) is one line and exit 1, anything else is a bug
shown with its traceback and a line asking for a report; every numeric option refuses what it does not take in one
line, or documents its special value."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

import pastil.experiments.sweep.executor as executor
import pastil.gui.teach
import pastil.run
from pastil.cli import COMMANDS, REPORT, build_parser, main
from pastil.dataset import write_run
from pastil.errors import ConfigError, DemonstrationError, PastilError
from pastil.tasks import TASKS
from pastil.tasks.push import PushConfig, PushTask
from test_dataset import synthetic_run


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("pastil: error: ") and err.count("\n") == 1, err
    return err


@pytest.mark.parametrize("planted", [ValueError("a planted bug"), KeyError("planted"), TypeError("planted")],
                         ids=lambda e: type(e).__name__)
def test_a_bug_shows_its_traceback_and_asks_for_a_report(planted, monkeypatch, tmp_path, capsys):
    def broken(*args, **kwargs):
        raise planted

    monkeypatch.setattr(pastil.run, "run_to_file", broken)
    assert main(["run", "push", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert lines[0] == "Traceback (most recent call last):" and "in broken" in err
    assert lines[-2] == f"{type(planted).__name__}: {planted}"
    assert lines[-1].startswith("pastil: this is a bug in pastil") and lines[-1].endswith(REPORT)
    assert "pastil: error:" not in err


def test_the_errors_of_bad_input_are_value_errors_too():
    # Python code that caught the checks' ValueError before they had a class of their own still catches them
    for cls in (ConfigError, DemonstrationError):
        assert issubclass(cls, PastilError) and issubclass(cls, ValueError)
    with pytest.raises(ValueError, match="unknown task 'pusj'"):
        pastil.run.resolve_config("pusj", "pastil")


class _NaNDemonstration(PushTask):
    """A plugin's task whose demonstration has a NaN in it."""

    name = "nan-push"

    def demonstration(self, rate_hz: float = 100.0):
        t, demo = super().demonstration(rate_hz)
        demo = demo.copy()
        demo[3, 1] = np.nan
        return t, demo


def test_a_nan_in_a_plugin_task_s_demonstration_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(TASKS, _NaNDemonstration.name, (_NaNDemonstration, PushConfig))
    assert main(["run", "nan-push", "--out", str(tmp_path)]) == 1
    assert "the demonstration: expected finite values in demo, got NaN or inf" in one_error_line(capsys)
    assert not list(tmp_path.glob("*.h5"))


# -- numeric options ---------------------------------------------------------------------------------------------

#: Every refused value of a numeric option, with a piece of its one line; each fails before anything runs.
REFUSED = {
    "run --rounds 0": (["run", "push", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "run --seed -1": (["run", "push", "--seed", "-1"], "seed must be a non-negative integer, got -1"),
    "run --speed -1": (["run", "push", "--gui", "--speed", "-1"], "speed must be a number >= 0"),
    "run --speed nan": (["run", "push", "--gui", "--speed", "nan"], "speed must be a number >= 0"),
    "config --rounds -2": (["config", "push", "--rounds", "-2"], "rounds must be an integer >= 1, got -2"),
    "teach --rounds 0": (["teach", "lift", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "teach --seed -3": (["teach", "lift", "--seed", "-3"], "seed must be a non-negative integer, got -3"),
    "teach --speed -0.5": (["teach", "lift", "--speed", "-0.5"], "speed must be a number >= 0"),
    "study --seed -1": (["study", "rules", "--seed", "-1"], "seed must be a non-negative integer, got -1"),
    "sweep --rounds 0": (["sweep", "--tasks", "push", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "sweep --workers -1": (["sweep", "--tasks", "push", "--workers", "-1"], "workers must be an integer >= 0"),
    "sweep --seeds -1": (["sweep", "--tasks", "push", "--seeds", "-1"], "seeds must be"),
    "sweep --scheduler-timeout 0": (["sweep", "--tasks", "push", "--scheduler-timeout", "0"],
                                    "scheduler timeout must be a finite number of seconds > 0, got 0.0"),
    "sweep --scheduler-timeout inf": (["sweep", "--tasks", "push", "--scheduler-timeout", "inf"],
                                      "scheduler timeout must be a finite number of seconds > 0, got inf"),
    "attribution --rounds 0": (["attribution", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "attribution --workers -2": (["attribution", "--workers", "-2"], "workers must be an integer >= 0"),
    "tune --rounds 0": (["tune", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "tune --workers -1": (["tune", "--workers", "-1"], "workers must be an integer >= 0"),
    "tune --seeds 3": (["tune", "--seeds", "3"], "tuning seeds must be >= 1000"),
    "reproduce --rounds 0": (["reproduce", "--rounds", "0"], "rounds must be an integer >= 1, got 0"),
    "reproduce --workers -1": (["reproduce", "--workers", "-1"], "workers must be an integer >= 0"),
    "bench --repeats 0": (["bench", "--repeats", "0"], "repeats must be an integer >= 1, got 0"),
    "render --round -1": (["render", "RUN", "--round", "-1"], "no round -1 in a run of 3 rounds"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_a_refused_numeric_value_is_one_line_before_anything_runs(case, monkeypatch, tmp_path, capsys):
    argv, message = REFUSED[case]
    monkeypatch.setattr(pastil.gui.teach, "check_display", lambda: None)  # refused before the window is wanted
    monkeypatch.setattr(pastil.run, "run_experiment", _nothing_runs)
    monkeypatch.setattr(executor, "open_backend", _nothing_runs)
    argv = [str(write_run(tmp_path / "run.h5", synthetic_run())) if a == "RUN" else a for a in argv]
    out = [] if argv[0] in ("bench", "render", "config") else ["--out", str(tmp_path / "out")]
    assert main([*argv, *out]) == 1
    assert message in one_error_line(capsys)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*.h5"))


def _nothing_runs(*args, **kwargs):
    raise AssertionError("a refused value let the work begin")


def test_workers_0_means_one_worker_per_core(monkeypatch, tmp_path, capsys):
    asked = []

    class Pool:  # the sweep's process pool, asked for its size and stopped there
        def __init__(self, max_workers, **kwargs):
            asked.append(max_workers)
            raise PastilError("stopped at the pool")

    monkeypatch.setattr(executor.os, "cpu_count", lambda: 3)
    monkeypatch.setattr(executor.concurrent.futures, "ProcessPoolExecutor", Pool)
    assert main(["sweep", "--tasks", "push", "--rounds", "1", "--workers", "0", "--out", str(tmp_path)]) == 1
    assert "stopped at the pool" in one_error_line(capsys)
    assert asked == [3]
    assert executor.check_workers(None) == 3 and executor.check_workers(2) == 2


def _numeric_options():
    """(command, option, help) of every option of every command that takes a number (seeds included)."""
    for command in COMMANDS:
        parser = build_parser(command)
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
        for action in sub._actions:
            if action.type in (int, float) or action.dest in ("seed", "seeds"):
                yield command, action.option_strings[0], action.help or ""


@pytest.mark.parametrize("command, option, text", list(_numeric_options()), ids=lambda x: str(x)[:20])
def test_every_numeric_option_says_what_it_takes(command, option, text):
    # the range it takes, or what its special value means (0: one per core, 0 or inf: as fast as it goes, ...)
    assert any(mark in text for mark in (">= 0", ">= 1", "> 0", ">= 1000", "0 for", "0 or inf", "0-19", "e.g. 0")), \
        f"pastil {command} {option}: {text!r}"
