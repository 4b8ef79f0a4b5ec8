"""Importing pastil changes nothing around it; the command line and pastil's worker processes set up their own
process (one BLAS thread, figures into files); a user's own ``analysis`` module is reported, not obeyed."""

from __future__ import annotations

import os
import subprocess
import sys
import types

import pytest

from pastil._util.threads import BLAS_THREAD_VARIABLES, one_blas_thread_for_children
from pastil.cli import main

CHECK_IMPORTS = """
import os, sys
before = dict(os.environ)
import pastil, pastil.run, pastil.dataset, pastil.experiments.sweep, pastil.studies
import analysis, analysis.style, analysis.figures
assert dict(os.environ) == before, sorted(set(os.environ.items()) ^ set(before.items()))
import matplotlib
assert matplotlib.rcParams._get_backend_or_none() is None, matplotlib.rcParams["backend"]  # still the user's choice
import pastil.cli
pastil.cli.main(["inspect", "--json", sys.argv[1]])  # the command line sets up its own process
from pastil._util.threads import BLAS_THREAD_VARIABLES
assert all(os.environ[v] == "1" for v in BLAS_THREAD_VARIABLES) and os.environ["MPLBACKEND"] == "Agg"
"""


@pytest.mark.slow
def test_importing_pastil_and_analysis_changes_no_environment_and_no_backend(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in (*BLAS_THREAD_VARIABLES, "MPLBACKEND")}
    proc = subprocess.run([sys.executable, "-c", CHECK_IMPORTS, str(tmp_path)], capture_output=True, text=True,
                          env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]


@pytest.mark.slow
def test_a_sweep_s_workers_start_with_one_blas_thread_and_the_environment_is_restored(monkeypatch):
    from pastil.experiments.sweep.executor import open_backend

    for var in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "2")  # the user's own choice wins
    with open_backend(workers=1) as backend:
        seen = backend.executor.submit(os.getenv, "OPENBLAS_NUM_THREADS").result(timeout=60)
        mkl = backend.executor.submit(os.getenv, "MKL_NUM_THREADS").result(timeout=60)
    assert (seen, mkl) == ("1", "2")
    assert "OPENBLAS_NUM_THREADS" not in os.environ and os.environ["MKL_NUM_THREADS"] == "2"
    with one_blas_thread_for_children():
        assert os.environ["OMP_NUM_THREADS"] == "1"
    assert "OMP_NUM_THREADS" not in os.environ


def test_a_user_s_own_analysis_module_is_named_instead_of_used(tmp_path, monkeypatch, capsys):
    theirs = types.ModuleType("analysis")
    theirs.__file__ = str(tmp_path / "analysis.py")
    monkeypatch.setitem(sys.modules, "analysis", theirs)
    assert main(["figures", str(tmp_path), "--out", str(tmp_path / "figures")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"pastil: error: the module 'analysis' at {tmp_path / 'analysis.py'} shadows pastil's")
    assert err.count("\n") == 1


def test_python_m_analysis_still_draws_through_the_command_line(tmp_path, monkeypatch, capsys):
    import runpy

    monkeypatch.setattr(sys, "argv", ["analysis", str(tmp_path), str(tmp_path / "figures")])
    with pytest.raises(SystemExit) as stop:
        runpy.run_module("analysis", run_name="__main__")
    assert stop.value.code == 1
    assert capsys.readouterr().err == f"pastil: error: no complete run or study files under {tmp_path}\n"
