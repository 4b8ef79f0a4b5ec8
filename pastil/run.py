"""A learning run: Algorithm 1 of the thesis, end to end, producing one :class:`pastil.records.RunRecord`.

Each round: ξ_ref from the DMP rollout; ξ_nc from an execution without correction; ξ_corr from an execution with
the teacher's corrections (the task's oracle unless another teacher is set: :mod:`pastil.teachers`); the learner's
update; the new weights. The round's random draws (the box's mass) are made once and used for both executions, so
their difference is the correction alone (section 3.2, Appendix B).
Every execution rebuilds its world from scratch, so the same configuration and seed give bit-identical data in any
process, and watched in the GUI or not (:mod:`pastil.gui.viewer`: one window for the whole run, each execution rebuilt
in it).

Whatever watches a run, or takes part in it, is one :class:`RunHooks` object, after dm_control's ``composer.Task``:
named hooks that do nothing by default, which a subclass overrides. The progress bar of ``pastil run``, the live
viewer (:class:`pastil.gui.viewer.Viewer`) and a person teaching (:class:`pastil.gui.teach.TeachingSession`) are
each one; several are one through :func:`combine`.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from pastil import config as cfgmod
from pastil.config.run_config import RunConfig, check_log_rate, resolve_config
from pastil.dataset import write_run
from pastil.episode import execute
from pastil.errors import ConfigError, OutputExistsError, PastilError, UnstableSimulationError
from pastil.io.provenance import ensure_writable
from pastil.learning import SEGMENT_NAMES, make_learner
from pastil.policy import Policy
from pastil.records import ExecutionRecord, RoundRecord, RunRecord
from pastil.sim.engines import check_gui_engine, world_class
from pastil.sim.protocol import World
from pastil.sim.world import SimulatorError
from pastil.tasks import make_task
from pastil.teachers import RoundView, make_teacher

if TYPE_CHECKING:
    from pastil.sim.world import GuiWindow

#: A scene watcher (:attr:`pastil.tasks.base.Scene.watchers`): called after each control step with the step's index,
#: its time (s), the world and the execution's events so far.
Watcher = Callable[[int, float, World, list], None]


@dataclasses.dataclass(frozen=True)
class Stage:
    """Which execution of a run this is.

    Attributes
    ----------
    name : str
        ``'nc'`` and ``'corr'`` (a round's ξ_nc and ξ_corr), ``'final'`` (the evaluation after the last round) or
        ``'constant <K> N/m'`` (a constant-stiffness evaluation of the final policy).
    round_index : int
        The round; for an evaluation, the rounds done before it.
    rounds : int
        The rounds the run makes.
    """

    name: str
    round_index: int
    rounds: int

    @property
    def label(self) -> str:
        """What executes, in words (the viewer's label, and the reason of an unstable execution)."""
        if self.name in ("nc", "corr"):
            return f"round {self.round_index}, xi_{self.name}"
        return "final evaluation" if self.name == "final" else f"{self.name} evaluation"


@dataclasses.dataclass(frozen=True, eq=False)
class Execution:
    """An execution about to run, as :meth:`RunHooks.on_execution` sees it: its scene is built in ``world``.

    Attributes
    ----------
    stage : Stage
        Which execution of the run it is.
    task_name : str
        The task's registered name.
    world : pastil.sim.protocol.World
        The world it runs in, of the run's engine (built in :attr:`RunHooks.window`, if any).
    reference : array, shape (n_ctrl, 6)
        The reference pose at the control rate (position m first).
    stiffness : array, shape (n_ctrl, 3)
        The translational stiffness at the control rate, N/m.
    stiffness_bounds_n_per_m : (float, float)
        The run's stiffness bounds.
    """

    stage: Stage
    task_name: str
    world: World
    reference: np.ndarray
    stiffness: np.ndarray
    stiffness_bounds_n_per_m: tuple[float, float]


class RunHooks:
    """What watches a run of Algorithm 1, or takes part in it: every hook does nothing by default, and a subclass
    overrides those it needs (:func:`run_experiment`). A hook may end the run by raising.

    Attributes
    ----------
    window : pastil.sim.world.GuiWindow or None
        The window every execution is built in; None (the default): headless.
    shows_window : bool
        Whether the hooks show the run in a window (the run then refuses an engine the GUI cannot show, at once).
    teacher : teacher or None
        Who corrects every ξ_corr (:mod:`pastil.teachers`); None (the default): the configuration's ``teacher``.
    """

    window: GuiWindow | None = None
    shows_window = False
    teacher = None

    def on_execution(self, execution: Execution) -> Watcher | None:
        """Before each execution, its scene built: return a watcher to call after every control step, or None (the
        default, and then the execution does no work for the hooks at all)."""
        return None

    def before_correction(self, round_index: int) -> None:
        """Before each ξ_corr of round ``round_index``."""

    def accept_correction(self, round_index: int) -> bool:
        """After each ξ_corr of round ``round_index``: whether to learn from it (True, the default) or execute the
        correction again, under the same draws, before the update (False)."""
        return True

    def after_round(self, done: RoundRecord, make_record: Callable[[], RunRecord]) -> None:
        """After each round's update: ``done`` is its record, and ``make_record()`` makes the run record of the rounds
        so far (their final evaluation executed headless, under the draws that a run of that many rounds makes);
        it simulates only if called."""


class _Combined(RunHooks):
    """Several hooks as one (:func:`combine`)."""

    def __init__(self, hooks: tuple[RunHooks, ...]):
        self.hooks = hooks

    @property
    def window(self) -> GuiWindow | None:  # asked when needed: a viewer opens its window when first asked
        return next((h.window for h in self.hooks if h.window is not None), None)

    @property
    def shows_window(self) -> bool:
        return any(h.shows_window for h in self.hooks)

    @property
    def teacher(self):
        return next((h.teacher for h in self.hooks if h.teacher is not None), None)

    def on_execution(self, execution: Execution) -> Watcher | None:
        watchers = [w for w in (h.on_execution(execution) for h in self.hooks) if w is not None]
        if not watchers:
            return None

        def watcher(k: int, t_s: float, world: World, events: list) -> None:
            for each in watchers:
                each(k, t_s, world, events)

        return watcher

    def before_correction(self, round_index: int) -> None:
        for h in self.hooks:
            h.before_correction(round_index)

    def accept_correction(self, round_index: int) -> bool:
        return all([h.accept_correction(round_index) for h in self.hooks])  # every one asked

    def after_round(self, done: RoundRecord, make_record: Callable[[], RunRecord]) -> None:
        for h in self.hooks:
            h.after_round(done, make_record)


def combine(*hooks: RunHooks | None) -> RunHooks:
    """One hooks object that calls each of ``hooks`` (None ones left out) in order: a correction is accepted when
    every one accepts it; the window and the teacher are the first one's that has one."""
    given = tuple(h for h in hooks if h is not None)
    return given[0] if len(given) == 1 else _Combined(given)


def task_world(cfg: RunConfig, **world_kw):
    """A fresh world of ``cfg``'s engine, control rate, robot and contact friction (``world_kw``: the world's own
    arguments, e.g. the window it is built in)."""
    return world_class(cfg.engine)(dt_s=cfg.control_dt_s, robot_model=cfg.robot_model,
                                   box_friction=cfg.contact_friction, **world_kw)


def execute_scene(world, task, scene, reference: np.ndarray, stiffness: np.ndarray, oracle, cfg: RunConfig, *,
                  command_seed: tuple[int, ...] = (0,)) -> ExecutionRecord:
    """Execute the reference at the control rate in ``world``, in which ``task`` built ``scene``, under ``cfg``'s
    controller with ``oracle`` as the teacher (None: no teacher); the record without the scene's events. The
    command delays of a delayed command link are drawn from ``command_seed``."""
    return execute(world, reference, stiffness, q_nominal=np.asarray(task.nominal_orientation_xyzw),
                   force_fn=oracle, on_step=scene.on_step, tracked_bodies=scene.bodies, log_every=cfg.log_every,
                   controller=cfg.controller, stiffness_range_n_per_m=cfg.stiffness_bounds_n_per_m,
                   command_rng=np.random.default_rng(np.random.SeedSequence(command_seed)))


def execute_task(task, reference: np.ndarray, stiffness: np.ndarray, draws: dict[str, float], oracle,
                 cfg: RunConfig, *, hooks: RunHooks | None = None, stage: Stage | None = None,
                 command_seed: tuple[int, ...] = (0,)) -> ExecutionRecord:
    """Build the task's scene in a fresh world of ``cfg``'s engine and robot and execute the reference at the control
    rate under ``cfg``'s controller; with ``hooks``, in their window, and shown to their
    :meth:`RunHooks.on_execution` as ``stage``. The record holds the scene's events. ``command_seed`` seeds the
    command delays of a delayed command link (the run's seed, round and execution, so that each execution draws its
    own and a run is bit-identical given its seed).

    An unstable simulation is re-raised with the stage's label (which round, which execution) in its reason.
    """
    hooks = hooks or RunHooks()
    window = hooks.window
    shown = {} if window is None else {"window": window}  # only PyBullet's world is built in a window
    with task_world(cfg, **shown) as world:
        scene = task.build(world, draws)
        if stage is not None:
            watcher = hooks.on_execution(Execution(stage, task.name, world, reference, stiffness,
                                                   cfg.stiffness_bounds_n_per_m))
            if watcher is not None:
                scene.watchers.append(watcher)
        try:
            record = execute_scene(world, task, scene, reference, stiffness, oracle, cfg, command_seed=command_seed)
        except UnstableSimulationError as exc:
            if stage is None:
                raise
            raise UnstableSimulationError(f"{stage.label}: {exc.reason}", exc.time_s) from None
    return dataclasses.replace(record, events=tuple(scene.events))


def _kept(task, ex: ExecutionRecord, draws: dict[str, float], *, cost: dict[str, float] | None) -> ExecutionRecord:
    """What a run keeps of an execution (what its file stores): its moving bodies, its ``draws`` and ``cost``, not
    the loop's times and torques."""
    moving = {name: xyz for name, xyz in ex.bodies.items() if name not in task.static_bodies}
    return dataclasses.replace(ex, bodies=moving, draws=draws, cost=cost, t_s=None, torque_nm=None)


def check_seed(seed) -> None:
    """Refuse a seed that is not a non-negative integer."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")


def run_experiment(task_name: str, learner_name: str, cfg: RunConfig, seed: int, *, variant: str = "default",
                   start: RunRecord | None = None, hooks: RunHooks | None = None) -> RunRecord:
    """Run Algorithm 1 and return its record (nothing is written here; see :func:`pastil.dataset.write_run`).

    Parameters
    ----------
    start : RunRecord, optional
        Continue from this run's policy: the weights after its last round and its learner's state (the learner's
        ``load_state``); the demonstration still gives the DMPs' start and goal. ``w_k0`` and ``w_p0`` are then
        the weights continued from.
    hooks : RunHooks, optional
        What watches the run or takes part in it (a progress bar, the live viewer, a person teaching; several
        through :func:`combine`): its window shows every execution (the data are the same without it), its teacher
        corrects instead of ``cfg.teacher``, and its hooks are called between executions.
    """
    check_seed(seed)
    hooks = hooks or RunHooks()
    task = make_task(task_name, cfg.task)
    learner = make_learner(learner_name, cfg.learner)
    teacher = make_teacher(cfg.teacher) if hooks.teacher is None else hooks.teacher
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    n_ctrl = int(round(task.config.duration_s / cfg.control_dt_s))
    t_ctrl = np.arange(n_ctrl) * cfg.control_dt_s
    t_log = t_ctrl[:: cfg.log_every]
    policy = Policy.from_demonstration(*task.demonstration(rate_hz=check_log_rate(cfg)), config=cfg.policy)
    if start is not None:
        last = start.rounds[-1]
        policy = dataclasses.replace(policy, w_k=last.w_k, w_p=last.w_p)
        learner.load_state(start.learner_state)
    w_k0, w_p0 = policy.w_k.copy(), policy.w_p.copy()
    k_max = cfg.policy.stiffness_max_n_per_m

    def evaluated(ex: ExecutionRecord, draws: dict[str, float]) -> ExecutionRecord:
        """The execution ``ex`` as the run keeps it, costed."""
        cost = task.cost(t_log, ex.pose, ex.stiffness, ex.bodies, stiffness_max_n_per_m=k_max)
        return _kept(task, ex, draws, cost=cost)

    def finish(done: list[RoundRecord], learned: Policy, draw_from: np.random.Generator,
               shown_to: RunHooks) -> RunRecord:
        """The record of the rounds ``done``, ``learned`` evaluated after them under the next draws of
        ``draw_from``, shown to ``shown_to``."""
        draws = task.draw(draw_from)
        reference = learned.rollout(t_ctrl)
        final = evaluated(execute_task(task, reference, learned.stiffness(t_ctrl), draws, None, cfg,
                                       hooks=shown_to, stage=Stage("final", len(done), cfg.rounds),
                                       command_seed=(seed, len(done), 2)), draws)
        evaluations = {}
        for j, k in enumerate(cfg.constant_stiffness_evaluations_n_per_m):
            constant = np.full((n_ctrl, 3), float(k))
            ex = execute_task(task, reference, constant, draws, None, cfg, hooks=shown_to,
                              stage=Stage(f"constant {k:g} N/m", len(done), cfg.rounds),
                              command_seed=(seed, len(done), 3 + j))
            evaluations[f"constant_{k:g}"] = evaluated(ex, draws)
        return RunRecord(
            task=task_name, learner=learner_name, variant=variant, seed=int(seed),
            config=cfgmod.to_dict(dataclasses.replace(cfg, rounds=len(done)))
            | {"task_name": task_name, "learner_name": learner_name},
            t_s=t_log, features=learned.features(t_log), rounds=tuple(done), final=final,
            learner_state=learner.state(),
            segment_names=tuple(SEGMENT_NAMES[i] for i in range(len(SEGMENT_NAMES))),
            w_k0=w_k0, w_p0=w_p0,
            evaluations=evaluations,
        )

    rounds = []
    for i in range(cfg.rounds):
        draws = task.draw(rng)
        reference, stiffness = policy.rollout(t_ctrl), policy.stiffness(t_ctrl)
        nc = execute_task(task, reference, stiffness, draws, None, cfg, hooks=hooks,
                          stage=Stage("nc", i, cfg.rounds), command_seed=(seed, i, 0))
        xi_ref = reference[:: cfg.log_every]
        view = RoundView(i, t_log, xi_ref, nc.pose, nc.stiffness)
        while True:  # the hooks may have the correction executed again before the update
            hooks.before_correction(i)
            corr = execute_task(task, reference, stiffness, draws, teacher.correction(task, view), cfg, hooks=hooks,
                                stage=Stage("corr", i, cfg.rounds), command_seed=(seed, i, 1))
            if hooks.accept_correction(i):
                break
        update = learner.update(t_log, xi_ref, nc.pose, corr.pose, policy)
        policy = policy.updated(update)
        # the round's cost and events are its ξ_nc's: a run file keeps none of its ξ_corr
        rounds.append(RoundRecord(index=i, nc=evaluated(nc, draws),
                                  corr=dataclasses.replace(_kept(task, corr, draws, cost=None), events=()),
                                  update=update, w_k=policy.w_k, w_p=policy.w_p))
        # the record so far is evaluated headless, with a copy of the generator: the rounds to come draw what they
        # would without it
        hooks.after_round(rounds[-1], functools.partial(finish, list(rounds), policy, copy.deepcopy(rng), RunHooks()))
    return finish(rounds, policy, rng, hooks)


def run_file_name(task: str, learner: str, variant: str, seed: int) -> str:
    """The file name of a run, unique per (task, learner, variant, seed)."""
    return f"{task}_{learner}_{variant}_seed{seed:03d}.h5"


def check_output(path: Path, *, force: bool) -> None:
    """Refuse, before any simulation, an output that exists (unless ``force``) or cannot be written (its folder is
    created and a file written and removed there)."""
    if path.exists() and not force:
        raise OutputExistsError(f"{path} exists; pass --force to overwrite it")
    ensure_writable(path.parent)


def run_to_file(task: str, learner: str, *, seed: int, out_dir: Path, variant: str = "default",
                profile: str = "default", rounds: int | None = None, toml_path=None, assignments=(),
                force: bool = False, hooks: RunHooks | None = None) -> tuple[Path, RunRecord]:
    """Resolve the configuration, run Algorithm 1 under ``hooks`` (:func:`run_experiment`) and write the run file;
    return its path and the record.

    With a window in ``hooks`` (:class:`pastil.gui.viewer.Viewer` opens its own at the first execution, so once
    everything else has been checked), a window that a person closes ends the run in one line, nothing written.
    """
    check_seed(seed)  # before anything is simulated
    cfg = resolve_config(task, learner, variant, profile=profile, toml_path=toml_path, assignments=assignments,
                         rounds=rounds)
    if hooks is not None and hooks.shows_window:
        check_gui_engine(cfg.engine, "--gui")
    path = Path(out_dir) / run_file_name(task, learner, variant, seed)
    check_output(path, force=force)
    try:
        record = run_experiment(task, learner, cfg, seed, variant=variant, hooks=hooks)
    except SimulatorError:  # PyBullet's at every call once a person closed the window; else a bug to see
        window = None if hooks is None else hooks.window
        if window is None or not window.was_closed():
            raise
        raise PastilError(f"the window was closed before the run's end; nothing written to {path}") from None
    # a file that cannot be written is kept in a rescue folder, which the error names (pastil._util.writing)
    return write_run(path, record, force=force), record
