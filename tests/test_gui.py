"""The GUI: on a machine without a display, one line and a non-zero exit within seconds, never PyBullet's hang; with
one (Xvfb), one window for a whole run, aimed at the task, paced, with its drawings moved rather than piled up, and
bit for bit the data of a headless run."""

import contextlib
import shutil
import subprocess
import time

import numpy as np
import pytest

import pastil.sim.world as world_module
from pastil.cli import main
from pastil.errors import NoDisplayError, PastilError
from pastil.gui.viewer import PACE_PERIOD_S, Pacer, Viewer, check_speed
from pastil.gui.views import AXIS_HALF_M, SOFT_RGB, STIFF_RGB, stiffness_axes
from pastil.run import RunHooks, combine, resolve_config, run_experiment, run_to_file
from pastil.sim.world import World, display_problem
from pastil.tasks.lift import LiftTask
from test_dataset import assert_identical as _assert_identical


@pytest.mark.parametrize("display", [None, ":4242"])  # unset, and a display no server answers
def test_without_a_display_the_gui_is_refused_at_once_in_one_line(display, monkeypatch, tmp_path, capsys):
    if display is None:
        monkeypatch.delenv("DISPLAY", raising=False)
    else:
        monkeypatch.setenv("DISPLAY", display)
    assert display_problem() is not None
    with pytest.raises(NoDisplayError, match="no display for --gui"):
        World(gui=True)
    start = time.monotonic()
    assert main(["run", "push", "--rounds", "1", "--gui", "--out", str(tmp_path)]) == 1
    assert time.monotonic() - start < 10.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no display for --gui" in err and "Traceback" not in err
    assert not list(tmp_path.glob("*.h5"))


