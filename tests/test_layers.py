"""What the layering contract (``.importlinter``, checked by ``lint-imports`` in ``make test``) cannot say.

import-linter checks that the floors only point down, from the import statements. Two rules are finer than that:
the analysis reads run and study files through :mod:`pastil.dataset` only, so no module under ``analysis/`` opens
an HDF5 file itself or knows how a run lies in one (docs/dataset.md), which is a matter of attribute and key use,
not of imports; and the package simulates and writes files but never draws, so no module under ``pastil/`` imports
the analysis, not even through ``importlib`` (which import-linter does not see), except the command line and the
main job, which draw the figures of what they made."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import analysis
import pastil

ANALYSIS = Path(analysis.__file__).resolve().parent
PASTIL = Path(pastil.__file__).resolve().parent
#: The modules of ``pastil/`` that may import the analysis (a folder: every module in it): the command line and
#: ``pastil reproduce`` draw the figures of the files the studies, the tuning and the sweep wrote.
MAY_DRAW = ("cli/", "experiments/reproduce.py")
#: Functions that import a module named by their first argument.
IMPORTERS = {"import_module", "__import__"}
#: What hands out an open HDF5 file (h5py itself, and pastil's checked openers).
OPENERS = {"open_run", "open_checked", "atomic_h5"}
#: What only an h5py object has: its attributes, and its string view.
H5PY_ATTRIBUTES = {"attrs", "asstr"}
#: A key that names a place in a run file: a path into a group, or a round's group.
LAYOUT_KEY = re.compile(r"/|^round_")


def layout_violations(source: str) -> list[str]:
    """Where ``source`` reaches into HDF5 itself, one ``line N: what`` per place; empty when it does not.

    It imports h5py or an opener of HDF5 files, uses an h5py object's API (``.attrs``, ``.asstr()``, the
    whole-dataset read ``[()]``), or indexes with a key of the run file's layout (``"final/xi"``, ``"round_000"``).
    """
    found = []
    for node in ast.walk(ast.parse(source)):
        what = None
        if isinstance(node, ast.Import) and any(a.name.split(".")[0] == "h5py" for a in node.names):
            what = "imports h5py"
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "h5py":
            what = "imports from h5py"
        elif isinstance(node, ast.ImportFrom) and OPENERS & {a.name for a in node.names}:
            what = f"imports {', '.join(sorted(OPENERS & {a.name for a in node.names}))}"
        elif isinstance(node, ast.Attribute) and node.attr in OPENERS | H5PY_ATTRIBUTES:
            what = f"uses .{node.attr}"
        elif isinstance(node, ast.Subscript):
            key = node.slice
            if isinstance(key, ast.Tuple) and not key.elts:
                what = "reads a whole dataset with [()]"
            elif isinstance(key, ast.Constant) and isinstance(key.value, str) and LAYOUT_KEY.search(key.value):
                what = f"indexes the file layout with {key.value!r}"
            elif isinstance(key, ast.JoinedStr) and any(isinstance(v, ast.Constant) and LAYOUT_KEY.search(v.value)
                                                        for v in key.values):
                what = "indexes the file layout with an f-string"
        if what:
            found.append(f"line {node.lineno}: {what}")
    return found


@pytest.mark.parametrize("path", sorted(ANALYSIS.rglob("*.py")), ids=lambda p: str(p.relative_to(ANALYSIS)))
def test_analysis_reads_through_the_dataset_module_only(path):
    assert layout_violations(path.read_text()) == [], f"analysis/{path.relative_to(ANALYSIS)}"


@pytest.mark.parametrize("source", [
    "import h5py",
    "import h5py as h",
    "from h5py import File",
    "from pastil.dataset import costs_table, open_run",
    "from pastil.io.provenance import open_checked",
    "from pastil.io import provenance\nprovenance.open_checked(path, kind='study')",
    "import pastil.dataset\npastil.dataset.open_run(path)",
    "task = f.attrs['task']",
    "names = g['name'].asstr()",
    "t = f['t'][()]",
    "xi = run['final/xi']",
    "g = f['round_000']",
    "g = f[f'round_{i:03d}']",
    "ref = f[f'{group}/xi_ref']",
])
def test_the_check_finds_each_way_of_reaching_into_hdf5(source):
    assert layout_violations(source)


def test_the_check_lets_records_and_arrays_be_indexed():
    source = ("run = read_run(path)\nxi = run.final.extras['xi_ref'][:, 1]\nd = read_study(path).arrays\n"
              "x = d['t_s'][d['force_n'] > 0]\nbodies = {k[:-4]: v for k, v in rnd.extras.items()}\n"
              "rows = df[df.label == 'final']")
    assert layout_violations(source) == []


def analysis_imports(source: str) -> list[str]:
    """Where ``source`` imports the ``analysis`` package, one ``line N: imports NAME`` per place; empty when it
    does not. Imports inside functions count, and so does ``importlib.import_module("analysis...")``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or ""]
        elif isinstance(node, ast.Call) and node.args:
            called = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
            arg = node.args[0]
            if isinstance(arg, ast.JoinedStr) and arg.values:  # f"analysis.{name}": its constant start names it
                arg = arg.values[0]
            if called in IMPORTERS and isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                names = [arg.value]
        found += [f"line {node.lineno}: imports {name}" for name in names if name.split(".")[0] == "analysis"]
    return found


@pytest.mark.parametrize("path", [p for p in sorted(PASTIL.rglob("*.py"))
                                  if not p.relative_to(PASTIL).as_posix().startswith(MAY_DRAW)],
                         ids=lambda p: str(p.relative_to(PASTIL)))
def test_the_package_never_imports_the_analysis(path):
    assert analysis_imports(path.read_text()) == [], f"pastil/{path.relative_to(PASTIL)}"


def test_the_modules_that_may_draw_exist():
    assert all((PASTIL / name).exists() for name in MAY_DRAW)


@pytest.mark.parametrize("source", [
    "import analysis",
    "import analysis.figures as figures",
    "from analysis.figures import study_figures",
    "from analysis import style",
    "def run(path):\n    from analysis.figures import study_figures\n    return study_figures(path, path.parent)",
    "import importlib\nimportlib.import_module('analysis.sensitivity')",
    "importlib.import_module(f'analysis.{module}')",
    "__import__('analysis')",
])
def test_the_check_finds_each_way_of_importing_the_analysis(source):
    assert analysis_imports(source)


def test_the_check_lets_the_package_name_the_analysis():
    source = ('"""Drawn by :func:`analysis.figures.study_figures`."""\nimport analysis_tools\n'
              "from pastil.dataset import read_study\nfrom . import analysis\nname = 'analysis.figures'")
    assert analysis_imports(source) == []
