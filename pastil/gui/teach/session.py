"""The teaching session: Algorithm 1 round by round at the window, the person's go, redo, pause and stop, and the
run file rewritten after every accepted round."""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import math
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from pastil import config as cfgmod
from pastil.config.run_config import RunConfig, resolve_config
from pastil.dataset import read_run, same_config, write_run
from pastil.errors import PastilError, UnstableSimulationError
from pastil.gui.teach.input import (
    GO_KEY,
    HANDLE_HALF_M,
    HANDLE_RGB,
    KEYS_ABOVE_TARGET_M,
    MAGNITUDE_KEY,
    PAUSE_KEY,
    POLL_PERIOD_S,
    REDO_KEY,
    SPRING_RGB,
    STATUS_ABOVE_TARGET_M,
    STOP_KEY,
    WAIT_PERIOD_S,
    EventSource,
    GuiEvents,
    PersonInput,
)
from pastil.gui.teach.teacher import HumanTeacher, HumanTeacherConfig
from pastil.gui.viewer import DRAW_PERIOD_S, Pacer, Viewer, check_speed
from pastil.gui.views import task_view
from pastil.learning import make_learner
from pastil.records import RoundRecord, RunRecord
from pastil.run import Execution, RunHooks, check_output, check_seed, run_experiment, run_file_name
from pastil.sim.engines import check_gui_engine
from pastil.sim.world import GuiWindow, SimulatorError, require_display
from pastil.teachers import HUMAN

#: The name a taught run file records as its teacher.
TEACHER = HUMAN


# -- the session ------------------------------------------------------------------------------------------------

class _Stopped(Exception):
    """The person stopped the session (Q)."""


