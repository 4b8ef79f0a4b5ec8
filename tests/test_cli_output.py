"""Work is never lost to its output: the folder is proven writable before anything is simulated, and a run whose
file cannot be written at the end is kept in a rescue folder, which the error names."""

from __future__ import annotations

import errno
from pathlib import Path

import pytest

import pastil._util.writing
import pastil.run
from pastil.cli import main
from pastil.dataset import read_run
from test_dataset import synthetic_run


def _never(*args, **kwargs):
    raise AssertionError("work started before the output folder was proven writable")


#: Every command that writes into --out, with the library function doing its work.
WRITERS = {
    "run": (["run", "push", "--seed", "0"], "pastil.run.run_experiment"),
    "sweep": (["sweep", "--tasks", "push", "--seeds", "0"], "pastil.experiments.sweep.run_sweep"),
    "study": (["study", "rules"], "pastil.studies.run_study"),
    "tune": (["tune", "--tasks", "push"], "pastil.experiments.tuning.tune"),
    "reproduce": (["reproduce", "--rounds", "1"], "pastil.experiments.reproduce.reproduce"),
    "attribution": (["attribution", "--seeds", "0"], "pastil.experiments.attribution.run_attribution"),
    "figures": (["figures", "."], "analysis.figures.all_figures"),
}


@pytest.mark.parametrize("command", WRITERS)
def test_an_unwritable_output_folder_fails_before_any_work(command, tmp_path, monkeypatch, capsys):
    argv, work = WRITERS[command]
    monkeypatch.setattr(work, _never)
    blocker = tmp_path / "a-file"
    blocker.write_text("")  # a folder cannot be made under a file, whoever runs the test (root included)
    out = blocker / "out"
    assert main([*argv, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"pastil: error: cannot write to {out}: ") and err.count("\n") == 1


def test_the_issue_s_unwritable_folder_fails_at_once(monkeypatch, capsys):
    monkeypatch.setattr(pastil.run, "run_experiment", _never)
    assert main(["run", "push", "--out", "/proc/pastil-cannot-write"]) == 1
    assert capsys.readouterr().err.startswith("pastil: error: cannot write to /proc/pastil-cannot-write: ")


def test_the_output_folder_is_created_and_left_clean(tmp_path, monkeypatch):
    monkeypatch.setattr(pastil.run, "run_experiment", lambda *a, **k: synthetic_run())
    out = tmp_path / "new" / "runs"
    assert main(["run", "push", "--out", str(out)]) == 0
    assert [p.name for p in out.iterdir()] == ["push_ha-pastil_default_seed000.h5"]  # no probe file left


def test_a_write_error_after_the_run_keeps_it_under_another_name(tmp_path, monkeypatch, capsys):
    record = synthetic_run()
    monkeypatch.setattr(pastil.run, "run_experiment", lambda *a, **k: record)
    out, rescue = tmp_path / "runs", tmp_path / "rescue"
    real_replace = pastil._util.writing._replace

    def disk_full_in_out(path, data):
        if path.parent == out:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_replace(path, data)

    monkeypatch.setattr(pastil._util.writing, "_replace", disk_full_in_out)
    monkeypatch.setenv("PASTIL_RESCUE_DIR", str(rescue))
    assert main(["run", "push", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"pastil: error: no space left on device writing {out / 'push_ha-pastil_default_seed000.h5'}"
                          "; the run is kept in ")
    kept = Path(err.strip().rpartition("the run is kept in ")[2])
    assert kept.parent.parent == rescue and kept.name == "push_ha-pastil_default_seed000.h5"
    assert read_run(kept).final.cost == record.final.cost
