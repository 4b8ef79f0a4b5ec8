"""A learning run: Algorithm 1 of the thesis, end to end, producing one :class:`pastil.records.RunRecord`.

Each round: ξ_ref from the DMP rollout; ξ_nc from an execution without correction; ξ_corr from an execution with
the teacher's corrections (the task's oracle unless another teacher is set: :mod:`pastil.teachers`); the learner's
update; the new weights. The round's random draws (the box's mass) are made once and used for both executions, so
their difference is the correction alone (section 3.2, Appendix B).
Every execution rebuilds its world from scratch, so the same configuration and seed give bit-identical data in any
process, and watched in the GUI or not (:mod:`pastil.gui.viewer`: one window for the whole run, each execution rebuilt
in it).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
from pathlib import Path
from typing import Callable

import numpy as np

from pastil import config as cfgmod
from pastil.config.run_config import RunConfig, check_log_rate, resolve_config
from pastil.dataset import write_run
from pastil.episode import EpisodeRecord, execute
from pastil.errors import ConfigError, OutputExistsError, PastilError, UnstableSimulationError
from pastil.gui.viewer import Viewer, check_speed
from pastil.io.provenance import ensure_writable
from pastil.learning import SEGMENT_NAMES, make_learner
from pastil.policy import Policy
from pastil.records import FinalRecord, RoundRecord, RunRecord
from pastil.sim.world import SimulatorError, World
from pastil.tasks import make_task
from pastil.teachers import RoundView, make_teacher


def execute_task(task, reference: np.ndarray, stiffness: np.ndarray, draws: dict[str, float], oracle,
                 cfg: RunConfig, *, viewer: Viewer | None = None, label: str = "",
                 command_seed: tuple[int, ...] = (0,)) -> EpisodeRecord:
    """Build the task's scene in a fresh world of ``cfg``'s robot and execute the reference at the control rate
    under ``cfg``'s controller; with a ``viewer``, in its window, which shows it labelled ``label``. The record
    holds the scene's events. ``command_seed`` seeds the command delays of a delayed command link (the run's seed,
    round and execution, so that each execution draws its own and a run is bit-identical given its seed).

    An unstable simulation is re-raised with ``label`` (which round, which execution) in its reason.
    """
    window = None if viewer is None else viewer.window
    with World(dt_s=cfg.control_dt_s, robot_model=cfg.robot_model, window=window,
               box_friction=cfg.contact_friction) as world:
        scene = task.build(world, draws)
        if viewer is not None:
            scene.watchers.append(viewer.watch(world, task.name, label, reference, stiffness,
                                               cfg.stiffness_bounds_n_per_m))
        try:
            record = execute(world, reference, stiffness, q_nominal=np.asarray(task.nominal_orientation_xyzw),
                             force_fn=oracle, on_step=scene.on_step, tracked_bodies=scene.bodies,
                             log_every=cfg.log_every, controller=cfg.controller,
                             stiffness_range_n_per_m=cfg.stiffness_bounds_n_per_m,
                             command_rng=np.random.default_rng(np.random.SeedSequence(command_seed)))
        except UnstableSimulationError as exc:
            if not label:
                raise
            raise UnstableSimulationError(f"{label}: {exc.reason}", exc.time_s) from None
    return dataclasses.replace(record, events=tuple(scene.events))


def _final(task, t_log, ex: EpisodeRecord, draws, xi_ref: np.ndarray, k_max: float) -> FinalRecord:
    cost = task.cost(t_log, ex.pose, ex.stiffness, ex.bodies, stiffness_max_n_per_m=k_max)
    extras = _body_extras(task, ex, "") | {"xi_ref": xi_ref}
    return FinalRecord(ex.pose, ex.stiffness, cost, ex.events, draws, extras, q=ex.q)


def _body_extras(task, ex: EpisodeRecord, suffix: str) -> dict[str, np.ndarray]:
    """What a run stores of an execution besides its pose: the moving bodies' positions and the limits."""
    bodies = {f"{name}_xyz{suffix}": xyz for name, xyz in ex.bodies.items() if name not in task.static_bodies}
    return bodies | {f"limits{suffix}": ex.limits}


