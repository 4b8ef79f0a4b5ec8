"""A person as the teacher (``pastil teach``): the force follows the mouse's handle through a spring-damper capped
at the safe human force, the keyboard pushes as the screen shows, the force is logged as the oracle's, a paused,
stopped or interrupted session leaves a complete run file of the rounds accepted, a redo replaces the correction,
``--from`` continues the same policy, and without a display the command is one line at once.

The person is a script of PyBullet's input events, and the sessions run in DIRECT mode, without a window."""

from __future__ import annotations

import time
import types

import numpy as np
import pytest

from pastil.cli import main
from pastil.dataset import check_one_configuration, costs_table, read_run
from pastil.errors import DataFileError, PastilError
from pastil.gui.teach import (
    GO_KEY,
    KEY_IS_DOWN,
    KEY_WAS_RELEASED,
    KEY_WAS_TRIGGERED,
    LEFT_BUTTON,
    MAGNITUDE_KEY,
    MOUSE_BUTTON,
    MOUSE_MOVE,
    PAUSE_KEY,
    POLL_PERIOD_S,
    REDO_KEY,
    STOP_KEY,
    Ended,
    HumanTeacher,
    HumanTeacherConfig,
    PersonInput,
    Taught,
    check_start,
    teach,
    viewing_direction,
)
from pastil.gui.views import task_view
from pastil.run import resolve_config, run_experiment
from pastil.sim.world import World, p
from pastil.tasks import make_task

SHORT = ["task.duration_s=0.5"]  # Lift holding for 0.5 s: short executions
POLLS = int(round(0.5 / POLL_PERIOD_S))  # the looks at the person during one of them
K, D, CAP = 300.0, 120.0, 148.5  # the handle's default spring, damper and cap


class Script:
    """A person as frames, one per look: ``(mouse events, keys)``, or a callable returning one (to check something
    while the session waits on it); after the last, nothing happens, and a session still waiting fails."""

    def __init__(self, camera, frames):
        self._camera, self.frames, self.looks, self._keys = camera, list(frames), 0, {}

    def mouse_events(self):
        self.looks += 1
        if self.looks > len(self.frames) + 10_000:
            raise AssertionError("the session waits for a key the script never gives")
        frame = self.frames[self.looks - 1] if self.looks <= len(self.frames) else ((), {})
        mouse, self._keys = frame() if callable(frame) else frame
        return mouse

    def key_events(self):
        return self._keys

    def camera(self):
        return self._camera


def idle(n):
    return [((), {})] * n


def tap(key):
    return [((), {key: KEY_WAS_TRIGGERED | KEY_IS_DOWN})]


def hold(key, n):
    return [((), {key: KEY_IS_DOWN})] * n


def mouse(pixel, state=None):
    """A move to ``pixel``, or the left button's ``state`` there."""
    kind, button, bits = (MOUSE_MOVE, -1, 0) if state is None else (MOUSE_BUTTON, LEFT_BUTTON, state)
    return [((kind, float(pixel[0]), float(pixel[1]), button, bits),), {}]


@pytest.fixture(scope="module")
def camera():
    with World() as world:
        return world.camera(*task_view("lift"), width=640, height=480)


def _teacher(camera, frames):
    person = PersonInput(Script(camera, frames))
    return person, HumanTeacher(person)


# -- the force: a spring-damper to the handle, capped; the keyboard -------------------------------------------------