@pytest.mark.gui
@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Debian's xvfb for a display")
def test_with_a_display_the_check_passes(monkeypatch):
    server = subprocess.Popen(["Xvfb", ":4343", "-screen", "0", "640x480x24"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        monkeypatch.setenv("DISPLAY", ":4343")
        deadline = time.monotonic() + 10.0
        while display_problem() is not None and time.monotonic() < deadline:
            time.sleep(0.1)  # the server takes a moment to listen
        assert display_problem() is None
    finally:
        server.terminate()
        server.wait(timeout=10)


# -- the pace and the drawings' arithmetic, without a display ---------------------------------------------------

class _FakeTime:
    """A wall clock that only sleeping moves."""

    def __init__(self):
        self.now, self.slept = 0.0, []

    def clock(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


@pytest.mark.parametrize("speed", [0.5, 1.0, 4.0])
def test_the_pace_keeps_simulated_time_to_wall_time_times_speed_and_never_catches_up_in_a_burst(speed):
    fake = _FakeTime()
    pacer = Pacer(speed, clock=fake.clock, sleep=fake.sleep)
    for t_s in np.arange(1, 51) * PACE_PERIOD_S:
        pacer.wait(t_s)
        assert fake.now == pytest.approx(t_s / speed)
    fake.now += 10.0  # the simulation fell far behind (a learner's update, a slow renderer)
    pacer.wait(1.02)
    assert fake.now == pytest.approx(1.0 / speed + 10.0)  # no sleep, and none owed
    pacer.start()  # the next execution keeps its own pace from its start
    pacer.wait(0.5)
    assert fake.now == pytest.approx(1.0 / speed + 10.0 + 0.5 / speed)


def test_the_real_pace_takes_at_least_the_simulated_time_over_speed_and_speed_0_never_sleeps():
    pacer, start = Pacer(4.0), time.monotonic()
    for t_s in np.arange(1, 21) * PACE_PERIOD_S:
        pacer.wait(t_s)
    assert time.monotonic() - start >= 0.4 / 4.0
    fake = _FakeTime()
    for speed in (0, float("inf")):
        pacer = Pacer(speed, clock=fake.clock, sleep=fake.sleep)
        for t_s in np.arange(1, 21) * PACE_PERIOD_S:
            pacer.wait(t_s)
    assert fake.slept == []


@pytest.mark.parametrize("speed", [-1.0, float("nan")])
def test_a_bad_speed_is_refused_before_anything_runs(speed, tmp_path):
    with pytest.raises(ValueError, match="speed must be a number >= 0"):
        check_speed(speed)
    with pytest.raises(ValueError, match="speed must be a number >= 0"):
        Viewer(speed)
    assert not any(tmp_path.iterdir())


def test_speed_without_gui_is_refused_in_one_line(tmp_path, capsys):
    assert main(["run", "lift", "--speed", "2", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--speed paces the GUI" in err


def test_the_stiffness_axes_span_the_bounds_on_a_log_scale_from_green_to_red():
    at = np.array([[0.5, 0.1, 0.3]])
    k = np.array([[10.0, np.sqrt(10.0 * 1500.0), 1500.0]])  # the lower bound, the log midpoint, the upper bound
    ends, colours = stiffness_axes(at, k, (10.0, 1500.0))
    half = np.linalg.norm(ends[0, :, 1] - ends[0, :, 0], axis=1) / 2
    np.testing.assert_allclose(half, [AXIS_HALF_M[0], np.mean(AXIS_HALF_M), AXIS_HALF_M[1]])
    np.testing.assert_allclose(ends[0].mean(axis=1), np.repeat(at, 3, axis=0))  # centred on the end effector
    np.testing.assert_allclose(np.abs(ends[0, :, 1] - ends[0, :, 0]) > 0, np.eye(3, dtype=bool))  # along X, Y, Z
    assert colours[0, 0].tolist() == SOFT_RGB.tolist() and colours[0, 2].tolist() == STIFF_RGB.tolist()


# -- with a display (Xvfb) ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def display():
    """A virtual display for the module's GUI tests."""
    if shutil.which("Xvfb") is None:
        pytest.skip("needs Debian's xvfb for a display")
    server = subprocess.Popen(["Xvfb", ":4344", "-screen", "0", "640x480x24"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("DISPLAY", ":4344")
            deadline = time.monotonic() + 10.0
            while display_problem() is not None and time.monotonic() < deadline:
                time.sleep(0.1)
            yield
    finally:
        server.terminate()
        server.wait(timeout=10)


@contextlib.contextmanager
def _never_drawing(window):
    """:meth:`GuiWindow.drawing_paused` that leaves the window not drawing once the world is built in it."""
    yield
    world_module.p.configureDebugVisualizer(world_module.p.COV_ENABLE_RENDERING, 0, physicsClientId=window.client)


@pytest.mark.gui
def test_a_watched_run_is_one_window_aimed_at_the_task_and_gives_bit_for_bit_the_data_of_a_headless_one(
        display, monkeypatch):
    cfg = resolve_config("lift", "pastil", assignments=["task.duration_s=0.5"], rounds=1)
    calls = {"connect": [], "resetSimulation": 0, "new": [], "moved": []}
    connect, reset, add_line = world_module.p.connect, world_module.p.resetSimulation, world_module.p.addUserDebugLine

    def counted_connect(mode, *args, **kw):
        calls["connect"].append(mode)
        return connect(mode, *args, **kw)

    def counted_reset(*args, **kw):
        calls["resetSimulation"] += 1
        calls["new"].append(set())
        return reset(*args, **kw)

    def recorded_line(*args, replaceItemUniqueId=-1, **kw):
        item = add_line(*args, replaceItemUniqueId=replaceItemUniqueId, **kw)
        if replaceItemUniqueId >= 0:
            calls["moved"].append(item)
        else:
            calls["new"][-1].add(item)
        return item

    monkeypatch.setattr(world_module.p, "connect", counted_connect)
    monkeypatch.setattr(world_module.p, "resetSimulation", counted_reset)
    monkeypatch.setattr(world_module.p, "addUserDebugLine", recorded_line)
    # The window draws no frame: Mesa's software renderer takes tens of ms a frame, and a frame follows nearly every
    # command; what is checked here (the physics, the calls made) does not depend on the pixels.
    monkeypatch.setattr(world_module.GuiWindow, "drawing_paused", _never_drawing)
    with Viewer(speed=0) as viewer:
        watched = run_experiment("lift", "pastil", cfg, seed=0, hooks=viewer)
        with World() as headless:  # the camera the window's is: the task's view
            expected = headless.camera(*LiftTask.camera_view).view
        np.testing.assert_allclose(viewer.window.view(), expected, atol=1e-5)
    assert calls["connect"].count(world_module.p.GUI) == 1
    assert calls["resetSimulation"] == 3  # round 0's xi_nc and xi_corr, and the final execution, in that window
    # each execution draws its 500 ms reference in 10 segments of 50 ms, and 3 axes and the force line it then moves
    assert [len(new) for new in calls["new"]] == [10 + 4] * 3
    assert len(calls["moved"]) >= 3 * 4 * 9 and set(calls["moved"]) <= set.union(*calls["new"])
    _assert_identical(watched, run_experiment("lift", "pastil", cfg, seed=0))


@pytest.mark.gui
def test_closing_the_window_mid_run_stops_it_in_one_line_and_writes_nothing(display, monkeypatch, tmp_path):
    monkeypatch.setattr(world_module.GuiWindow, "drawing_paused", _never_drawing)
    windows = []
    monkeypatch.setattr(world_module.GuiWindow, "__init__", lambda self, init=world_module.GuiWindow.__init__: (
        init(self), windows.append(self))[0])

    class CloseAtTheCorrection(RunHooks):
        def on_execution(self, execution):
            if execution.stage.name == "corr":  # what a person closing the window leaves: a client no longer served
                world_module.p.disconnect(physicsClientId=windows[0].client)

    with pytest.raises(PastilError, match="the window was closed before the run's end; nothing written to"), \
            Viewer(speed=0) as viewer:
        run_to_file("lift", "pastil", seed=0, out_dir=tmp_path, rounds=1, assignments=["task.duration_s=0.5"],
                    hooks=combine(viewer, CloseAtTheCorrection()))
    assert windows[0].client is None and not list(tmp_path.glob("*.h5"))


@pytest.mark.gui
def test_a_watched_study_builds_all_its_worlds_in_one_window(display, monkeypatch):
    from pastil.studies import repeatability

    monkeypatch.setattr(world_module.GuiWindow, "drawing_paused", _never_drawing)
    connects, connect = [], world_module.p.connect

    def counted_connect(mode, *args, **kw):
        connects.append(mode)
        return connect(mode, *args, **kw)

    monkeypatch.setattr(world_module.p, "connect", counted_connect)
    monkeypatch.setattr(repeatability, "_window", None)
    watched = repeatability.without_and_with(lambda t, p, v: np.array([0.0, 5.0, 0.0]), n_steps=200, gui=True)
    repeatability._window.close()
    assert connects == [world_module.p.GUI]  # the two worlds, and their IK solves, in the one window
    headless = repeatability.without_and_with(lambda t, p, v: np.array([0.0, 5.0, 0.0]), n_steps=200)
    for a, b in zip(watched, headless):
        np.testing.assert_array_equal(a.pose, b.pose)


@pytest.mark.gui
def test_closing_the_window_mid_study_stops_it_in_one_line_and_writes_nothing(display, monkeypatch, tmp_path, capsys):
    from pastil.studies import repeatability

    monkeypatch.setattr(world_module.GuiWindow, "drawing_paused", _never_drawing)
    monkeypatch.setattr(repeatability, "_window", None)
    execute = repeatability.execute

    def closed_at_the_first_execution(world, *args, **kw):  # a person closing the window as the arm starts
        world_module.p.disconnect(physicsClientId=repeatability._window.client)
        return execute(world, *args, **kw)

    monkeypatch.setattr(repeatability, "execute", closed_at_the_first_execution)
    assert main(["study", "repeatability", "--gui", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "the window was closed before the end of the study repeatability; nothing written" in err
    assert not list(tmp_path.rglob("*.h5")) and not list(tmp_path.rglob("*.png"))