def check_seed(seed) -> None:
    """Refuse a seed that is not a non-negative integer."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")


def run_experiment(task_name: str, learner_name: str, cfg: RunConfig, seed: int, *, variant: str = "default",
                   progress: Callable[[str, int, int], None] | None = None,
                   viewer: Viewer | None = None, start: RunRecord | None = None, session=None) -> RunRecord:
    """Run Algorithm 1 and return its record (nothing is written here; see :func:`pastil.dataset.write_run`).

    Parameters
    ----------
    progress : callable, optional
        ``progress(stage, round_index, rounds)`` before each execution (stage: 'nc', 'corr', 'final', ...).
    viewer : pastil.gui.viewer.Viewer, optional
        Show every execution in its window (the data are the same without it).
    start : RunRecord, optional
        Continue from this run's policy: the weights after its last round and its learner's state (the learner's
        ``load_state``); the demonstration still gives the DMPs' start and goal. ``w_k0`` and ``w_p0`` are then
        the weights continued from.
    session : pastil.gui.teach.TeachingSession, optional
        A person teaching (``pastil teach``): ``session.teacher`` corrects instead of ``cfg.teacher``;
        ``session.before_correction(i)`` is called before each ξ_corr and ``session.accept(i)`` after it (False:
        the same ξ_corr again, before the update); either may end the run by raising. After each accepted round,
        ``session.checkpoint(make_record)`` can make the record of the rounds so far: their final evaluation,
        executed headless, with the draws that a run of that many rounds makes.
    """
    check_seed(seed)
    task = make_task(task_name, cfg.task)
    learner = make_learner(learner_name, cfg.learner)
    teacher = make_teacher(cfg.teacher) if session is None else session.teacher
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
    note = progress or (lambda stage, i, n: None)
    k_max = cfg.policy.stiffness_max_n_per_m

    def finish(done: list[RoundRecord], learned: Policy, draw_from: np.random.Generator,
               shown_in: Viewer | None) -> RunRecord:
        """The record of the rounds ``done``, ``learned`` evaluated after them under the next draws of
        ``draw_from``, in ``shown_in``'s window if any."""
        draws = task.draw(draw_from)
        reference = learned.rollout(t_ctrl)
        note("final", len(done), cfg.rounds)
        final = _final(task, t_log, execute_task(task, reference, learned.stiffness(t_ctrl), draws, None, cfg,
                                                 label="final evaluation", viewer=shown_in,
                                                 command_seed=(seed, len(done), 2)), draws,
                       reference[:: cfg.log_every], k_max)
        evaluations = {}
        for j, k in enumerate(cfg.constant_stiffness_evaluations_n_per_m):
            note(f"constant {k:g} N/m", len(done), cfg.rounds)
            constant = np.full((n_ctrl, 3), float(k))
            ex = execute_task(task, reference, constant, draws, None, cfg, label=f"constant {k:g} N/m evaluation",
                              viewer=shown_in, command_seed=(seed, len(done), 3 + j))
            evaluations[f"constant_{k:g}"] = _final(task, t_log, ex, draws, reference[:: cfg.log_every], k_max)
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
        note("nc", i, cfg.rounds)
        nc = execute_task(task, reference, stiffness, draws, None, cfg, label=f"round {i}, xi_nc", viewer=viewer,
                          command_seed=(seed, i, 0))
        xi_ref = reference[:: cfg.log_every]
        view = RoundView(i, t_log, xi_ref, nc.pose, nc.stiffness)
        while True:  # a person may execute the correction again before the update
            if session is not None:
                session.before_correction(i)
            note("corr", i, cfg.rounds)
            corr = execute_task(task, reference, stiffness, draws, teacher.correction(task, view), cfg,
                                label=f"round {i}, xi_corr", viewer=viewer, command_seed=(seed, i, 1))
            if session is None or session.accept(i):
                break
        update = learner.update(t_log, xi_ref, nc.pose, corr.pose, policy)
        policy = policy.updated(update)
        rounds.append(RoundRecord(
            index=i, xi_ref=xi_ref, xi_nc=nc.pose, xi_corr=corr.pose, stiffness=nc.stiffness,
            dK=update.dK, dP=update.dP, segment=update.segment, prev_segment=update.prev_segment,
            dw_k=update.dw_k, dw_p=update.dw_p, w_k=policy.w_k, w_p=policy.w_p,
            cost=task.cost(t_log, nc.pose, nc.stiffness, nc.bodies, stiffness_max_n_per_m=k_max), events=nc.events,
            draws=draws,
            oracle_force_n=corr.force_n, extras=_body_extras(task, nc, "_nc") | _body_extras(task, corr, "_corr"),
            q_nc=nc.q, q_corr=corr.q,
        ))
        if session is not None:  # a copy of the generator: the rounds to come draw what they would without it
            session.checkpoint(functools.partial(finish, rounds, policy, copy.deepcopy(rng), None))
    return finish(rounds, policy, rng, viewer)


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
                force: bool = False, progress=None, gui: bool = False, speed: float = 1.0) -> tuple[Path, RunRecord]:
    """Resolve the configuration, run Algorithm 1 and write the run file; return its path and the record.

    With ``gui``, the run is watched in one window (:class:`pastil.gui.viewer.Viewer`) at ``speed`` simulated seconds
    per wall-clock second (0 or ``inf``: as fast as it goes), opened once everything else has been checked.
    """
    check_seed(seed)  # before anything is simulated
    check_speed(speed)
    cfg = resolve_config(task, learner, variant, profile=profile, toml_path=toml_path, assignments=assignments,
                         rounds=rounds)
    path = Path(out_dir) / run_file_name(task, learner, variant, seed)
    check_output(path, force=force)
    with Viewer(speed) if gui else contextlib.nullcontext() as viewer:
        try:
            record = run_experiment(task, learner, cfg, seed, variant=variant, progress=progress, viewer=viewer)
        except SimulatorError:  # PyBullet's at every call once a person closed the window; else a bug to see
            if viewer is None or not viewer.window.was_closed():
                raise
            raise PastilError(f"the window was closed before the run's end; nothing written to {path}") from None
    # a file that cannot be written is kept in a rescue folder, which the error names (pastil._util.writing)
    return write_run(path, record, force=force), record