def test_the_force_is_the_spring_damper_between_the_mouse_s_handle_and_the_end_effector(camera):
    x, v = np.array([0.45, 0.05, 0.40]), np.array([0.1, -0.2, 0.05])
    right, up, n = camera.view[0, :3], camera.view[1, :3], viewing_direction(camera)
    screen = np.eye(3) - np.outer(n, n)  # the damper acts in the plane of the screen
    handle = x + 0.04 * right + 0.03 * up  # on the plane through the end effector, facing the camera
    speed = 0.2  # m/s along the screen's right, once the mouse moves
    path = [handle + speed * right * j * POLL_PERIOD_S for j in range(7)]
    frames = [mouse(camera.pixels(path[0])[0], KEY_WAS_TRIGGERED | KEY_IS_DOWN)]
    frames += [mouse(camera.pixels(h)[0]) for h in path[1:]]
    person, teacher = _teacher(camera, frames)
    assert np.array_equal(teacher.force(0.0, x, v), np.zeros(3))  # nothing pressed yet

    person.poll()
    force = teacher.force(0.0, x, v)
    np.testing.assert_allclose(teacher.handle_m, handle, atol=1e-9)
    np.testing.assert_allclose(force, K * (handle - x) - D * screen @ v, atol=1e-6)  # the handle still: ḣ = 0
    for j in range(1, 7):  # the mouse moves; after the velocity's window (0.05 s) ḣ is the handle's speed
        person.poll()
        force = teacher.force(j * POLL_PERIOD_S, x, v)
    np.testing.assert_allclose(teacher.handle_m, path[-1], atol=1e-9)
    np.testing.assert_allclose(force, K * (path[-1] - x) + D * screen @ (speed * right - v), atol=1e-6)
    assert np.linalg.norm(force) < CAP


def test_the_force_saturates_at_the_safe_human_force_of_appendix_c(camera):
    x, v = np.array([0.45, 0.0, 0.40]), np.array([0.0, 0.0, -0.3])
    right, n = camera.view[0, :3], viewing_direction(camera)
    handle = x + 2.0 * right  # 600 N of spring
    person, teacher = _teacher(camera, [mouse(camera.pixels(handle)[0], KEY_WAS_TRIGGERED | KEY_IS_DOWN)])
    person.poll()
    force = teacher.force(0.0, x, v)
    pulled = K * (handle - x) - D * (np.eye(3) - np.outer(n, n)) @ v
    assert np.linalg.norm(pulled) > 2 * CAP
    np.testing.assert_allclose(np.linalg.norm(force), CAP, rtol=1e-12)
    np.testing.assert_allclose(force, CAP * pulled / np.linalg.norm(pulled), atol=1e-6)
    with pytest.raises(ValueError, match=r"key_forces_n must be forces in \(0, 148.5\] N"):
        HumanTeacherConfig(key_forces_n=(200.0,))


def test_the_keyboard_pushes_as_the_screen_shows_at_the_magnitude_m_chooses(camera):
    right = camera.view[0, :3] * [1, 1, 0]
    right /= np.linalg.norm(right)
    away = np.cross([0.0, 0.0, 1.0], right)
    assert viewing_direction(camera)[:2] @ away[:2] > 0  # away from the viewer, into the screen
    frames = [((), {p.B3G_RIGHT_ARROW: KEY_IS_DOWN}), ((), {p.B3G_UP_ARROW: KEY_IS_DOWN, p.B3G_PAGE_UP: KEY_IS_DOWN}),
              ((), {p.B3G_LEFT_ARROW: KEY_IS_DOWN, p.B3G_RIGHT_ARROW: KEY_IS_DOWN}), ((), {})]
    person, teacher = _teacher(camera, frames)
    x, v = np.array([0.45, 0.0, 0.4]), np.zeros(3)
    person.poll()
    np.testing.assert_allclose(teacher.force(0.0, x, v), 10.0 * right, atol=1e-12)
    teacher.next_magnitude()
    person.poll()  # two keys: diagonally, at the same magnitude
    np.testing.assert_allclose(teacher.force(0.01, x, v), 30.0 * (away + [0, 0, 1]) / np.sqrt(2), atol=1e-12)
    person.poll()  # opposite keys cancel
    assert np.array_equal(teacher.force(0.02, x, v), np.zeros(3))
    person.poll()
    assert np.array_equal(teacher.force(0.03, x, v), np.zeros(3))


# -- sessions -------------------------------------------------------------------------------------------------------

def _session(tmp_path, frames, camera, *, rounds=1, learner="pastil", start_path=None, seed=0, said=None):
    return teach("lift", learner, seed=seed, out_dir=tmp_path, rounds=rounds, assignments=SHORT,
                 start_path=start_path, events=Script(camera, frames), sleep=lambda s: None,
                 say=(said if said is not None else []).append)


