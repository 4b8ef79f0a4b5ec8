"""`pastil inspect FILE ...`: a summary per good file, one line and exit 1 per bad one, never a traceback."""

from __future__ import annotations

import dataclasses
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


def test_inspect_names_the_engine_and_counts_a_chattering_contact_instead_of_listing_it(tmp_path, capsys):
    run = synthetic_run()
    chatter = tuple((kind, 0.1 * i + (0.05 if kind == "contact_end" else 0.0))
                    for i in range(1, 6) for kind in ("contact_start", "contact_end"))
    run = dataclasses.replace(run, final=dataclasses.replace(run.final, events=chatter + (("mass_change", 0.7),)))
    path = write_run(tmp_path / "run.h5", run)
    with h5py.File(path) as f:
        version = str(f.attrs["pybullet_version"])
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert f"  engine       pybullet {version}\n" in out
    assert ("events       contact_start 5 times, 0.10-0.50 s; contact_end 5 times, 0.15-0.55 s; "
            "mass_change at 0.70 s (final execution)") in out
    # three or fewer of each kind: every event, in the order it came
    few = dataclasses.replace(run, final=dataclasses.replace(run.final, events=chatter[:4] + (("mass_change", 0.7),)))
    assert main(["inspect", str(write_run(tmp_path / "few.h5", few))]) == 0
    assert ("contact_start at 0.10 s, contact_end at 0.15 s, contact_start at 0.20 s, contact_end at 0.25 s, "
            "mass_change at 0.70 s") in capsys.readouterr().out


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
