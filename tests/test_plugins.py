"""A learner and a task of another package, installed with pip, are found through their entry points
(``pastil.learners``, ``pastil.tasks``), pass the checker and run from the command line; broken ones fail in one
line naming them."""

from __future__ import annotations

import base64
import hashlib
import importlib
import os
import subprocess
import sys
import textwrap
import zipfile
from importlib.metadata import EntryPoint

import pytest

from pastil import plugins
from pastil.checks import check_learner
from pastil.cli import main
from pastil.dataset import read_run
from pastil.experiments.sweep.grid import Block
from pastil.learning import LEARNERS, make_learner
from pastil.plugins import PluginError
from pastil.run import resolve_config
from pastil.tasks import TASKS, make_task

DIST, MODULE, VERSION = "pastil-demo-plugin", "pastil_demo_plugin", "0.1"

SOURCE = '''
"""A learner and a task defined outside pastil."""
from dataclasses import dataclass

import numpy as np

from pastil.learning import Segment
from pastil.learning.learners import SegmentHistory, make_update, round_errors
from pastil.tasks.push import PushConfig, PushTask


@dataclass(frozen=True)
class StiffenConfig:
    alpha_n_per_m2: float = 1000.0
    none_threshold_m: float = 0.005


class Stiffen:
    def __init__(self, config):
        self.config = config
        self._history = SegmentHistory()

    def update(self, t_s, xi_ref, xi_nc, xi_corr, policy):
        errors, current = round_errors(t_s, xi_ref, xi_nc, xi_corr, self.config.none_threshold_m)
        previous = self._history.swap(current)
        dK = np.where(current != Segment.NONE, self.config.alpha_n_per_m2 * np.abs(errors.E_a), 0.0)
        return make_update(t_s, policy, dK, np.zeros_like(dK), current, previous)

    def state(self):
        return self._history.state()


class WidePush(PushTask):
    name = "demo-push"


LEARNER = (Stiffen, StiffenConfig)
TASK = (WidePush, PushConfig)
'''

ENTRY_POINTS = f"""\
[pastil.learners]
demo-stiffen = {MODULE}:LEARNER
demo-missing = {MODULE}_missing:LEARNER
demo-not-a-pair = {MODULE}:StiffenConfig

[pastil.tasks]
demo-push = {MODULE}:TASK
"""


def _wheel(folder) -> str:
    """The plugin as a wheel: a zip of the module and its metadata, entry points included.

    Assembled here rather than built from a pyproject.toml because building one with setuptools needs the
    ``wheel`` package, which pastil's environment does not have; what pip installs, and how importlib.metadata
    finds the entry points, is the same.
    """
    info = f"{MODULE}-{VERSION}.dist-info"
    files = {
        f"{MODULE}/__init__.py": textwrap.dedent(SOURCE),
        f"{info}/METADATA": f"Metadata-Version: 2.1\nName: {DIST}\nVersion: {VERSION}\n",
        f"{info}/WHEEL": "Wheel-Version: 1.0\nGenerator: pastil-tests\nRoot-Is-Purelib: true\nTag: py3-none-any\n",
        f"{info}/entry_points.txt": ENTRY_POINTS,
    }
    record = []
    for name, text in files.items():
        data = text.encode()
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{name},sha256={digest},{len(data)}")
    files[f"{info}/RECORD"] = "\n".join([*record, f"{info}/RECORD,,"]) + "\n"
    path = folder / f"{MODULE}-{VERSION}-py3-none-any.whl"
    with zipfile.ZipFile(path, "w") as zf:
        for name, text in files.items():
            zf.writestr(name, text)
    return str(path)