def _drag_round(camera):
    """One round: watch ξ_nc, go, drag the handle 5 cm above the start for 0.2 s of ξ_corr, accept."""
    above = make_task("lift", resolve_config("lift", "pastil", assignments=SHORT).task).demonstration()[1][0, :3]
    pixel = camera.pixels(above + [0.0, 0.0, 0.05])[0]
    return (idle(POLLS) + tap(GO_KEY) + [mouse(pixel, KEY_WAS_TRIGGERED | KEY_IS_DOWN)] + idle(19)
            + [mouse(pixel, KEY_WAS_RELEASED)] + idle(POLLS - 21) + tap(GO_KEY))


@pytest.fixture(scope="module")
def taught(tmp_path_factory, camera):
    """A one-round session whose person drags the gripper up."""
    return _session(tmp_path_factory.mktemp("taught"), _drag_round(camera), camera)


def test_a_session_logs_the_person_s_force_as_the_oracle_s_and_records_the_teacher_as_human(taught, capsys):
    assert taught.ended is Ended.DONE and taught.path.exists()
    run = read_run(taught.path)
    (rnd,) = run.rounds
    force = rnd.corr.teacher_force_n
    # pressed at the first look of ξ_corr (after its step 0), released at its 21st (after step 200)
    pushed = np.linalg.norm(force, axis=1) > 0
    assert pushed[1:21].all() and not pushed[0] and not pushed[21:].any()
    assert force[1, 2] > 0 and np.linalg.norm(force, axis=1).max() <= CAP + 1e-9  # up to the handle at first; capped
    assert np.linalg.norm(rnd.corr.pose[20, :3] - rnd.nc.pose[20, :3]) > 0.005  # the person moved the gripper
    assert run.config["teacher"] == "human" and run.config["rounds"] == 1
    assert run.config["teacher_config"]["handle"]["max_force_n"] == CAP
    # an ordinary run file: the readers, the tables and inspect take it as they take an oracle run's
    assert check_one_configuration([taught.path])[0].settings["teacher"] == "human"
    assert set(costs_table([taught.path])["label"]) == {"round_000", "final"}
    assert main(["inspect", str(taught.path)]) == 0 and "teacher" in capsys.readouterr().out


@pytest.mark.slow
def test_a_paused_session_has_written_its_rounds_a_redo_replaces_a_correction_and_a_stop_keeps_them(
        tmp_path, camera):
    path = tmp_path / "lift_pastil_default_seed000.h5"
    seen = {}

    def while_paused():
        seen["paused"] = read_run(path)  # complete and readable while the session waits
        return (), {}

    mouse_down = mouse((320.0, 200.0), KEY_WAS_TRIGGERED | KEY_IS_DOWN)
    frames = (idle(POLLS) + tap(GO_KEY) + [mouse_down] + idle(POLLS - 1)  # round 0, a first correction by mouse
              + tap(REDO_KEY) + [mouse((320.0, 200.0), KEY_WAS_RELEASED)] + tap(GO_KEY)  # redo it: by keyboard
              + tap(MAGNITUDE_KEY) + hold(p.B3G_PAGE_UP, 10) + idle(POLLS - 11) + tap(GO_KEY)  # 30 N up; accept
              + idle(10) + tap(PAUSE_KEY) + [while_paused] + idle(5) + tap(STOP_KEY))  # round 1's ξ_nc: pause, stop
    said = []
    stopped = _session(tmp_path, frames, camera, rounds=2, said=said)
    assert stopped.ended is Ended.STOPPED and stopped.path == path
    run = read_run(path)
    assert len(run.rounds) == 1 and run.config["rounds"] == 1 and run.final is not None
    assert np.array_equal(seen["paused"].final.pose, run.final.pose)
    # the round learned from its second correction: 30 N up from the keyboard, nothing from the mouse
    force = run.rounds[0].corr.teacher_force_n
    np.testing.assert_array_equal(force[2:12], np.tile([0.0, 0.0, 30.0], (10, 1)))  # held from the second look on
    assert not force[12:].any() and not force[:2].any()
    # what the file's final evaluation draws is what an ordinary run of as many rounds draws
    oracle = run_experiment("lift", "pastil", resolve_config("lift", "pastil", rounds=1, assignments=SHORT), 0)
    assert run.final.draws == oracle.final.draws
    assert any("SPACE to correct it" in line for line in said)