@contextlib.contextmanager
def _interrupts_deferred():
    """Hold Ctrl-C until the block is done, then raise it: a run file being made or written is finished first."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


def _say(text: str) -> None:
    print(f"pastil: {text}", file=sys.stderr, flush=True)


class TeachingSession(RunHooks):
    """One person's session of :func:`pastil.run.run_experiment`, given to it as its hooks: the person corrects
    (:attr:`teacher`), says when to correct and whether to learn from a correction or redo it, the run file is
    rewritten after every accepted round, and each execution is shown in the window, paced, and the person looked
    at every :data:`POLL_PERIOD_S` (keys, pause, stop).

    Parameters
    ----------
    person : PersonInput
        The person's input.
    teacher : HumanTeacher
        The person's force, which corrects every ξ_corr.
    path : Path
        The run file, rewritten after every accepted round (its checks, :func:`pastil.run.check_output`, are the
        caller's).
    rounds : int
        The rounds planned, for the person's information.
    window : GuiWindow, optional
        Show the session in it; without one, it runs headless (a scripted person).
    speed : float
        Simulated seconds per wall-clock second (:func:`pastil.gui.viewer.check_speed`); with a window only.
    sleep, say : callable
        How to wait between two looks at a waiting person (s), and how to tell the person (and the terminal) what
        the session waits for; injectable for tests.

    Attributes
    ----------
    saved : RunRecord or None
        What the run file holds now, None before the first accepted round.
    """

    def __init__(self, person: PersonInput, teacher: HumanTeacher, path: Path, *, rounds: int,
                 window: GuiWindow | None = None, speed: float = 1.0, sleep: Callable[[float], None] = time.sleep,
                 say: Callable[[str], None] = _say):
        self.person, self.teacher, self.path, self.rounds = person, teacher, Path(path), rounds
        self.window = window
        self.saved: RunRecord | None = None
        self._sleep, self._say = sleep, say
        self._shows = None if window is None else Viewer(math.inf, window=window)  # the session keeps the pace
        self._paused_s = 0.0
        self._pacer = Pacer(speed if window is not None else math.inf, clock=self._clock)
        self._correcting = False
        self._status = ""
        self._anchor = np.zeros(3)
        self._texts: dict[str, int] = {}  # what is drawn in the window, by PyBullet's item ids
        self._handle_lines: list[int] = []

    def _clock(self) -> float:
        """The wall clock without the time paused: a resumed execution keeps its pace instead of racing."""
        return time.monotonic() - self._paused_s

    # the run's hooks ------------------------------------------------------------------------------------------
    def before_correction(self, round_index: int) -> None:
        """Wait for the person's "go" (SPACE) before the round's ξ_corr."""
        self._wait(f"round {round_index} of {self.rounds}: SPACE to correct it", {GO_KEY: True})
        self._correcting = True

    def accept_correction(self, round_index: int) -> bool:
        """Whether the person accepts the correction just made (SPACE) or wants to redo it (R)."""
        return self._wait(f"round {round_index} of {self.rounds}: SPACE to learn from it, R to redo it",
                          {GO_KEY: True, REDO_KEY: False})

    def after_round(self, done: RoundRecord, make_record: Callable[[], RunRecord]) -> None:
        """Rewrite the run file as the record of the rounds accepted so far, which ``make_record`` makes."""
        self._show("saving the rounds so far ...")
        self.save(make_record)
        last = self.saved.rounds[-1]
        self._say(f"round {last.index} of {self.rounds} learned (cost of its xi_nc {last.nc.cost['total']:.4f}); "
                  f"{self.path} holds {len(self.saved.rounds)} rounds, final cost "
                  f"{self.saved.final.cost['total']:.4f}")

    def save(self, make_record: Callable[[], RunRecord]) -> None:
        """Write the record that ``make_record`` makes, as taught by a person, to the run file; Ctrl-C waits until
        it is written, so that the file always holds the last record made. A file that cannot be written ends the
        session with :class:`pastil.errors.WriteError`, the record kept in the rescue folder it names."""
        with _interrupts_deferred():
            record = as_taught(make_record(), self.teacher.config)
            write_run(self.path, record, force=True)
        self.saved = record

    def on_execution(self, execution: Execution):
        """As :meth:`pastil.gui.viewer.Viewer.on_execution`: show the execution about to run in the window, if any,
        and return the watcher that paces it, looks at the person every :data:`POLL_PERIOD_S` and draws the handle."""
        shown, world = None, execution.world
        if self._shows is not None:
            shown = self._shows.on_execution(execution)
            # the viewer cleared the window
            self._texts, self._handle_lines = {}, []
            self._anchor = np.asarray(task_view(execution.task_name)[0])
        correcting, self._correcting = self._correcting, False
        self._show("correct it: drag the gripper, or the arrows, Page Up/Down" if correcting else "watch")
        self.person.forget()
        self._pacer.start()
        poll_every = max(1, int(round(POLL_PERIOD_S / world.dt_s)))
        draw_every = max(1, int(round(DRAW_PERIOD_S / world.dt_s)))

        def watcher(k: int, t_s: float, world, events: list) -> None:
            if shown is not None:
                shown(k, t_s, world, events)
            if k % poll_every == 0:
                self._poll()
                self._pacer.wait(t_s)
            if self.window is not None and correcting and k % draw_every == 0:
                self._draw_handle(world.end_effector_position())

        return watcher

    # the person ------------------------------------------------------------------------------------------------
    def _poll(self) -> None:
        """Look at the person: M switches the keyboard's magnitude, Q stops, P pauses."""
        person = self.person
        person.poll()
        if person.take(MAGNITUDE_KEY):
            self.teacher.next_magnitude()
            self._show()
        if person.take(STOP_KEY):
            raise _Stopped
        if person.take(PAUSE_KEY):
            self._pause()

    def _pause(self) -> None:
        """Hold everything (the simulation waits in its watcher) until P again; Q stops."""
        paused_at = time.monotonic()
        kept = f" ({len(self.saved.rounds)} rounds saved)" if self.saved else ""
        status = self._status
        self._show(f"paused{kept}: P to go on, Q to stop")
        while True:
            self._sleep(WAIT_PERIOD_S)
            self.person.poll()
            if self.person.take(STOP_KEY):
                raise _Stopped
            if self.person.take(PAUSE_KEY):
                break
        self._paused_s += time.monotonic() - paused_at
        self._show(status)

    def _wait(self, prompt: str, choices: dict[int, bool]) -> bool:
        """Show ``prompt`` and wait for one of the keys of ``choices``; return its value."""
        self._show(prompt)
        self._say(prompt)
        self.person.forget()
        while True:
            self._poll()
            for key, value in choices.items():
                if self.person.take(key):
                    return value
            self._sleep(WAIT_PERIOD_S)

    # the window -------------------------------------------------------------------------------------------------
    def _show(self, status: str | None = None) -> None:
        """Write what the session does (``status``, or the last one) and the keys in the window, if any."""
        if status is not None:
            self._status = status
        if self.window is None:
            return
        keys = f"P pause   Q stop   M the keys' force: {self.teacher.key_force_n:g} N"
        for name, text, above in (("status", self._status, STATUS_ABOVE_TARGET_M),
                                  ("keys", keys, KEYS_ABOVE_TARGET_M)):
            self._texts[name] = self.window.text(text, self._anchor + [0.0, 0.0, above],
                                                 replace=self._texts.get(name, -1))

    def _draw_handle(self, at_m: np.ndarray) -> None:
        """The handle as a cross and the spring from the end effector to it; both of no size without a handle."""
        handle = at_m if self.teacher.handle_m is None else self.teacher.handle_m
        segments = [(at_m, handle, SPRING_RGB, 2.0)] + [
            (handle - HANDLE_HALF_M * axis, handle + HANDLE_HALF_M * axis, HANDLE_RGB, 4.0) for axis in np.eye(3)]
        replace = self._handle_lines or [-1] * len(segments)
        self._handle_lines = [self.window.line(start, end, rgb, width, item)
                              for (start, end, rgb, width), item in zip(segments, replace)]


def as_taught(record: RunRecord, config: HumanTeacherConfig) -> RunRecord:
    """``record`` as a person taught it: its teacher ``human``, with the teacher's settings."""
    return dataclasses.replace(record, config=record.config | {"teacher": TEACHER,
                                                               "teacher_config": cfgmod.to_dict(config)})


# -- a whole session ----------------------------------------------------------------------------------------------

class Ended(enum.Enum):
    """How a teaching session ended, with the exit status of ``pastil teach`` that says it.

    A stop, a closed window or every round done are the person's choice (0); an interrupt is Ctrl-C's 130; a
    simulation that diverged is a failure (1). ``str()`` is the words the command line says it in.
    """

    DONE = "done", 0
    STOPPED = "stopped", 0
    WINDOW_CLOSED = "window closed", 0
    INTERRUPTED = "interrupted", 130
    UNSTABLE = "unstable", 1

    def __init__(self, words: str, exit_status: int):
        self.words, self.exit_status = words, exit_status

    def __str__(self) -> str:
        return self.words


@dataclass(frozen=True)
class Taught:
    """How a teaching session ended, and what it kept.

    Attributes
    ----------
    path : Path or None
        The run file; None when no round was accepted (nothing is written).
    record : RunRecord or None
        What the file holds.
    ended : Ended
        ``DONE`` (every round), ``STOPPED`` (Q), ``INTERRUPTED`` (Ctrl-C), ``WINDOW_CLOSED`` or ``UNSTABLE`` (the
        simulation diverged, e.g. under too hard a push; the reason was said).
    """

    path: Path | None
    record: RunRecord | None
    ended: Ended


def check_display() -> None:
    """Raise :class:`pastil.errors.NoDisplayError` (one line, at once) when the window cannot open here."""
    # a person teaches at a screen: without one there is nothing to run, not a headless way to run it
    require_display("pastil teach's window", "on a machine without one: xvfb-run, with nobody to teach")


def check_start(path, task: str, learner: str, variant: str, cfg: RunConfig) -> RunRecord:
    """The run that ``--from`` continues, read and checked: one of ``task`` by ``learner`` in ``variant`` made
    with the settings of ``cfg`` but its rounds and teacher, by a learner that can load its state.

    Raises
    ------
    pastil.errors.PastilError
        In one line: a file that is not a complete run file (:func:`pastil.dataset.read_run`), of another task,
        learner or variant, or with other settings.
    """
    start = read_run(path)
    if (start.task, start.learner, start.variant) != (task, learner, variant):
        raise PastilError(f"{path} is a run of {start.task} by {start.learner} ({start.variant}); this session "
                          f"can continue only one of {task} by {learner} ({variant})")
    if not hasattr(make_learner(learner, cfg.learner), "load_state"):
        raise PastilError(f"the learner {learner!r} cannot continue a run: it has no load_state")
    stored = {key: value for key, value in start.config.items() if key != "teacher_config"}
    wanted = cfgmod.to_dict(cfg) | {"task_name": task, "learner_name": learner, "rounds": stored.get("rounds"),
                                    "teacher": stored.get("teacher", cfg.teacher)}
    if not same_config(stored, wanted, task, learner):
        raise PastilError(f"{path} was made with other settings (pastil inspect {path} lists them); continue it "
                          "with the same --profile, --config and --set")
    return start


def teach(task: str, learner: str, *, seed: int = 0, out_dir: Path = Path("data/teach"), variant: str = "default",
          profile: str = "default", rounds: int | None = None, toml_path=None, assignments=(), start_path=None,
          force: bool = False, speed: float = 1.0, events: EventSource | None = None,
          config: HumanTeacherConfig | None = None, sleep: Callable[[float], None] = time.sleep,
          say: Callable[[str], None] = _say) -> Taught:
    """Teach ``task`` to ``learner`` with a person's corrections (Algorithm 1); the run file is written after every
    accepted round.

    Parameters
    ----------
    seed, out_dir, variant, profile, rounds, toml_path, assignments, force
        As :func:`pastil.run.run_to_file`; the file is ``out_dir`` / :func:`pastil.run.run_file_name`.
    start_path : path, optional
        Continue from this run's policy and learner state (:func:`check_start`).
    speed : float
        Simulated seconds per wall-clock second in the window (1: real time).
    events : EventSource, optional
        The person's input; by default a window opens (:class:`pastil.errors.NoDisplayError` without a display)
        and its mouse and keys are read (:class:`GuiEvents`). Given, the session runs headless.
    config : HumanTeacherConfig, optional
        How the input becomes a force.
    sleep, say : callable
        As :class:`TeachingSession`.
    """
    check_seed(seed)
    check_speed(speed)
    cfg = resolve_config(task, learner, variant, profile=profile, toml_path=toml_path, assignments=assignments,
                         rounds=rounds)
    check_gui_engine(cfg.engine, "pastil teach")
    start = None if start_path is None else check_start(start_path, task, learner, variant, cfg)
    path = Path(out_dir) / run_file_name(task, learner, variant, seed)
    if start_path is not None and path.resolve() == Path(start_path).resolve():
        raise PastilError(f"the session would overwrite {path}, which it continues; give another --seed or --out")
    check_output(path, force=force)
    with contextlib.ExitStack() as stack:
        window = None
        if events is None:
            window = stack.enter_context(GuiWindow())
            events = GuiEvents(window)
        person = PersonInput(events)
        session = TeachingSession(person, HumanTeacher(person, config), path, rounds=cfg.rounds, window=window,
                                  speed=speed, sleep=sleep, say=say)
        try:
            record = run_experiment(task, learner, cfg, seed, variant=variant, start=start, hooks=session)
        except _Stopped:
            ended = Ended.STOPPED
        except KeyboardInterrupt:
            ended = Ended.INTERRUPTED
        except UnstableSimulationError as exc:  # e.g. the robot pushed to ten times its joints' rated speeds
            say(f"{exc}; the session ends")
            ended = Ended.UNSTABLE
        except SimulatorError:  # PyBullet's, once its window is closed; anything else is a bug to see
            if window is None or not window.was_closed():
                raise
            ended = Ended.WINDOW_CLOSED
        else:
            session.save(lambda: record)  # its final evaluation, shown, gives the last checkpoint's data again
            ended = Ended.DONE
    saved = session.saved
    return Taught(None if saved is None else path, saved, ended)
