"""Replays: the joint positions a run logs reproduce its end-effector poses, ``pastil render`` draws its overlays
where the renderer's camera puts the points, and a file without joint positions is refused in one line."""

from __future__ import annotations

import dataclasses
import shutil
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from PIL import Image

import pastil.gui.replay
from pastil.cli import main
from pastil.dataset import read_run, write_run
from pastil.gui.replay import PANEL_HEIGHT, PANEL_WIDTH, frames, read_replay
from pastil.gui.views import REFERENCE_RGB, task_view
from pastil.run import resolve_config, run_experiment, run_file_name
from pastil.sim.rotations import pose_from_position_quat
from pastil.sim.world import World
from pastil.tasks import TASKS
from pastil.tasks.base import DEFAULT_CAMERA_VIEW
from pastil.tasks.push import PushConfig, PushTask
from test_dataset import as_schema_2

SCHEMA_1 = Path(__file__).parent / "data" / "schema1_lift_ha-pastil.h5"


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """One round of a 2.5 s Push, written: (path, record)."""
    cfg = resolve_config("push", "ha-pastil", assignments=["task.duration_s=2.5"], rounds=1)
    record = run_experiment("push", "ha-pastil", cfg, seed=0)
    folder = tmp_path_factory.mktemp("render")
    return write_run(folder / run_file_name("push", "ha-pastil", "default", 0), record), record


def test_the_logged_joints_reproduce_the_logged_end_effector_pose_and_read_back_bit_for_bit(short_run):
    path, record = short_run
    back = read_run(path)
    rnd = back.rounds[0]
    executions = {"nc": (rnd.nc.q, rnd.nc.pose), "corr": (rnd.corr.q, rnd.corr.pose),
                  "final": (back.final.q, back.final.pose)}
    q_nominal = np.asarray(read_replay(path).task.nominal_orientation_xyzw)
    with World() as world:
        for name, (q, xi) in executions.items():
            assert q.shape == (back.t_s.size, 9), name
            frames_ = []
            for q9 in q:
                world.reset_joints(q9)
                state = world.state(mass_matrix=False)
                frames_.append(np.concatenate([state.ee_pos, state.ee_quat]))
            fk = np.array(frames_)
            # the pose of the same step: a sample one control step off is ~1e-4 m away
            np.testing.assert_allclose(pose_from_position_quat(fk[:, :3], fk[:, 3:], q_nominal), xi, rtol=0,
                                       atol=1e-6, err_msg=name)
            assert np.all((q[:, 7:] >= 0.0) & (q[:, 7:] <= 0.04)), f"{name}: fingers beyond their travel"
    assert not np.array_equal(rnd.nc.q, rnd.corr.q)  # the teacher moved the arm
    for a, b in [(rnd.nc.q, record.rounds[0].nc.q), (rnd.corr.q, record.rounds[0].corr.q),
                 (back.final.q, record.final.q)]:
        assert a.dtype == b.dtype == np.float64 and a.tobytes() == b.tobytes()


def test_the_reference_is_drawn_where_the_camera_projects_it_and_the_camera_agrees_with_the_renderer(short_run):
    path, _ = short_run
    replay = read_replay(path, "corr", 0)
    first = frames(dataclasses.replace(replay, t_s=replay.t_s[:1]))  # the first frame alone
    assert len(first) == 1 and first[0].size == (PANEL_WIDTH, PANEL_HEIGHT)
    image = np.asarray(first[0])
    with World() as world:
        camera = world.camera(*PushTask.camera_view, PANEL_WIDTH, PANEL_HEIGHT)
    projected = camera.pixels(replay.reference_m)
    # the reference's colour between the caption and the legend lies on the projected line, and along all of it
    rows, cols = np.nonzero(np.all(image == REFERENCE_RGB, axis=2))
    inside = (rows >= 30) & (rows < PANEL_HEIGHT - 15)
    drawn = np.column_stack([cols[inside], rows[inside]]) + 0.5
    assert len(drawn) > 100
    to_line = np.linalg.norm(drawn[:, None, :] - projected[None, :, :], axis=2).min(axis=1)
    assert to_line.max() < 2.5, to_line.max()
    assert np.linalg.norm(projected[:, None, :] - drawn[None, :, :], axis=2).min(axis=1)[-50:].max() < 2.5
    # the cube's top face, rendered by PyBullet, where the projection puts it: the cube's green
    top = camera.pixels(replay.bodies["cube"][0] + [0.0, 0.0, 0.09])[0]
    r, g, b = image[int(top[1]), int(top[0])].astype(int)
    assert g > r + 40 and g > b + 40, (r, g, b)


class _LowPush(PushTask):
    """A plugin's task: Push seen from low and close, by its own camera."""

    name = "low-push"
    camera_view = ((0.6, 0.1, 0.3), 0.7, 20.0, -10.0)


class _NoCamera:
    """A plugin's task that declares no camera (the protocol's other members do not matter here)."""

    name = "no-camera"