def test_ctrl_c_keeps_the_rounds_accepted(tmp_path, camera):
    def interrupt():
        raise KeyboardInterrupt

    frames = _drag_round(camera) + idle(POLLS) + idle(POLLS // 2) + [interrupt]  # round 1's ξ_nc, halfway
    interrupted = _session(tmp_path, frames, camera, rounds=3)
    assert interrupted.ended is Ended.INTERRUPTED and len(read_run(interrupted.path).rounds) == 1


# -- --from ---------------------------------------------------------------------------------------------------------

def test_from_continues_the_saved_policy_and_learner(taught, tmp_path, camera):
    start = read_run(taught.path)
    assert not np.array_equal(start.rounds[-1].w_p, start.w_p0)  # the saved policy learned from the drag
    frames = idle(POLLS) + tap(GO_KEY) + idle(POLLS) + tap(GO_KEY)
    continued = read_run(_session(tmp_path, frames, camera, start_path=taught.path).path)
    assert np.array_equal(continued.w_k0, start.rounds[-1].w_k) and np.array_equal(continued.w_p0, start.rounds[-1].w_p)
    # the first reference executed is the saved final one, and the learner remembers the saved round's segments
    assert np.array_equal(continued.rounds[0].nc.reference, start.final.reference)
    assert np.array_equal(continued.rounds[0].update.prev_segment, start.learner_state["prev_segment"])


def test_from_refuses_another_run_in_one_line(taught, tmp_path):
    cfg = resolve_config("lift", "pastil", assignments=SHORT)
    with pytest.raises(PastilError, match="is a run of lift by pastil .default.; this session can continue only "
                                          "one of lift by ha-pastil"):
        check_start(taught.path, "lift", "ha-pastil", "default", resolve_config("lift", "ha-pastil"))
    with pytest.raises(PastilError, match="was made with other settings"):
        check_start(taught.path, "lift", "pastil", "default", resolve_config("lift", "pastil"))
    assert check_start(taught.path, "lift", "pastil", "default", cfg).task == "lift"
    (tmp_path / "broken.h5").write_bytes(b"not a run")
    with pytest.raises(DataFileError, match="broken.h5"):
        check_start(tmp_path / "broken.h5", "lift", "pastil", "default", cfg)
    with pytest.raises(PastilError, match="would overwrite .* which it continues"):
        teach("lift", "pastil", out_dir=taught.path.parent, assignments=SHORT, start_path=taught.path, force=True,
              events=Script(None, []))


# -- the command line ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("ended", list(Ended))
@pytest.mark.parametrize("kept", [True, False], ids=["rounds kept", "nothing kept"])
def test_teach_exits_with_the_status_its_end_carries(ended, kept, monkeypatch, tmp_path, capsys):
    import pastil.gui.teach

    record = types.SimpleNamespace(rounds=[None, None]) if kept else None
    monkeypatch.setattr(pastil.gui.teach, "check_display", lambda: None)
    monkeypatch.setattr(pastil.gui.teach, "teach",
                        lambda *a, **k: Taught(tmp_path / "run.h5" if kept else None, record, ended))
    status = main(["teach", "lift", "--out", str(tmp_path)])
    # nothing kept is a failure even of a session the person ended; an interrupt stays 130
    assert status == (ended.exit_status if kept else ended.exit_status or 1)
    assert {Ended.DONE: 0, Ended.STOPPED: 0, Ended.WINDOW_CLOSED: 0, Ended.INTERRUPTED: 130,
            Ended.UNSTABLE: 1}[ended] == ended.exit_status
    err = capsys.readouterr().err
    assert (f"pastil: {ended};" in err) == (kept and ended is not Ended.DONE)


def test_without_a_display_teach_is_one_line_at_once_and_a_run_refuses_the_human_teacher(monkeypatch, tmp_path,
                                                                                         capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    begun = time.monotonic()
    assert main(["teach", "lift", "--learner", "pastil", "--out", str(tmp_path)]) == 1
    assert time.monotonic() - begun < 10.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no display for pastil teach's window" in err and "--gui" not in err
    assert main(["run", "lift", "--set", "teacher=human", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "teacher 'human' is a person at the window: `pastil teach` asks one" in err
    assert not list(tmp_path.glob("*.h5"))
