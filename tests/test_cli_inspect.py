"""`pastil inspect FILE ...`: a summary per good file, one line and exit 1 per bad one, never a traceback."""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np
import pytest

from pastil.cli import main
from pastil.dataset import write_run
from test_dataset import synthetic_run


def test_inspect_prints_the_summary(tmp_path, capsys):
    path = write_run(tmp_path / "run.h5", synthetic_run())
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "push / ha-pastil / default, seed 0" in out and "final        cost 0.2" in out


def test_bad_files_give_one_line_each_and_exit_1_while_good_ones_are_shown(tmp_path, capsys):
    good = write_run(tmp_path / "good.h5", synthetic_run())
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5")
    assert main(["inspect", str(foreign), str(good), str(text)]) == 1
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [
        f"pastil: error: {foreign}: not a pastil file (no format='pastil' attribute)",
        f"pastil: error: {text}: not a readable HDF5 file (OSError)",
    ]
    assert "seed 0" in captured.out


@pytest.mark.slow
def test_no_traceback_from_the_console_command(tmp_path):
    missing = tmp_path / "missing.h5"
    proc = subprocess.run([sys.executable, "-m", "pastil", "inspect", str(missing)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 1
    assert proc.stderr.strip() == f"pastil: error: {missing}: no such file"
    assert "Traceback" not in proc.stderr