def test_the_built_in_tasks_keep_their_views_and_a_task_without_one_gets_the_default(monkeypatch):
    # the views of before the tasks declared them (gui/views.py's table), which the replays' frames depend on
    assert {name: task_view(name) for name in ("push", "lift", "reuse")} == {
        "push": ((0.6, 0.0, 0.4), 1.1, 60.0, -30.0),
        "lift": ((0.45, 0.0, 0.4), 1.0, 45.0, -25.0),
        "reuse": ((0.6, 0.0, 0.45), 1.2, 90.0, -40.0),
    }
    monkeypatch.setitem(TASKS, "no-camera", (_NoCamera, PushConfig))
    assert task_view("no-camera") == DEFAULT_CAMERA_VIEW == ((0.5, 0.0, 0.4), 1.3, 60.0, -30.0)
    assert task_view("not-installed") == DEFAULT_CAMERA_VIEW


def test_a_plugin_task_is_rendered_through_its_own_camera(short_run, monkeypatch):
    path, _ = short_run
    monkeypatch.setitem(TASKS, _LowPush.name, (_LowPush, PushConfig))
    replay = read_replay(path, "nc", 0)
    replay = dataclasses.replace(replay, t_s=replay.t_s[:1])
    aimed = []
    camera = World.camera
    monkeypatch.setattr(World, "camera", lambda self, *view: aimed.append(view[:4]) or camera(self, *view))
    plugin = frames(dataclasses.replace(replay, task=_LowPush(replay.task.config)))
    push = frames(replay)
    assert aimed == [_LowPush.camera_view, PushTask.camera_view]
    assert np.asarray(plugin[0]).tobytes() != np.asarray(push[0]).tobytes()


def test_render_writes_a_gif_of_ten_frames_a_second_beside_the_run_file(short_run, capsys):
    path, _ = short_run
    assert main(["render", str(path), "--execution", "final"]) == 0
    out = Path(capsys.readouterr().out.strip())
    assert out == path.with_name(f"{path.stem}_final.gif")
    with Image.open(out) as gif:
        assert (gif.n_frames, gif.size, gif.info["duration"]) == (25, (PANEL_WIDTH, PANEL_HEIGHT), 100)  # 2.5 s
    assert out.stat().st_size < 1_000_000


def test_compare_puts_round_0_beside_the_final_execution_and_holds_the_shorter_one(short_run, tmp_path,
                                                                                   monkeypatch):
    path, _ = short_run
    seen = []

    def solid(replay):  # the real frames are tested above: here only their arrangement
        seen.append(replay.label)
        # frames that differ: a GIF merges equal ones into one longer frame
        n, blue = (3, 0) if replay.label.startswith("round") else (5, 200)
        return [Image.new("RGB", (PANEL_WIDTH, PANEL_HEIGHT), (40 * i, 0, blue)) for i in range(n)]

    monkeypatch.setattr(pastil.gui.replay, "frames", solid)
    out = tmp_path / "compare.gif"
    assert main(["render", str(path), "--compare", "--out", str(out)]) == 0
    assert seen == ["round 0, xi_nc", "final, after 1 round"]
    with Image.open(out) as gif:
        assert (gif.n_frames, gif.size) == (5, (2 * PANEL_WIDTH, PANEL_HEIGHT))
        gif.seek(4)
        last = np.asarray(gif.convert("RGB"))
    assert (last[:, :PANEL_WIDTH] == (80, 0, 0)).all() and (last[:, PANEL_WIDTH:] == (160, 0, 200)).all()


@pytest.mark.parametrize("make, message", [
    (lambda path, tmp: SCHEMA_1, "a run file of schema 1, which has no joint positions to replay"),
    (lambda path, tmp: as_schema_2(shutil.copy(path, tmp / "old.h5")),
     "a run file of schema 2, which has no joint positions to replay"),
], ids=["schema-1", "schema-2"])
def test_a_file_without_joint_positions_is_refused_in_one_line(short_run, tmp_path, capsys, make, message):
    path = make(short_run[0], tmp_path)
    assert main(["render", str(path), "--out", str(tmp_path / "x.gif")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("pastil: error: ") and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.gif").exists()


def test_a_file_missing_one_execution_s_joints_and_bad_options_are_refused_in_one_line(short_run, tmp_path, capsys,
                                                                                        monkeypatch):
    damaged = Path(shutil.copy(short_run[0], tmp_path / "damaged.h5"))
    with h5py.File(damaged, "a") as f:
        del f["round_000/q_corr"]
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as where it is not installed
    cases = {
        (str(damaged), "--execution", "corr"): "round 0, xi_corr has no joint positions to replay",
        (str(damaged), "--round", "1"): "no round 1 in a run of 1 rounds",
        (str(damaged), "--execution", "final", "--round", "0"): "the final execution has none",
        (str(damaged), "--compare", "--execution", "nc"): "give no --execution with it",
        (str(damaged), "--execution", "ncc"): "expected one of: nc, corr, final",
        (str(damaged), "--out", str(tmp_path / "x.avi")): "expected a .gif or .mp4 file",
        (str(damaged), "--out", str(tmp_path / "x.mp4")): "pip install imageio-ffmpeg",
    }
    for argv, message in cases.items():
        assert main(["render", *argv]) == 1, argv
        err = capsys.readouterr().err
        assert err.startswith("pastil: error: ") and message in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["damaged.h5"]
