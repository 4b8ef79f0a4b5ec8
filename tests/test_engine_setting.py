"""The physics engine as a run setting: ``engine`` (default ``pybullet``) chosen from the table, stored in the file's
configuration with the engine's version among the file's versions, read as the default in a file written before it
existed; the GUI's commands refuse another engine in one line; a short run on MuJoCo end to end from the command line,
bit-identical in two processes."""

import importlib.metadata
import importlib.util
import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from pastil import config as cfgmod
from pastil.config.run_config import resolve_config
from pastil.errors import ConfigError
from pastil.io.consistency import same_config
from pastil.run import RunHooks, run_to_file
from test_sweep import _content

needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None,
                                  reason="MuJoCo is not installed (pip install 'pastil[mujoco]')")


def test_the_engine_is_a_setting_pybullet_by_default_and_an_unknown_one_is_refused():
    assert resolve_config("push", "ha-pastil").engine == "pybullet"
    assert resolve_config("push", "ha-pastil", assignments=["engine=mujoco"]).engine == "mujoco"
    with pytest.raises(ConfigError, match="unknown engine 'bullet'; expected one of: pybullet, mujoco"):
        resolve_config("push", "ha-pastil", assignments=["engine=bullet"])


def test_a_file_written_before_the_engine_setting_counts_as_made_with_pybullet():
    wanted = json.loads(json.dumps(cfgmod.to_dict(resolve_config("push", "ha-pastil"))))
    older = {k: v for k, v in wanted.items() if k != "engine"}
    assert same_config(older, wanted, "push", "ha-pastil")
    on_mujoco = json.loads(json.dumps(cfgmod.to_dict(resolve_config("push", "ha-pastil",
                                                                    assignments=["engine=mujoco"]))))
    assert not same_config(older, on_mujoco, "push", "ha-pastil")


class _Window(RunHooks):
    """Hooks that would show the run in a window (as the viewer of ``--gui``), never asked to."""

    shows_window = True

    @property
    def window(self):
        raise AssertionError("the window was asked for")


def test_gui_and_teach_refuse_another_engine_in_one_line_before_anything(tmp_path):
    from pastil.gui.teach import teach

    refusal = "shows pybullet's world only; run it with engine=pybullet \\(got engine=mujoco\\)"
    with pytest.raises(ConfigError, match=f"^--gui {refusal}$"):
        run_to_file("push", "ha-pastil", seed=0, out_dir=tmp_path, assignments=["engine=mujoco"], hooks=_Window())
    with pytest.raises(ConfigError, match=f"^pastil teach {refusal}$"):
        teach("push", "ha-pastil", out_dir=tmp_path, assignments=["engine=mujoco"], events=object())
    assert not any(tmp_path.iterdir())


def _run(out, *extra):
    """``pastil run push`` of one short round in a process of its own."""
    return subprocess.run([sys.executable, "-m", "pastil", "run", "push", "--learner", "ha-pastil", "--rounds", "1",
                           "--set", "task.duration_s=2.5", "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=300)


@needs_mujoco
def test_a_run_on_mujoco_from_the_command_line_records_the_engine_and_repeats_bit_for_bit(tmp_path):
    # two processes, each simulating 3 executions of 2.5 s (about 3 s each)
    files = []
    for k in range(2):
        done = _run(tmp_path / str(k), "--set", "engine=mujoco")
        assert done.returncode == 0, done.stderr[-2000:]
        assert done.stdout.splitlines()[-1].startswith("wrote ")
        files.append(tmp_path / str(k) / "push_ha-pastil_default_seed000.h5")
    with h5py.File(files[0], "r") as f:
        assert json.loads(f.attrs["config"])["engine"] == "mujoco"
        assert f.attrs["mujoco_version"] == importlib.metadata.version("mujoco")
        assert f.attrs["pybullet_version"] == importlib.metadata.version("pybullet")  # its inverse kinematics
        cube = f["final/extras/cube_xyz"][()]
    first, second = _content(files[0]), _content(files[1])
    assert first.keys() == second.keys()
    for key in first:
        assert np.array_equal(first[key], second[key]), f"{key} differs between the two processes"
    assert cube[-1, 1] - cube[0, 1] > 0.05  # the final execution pushed the cube along +Y


def test_a_pybullet_run_file_names_no_other_engine_version():
    from pastil.io.provenance import versions

    assert "mujoco_version" not in versions("pybullet")


@needs_mujoco
def test_a_mujoco_run_file_names_both_engines_versions():
    from pastil.io.provenance import versions

    assert set(versions("mujoco")) == set(versions("pybullet")) | {"mujoco_version"}