def _pip(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", "-q", *args], check=True)


@pytest.fixture(scope="module")
def plugin(tmp_path_factory):
    """The plugin, installed with pip into a folder of its own that this process's path (and its children's) holds
    for the module's tests, and leaves after them, whether they pass or not.

    Not into the environment itself: other test processes share it (``make test`` runs on every core), and a
    learner appearing mid-run in their registries would change what they see.
    """
    target = tmp_path_factory.mktemp("site-packages")
    _pip("install", "--no-index", "--no-deps", "--target", str(target), _wheel(tmp_path_factory.mktemp("plugin")))
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(target))  # invalidates the import system's cached folder listings too
        mp.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(target), os.environ.get("PYTHONPATH")])))
        yield
    importlib.invalidate_caches()


def test_a_built_in_name_wins_and_a_name_two_plugins_register_is_refused(monkeypatch):
    eps = [EntryPoint(name, value, "demo.group") for name, value in
           (("pastil", "elsewhere:X"), ("twice", "first:X"), ("twice", "second:X"))]
    monkeypatch.setattr(plugins, "entry_points", lambda group, name=None: [ep for ep in eps if name in (None, ep.name)])
    registry = plugins.Registry("learner", "demo.group", {"pastil": LEARNERS["pastil"]})
    assert list(registry) == ["pastil", "twice"] and registry["pastil"] is LEARNERS["pastil"]
    with pytest.raises(PluginError, match=r"^2 plugins register the learner 'twice' \(demo.group\): first:X, "
                                          r"second:X$"):
        registry["twice"]


def test_before_the_plugin_is_installed_its_names_are_unknown():
    # first in the file: the module's plugin fixture installs the plugin at the next test, in this process
    assert "demo-stiffen" not in LEARNERS and "demo-push" not in list(TASKS)
    with pytest.raises(ValueError, match="unknown learner 'demo-stiffen'"):
        make_learner("demo-stiffen")


def test_a_plugin_learner_is_checked_configured_and_run_from_the_command_line(plugin, tmp_path, capsys):
    assert "demo-stiffen" in LEARNERS and "demo-stiffen" in list(LEARNERS)
    check_learner("demo-stiffen")
    cfg = resolve_config("push", "demo-stiffen", rounds=1, assignments=["learner.alpha_n_per_m2=2000"])
    assert cfg.learner == LEARNERS["demo-stiffen"][1](alpha_n_per_m2=2000.0)
    assert Block(tasks=("push",), learners=("demo-stiffen",)).learners == ("demo-stiffen",)
    # the defaults of grids (and so the presets) stay the thesis's four learners, whatever is installed
    assert set(Block(tasks=("push",)).learners) == {"ha-pastil", "pastil", "position-only", "mean-var"}
    assert main(["run", "push", "--learner", "demo-stiffen", "--rounds", "1", "--set", "task.duration_s=2.5",
                 "--out", str(tmp_path)]) == 0
    written = capsys.readouterr().out.splitlines()[-1].removeprefix("wrote ")
    run = read_run(written)
    assert (run.learner, len(run.rounds)) == ("demo-stiffen", 1)


def test_a_plugin_task_is_registered_with_its_configuration(plugin):
    assert list(TASKS)[:3] == ["push", "lift", "reuse"] and "demo-push" in list(TASKS)
    assert make_task("demo-push").name == "demo-push"
    assert resolve_config("demo-push", "pastil", assignments=["task.duration_s=3.0"]).task.duration_s == 3.0


def test_a_broken_plugin_is_listed_and_fails_in_one_line_naming_it(plugin, tmp_path, capsys):
    with pytest.raises(PluginError, match=r"^plugin learner 'demo-missing' \(pastil.learners: "
                                          r"pastil_demo_plugin_missing:LEARNER\) cannot be loaded: "
                                          r"ModuleNotFoundError: No module named 'pastil_demo_plugin_missing'$"):
        make_learner("demo-missing")
    with pytest.raises(PluginError, match="'demo-not-a-pair' .* is not a \\(class, configuration dataclass\\) pair"):
        make_learner("demo-not-a-pair")
    assert main(["run", "push", "--learner", "demo-missing", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("pastil: error: plugin learner 'demo-missing'") and err.count("\n") == 1
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "demo-missing" in "".join(capsys.readouterr().out.split())  # help wraps lines at hyphens
