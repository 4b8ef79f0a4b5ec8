"""A learning run: Algorithm 1 of the thesis, end to end, producing one :class:`pastil.records.RunRecord`.

Each round: ξ_ref from the DMP rollout; ξ_nc from an execution without correction; ξ_corr from an execution with
the oracle's corrections; the learner's update; the new weights. The round's random draws (the box's mass) are
made once and used for both executions, so their difference is the correction alone (section 3.2, Appendix B).
Every execution rebuilds its world from scratch, so the same configuration and seed give bit-identical data in any
process.
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from pastil import config as cfgmod
from pastil.dataset import write_run
from pastil.episode import ControllerConfig, execute
from pastil.errors import OutputExistsError, PastilError, UnstableSimulationError
from pastil.learning import SEGMENT_NAMES, learner_config, make_learner
from pastil.policy import Policy, PolicyConfig
from pastil.profiles import check_profile, profile_overrides
from pastil.provenance import ensure_writable
from pastil.records import FinalRecord, RoundRecord, RunRecord
from pastil.sim.world import World
from pastil.tasks import TASKS, make_task
from pastil.variants import DEFAULT_ROUNDS, VARIANTS


@dataclass(frozen=True)
class RunConfig:
    """Everything a run depends on besides its seed; stored, resolved, in the run file.

    Attributes
    ----------
    task, learner : dataclass
        The task's and the learner's own configuration (e.g. :class:`pastil.tasks.PushConfig`).
    policy : PolicyConfig
        Features, phase floor, DMP forcing, initial stiffness and the stiffness bounds (the one definition the
        controller, the policy and c_s use), whether stiffness and rotations are learned.
    controller : ControllerConfig
        The impedance law (closed-loop inertia, damping ratio, spring-force cap, rotational and nullspace gains),
        its model refresh and when an execution counts as unstable.
    robot_model : str
        The simulated robot's dynamics (:data:`pastil.sim.robot_model.ROBOT_MODELS`).
    profile : str
        The profile the configuration was resolved under (:data:`pastil.profiles.PROFILES`): a label, stored in the
        file; the settings themselves are the other fields.
    rounds : int
        Correction rounds (10 for Push and Lift, 15 for Reuse by default).
    control_dt_s : float
        Control and physics period (1 kHz, as libfranka).
    log_every : int
        Control steps per logged sample (10: 100 Hz, the rate of every stored trajectory and of learning).
    constant_stiffness_evaluations_n_per_m : tuple of float
        After the last round, also execute the learned trajectory with each of these constant stiffnesses
        (Table 5.4 uses 50 and 1500); empty for none.
    """

    task: Any
    learner: Any
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    robot_model: str = "bundled"
    profile: str = "default"
    rounds: int = 10
    control_dt_s: float = 0.001
    log_every: int = 10
    constant_stiffness_evaluations_n_per_m: tuple[float, ...] = ()

    def __post_init__(self):
        if self.rounds < 1:
            raise ValueError(f"rounds must be >= 1, got {self.rounds}")
        if not 0 < self.control_dt_s <= 0.01:
            raise ValueError(f"control_dt_s must be in (0, 0.01] s, got {self.control_dt_s}")
        if self.log_every < 1:
            raise ValueError(f"log_every must be >= 1, got {self.log_every}")
        check_profile(self.profile)
        from pastil.sim.robot_model import ROBOT_MODELS

        if self.robot_model not in ROBOT_MODELS:
            raise ValueError(f"unknown robot_model {self.robot_model!r}; expected one of: {', '.join(ROBOT_MODELS)}")

    @property
    def stiffness_bounds_n_per_m(self) -> tuple[float, float]:
        """The stiffness bounds of the policy, which the controller checks and c_s normalises by."""
        return self.policy.stiffness_min_n_per_m, self.policy.stiffness_max_n_per_m


def resolve_config(task: str, learner: str, variant: str = "default", *, profile: str = "default", toml_path=None,
                   assignments=(), rounds: int | None = None) -> RunConfig:
    """The run configuration: defaults of the task and learner, then the profile, the variant, the TOML file,
    ``--set``."""
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}; expected one of: {', '.join(TASKS)}")
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; expected one of: {', '.join(VARIANTS)}")
    check_profile(profile)
    base = RunConfig(task=TASKS[task][1](), learner=learner_config(learner), profile=profile,
                     rounds=DEFAULT_ROUNDS.get(task, RunConfig.rounds) if rounds is None else rounds)  # plugin: 10
    base = cfgmod.apply_overrides(base, profile_overrides(profile, task, learner))
    base = cfgmod.apply_overrides(base, VARIANTS[variant])
    cfg = cfgmod.resolve(base, toml_path=toml_path, assignments=assignments)
    if rounds is not None:
        cfg = dataclasses.replace(cfg, rounds=rounds)
    return cfg


@dataclass(frozen=True)
class Execution:
    """One logged execution of a task: pose, stiffness, oracle force, torques, tracked bodies, events."""

    pose: np.ndarray
    stiffness: np.ndarray
    force_n: np.ndarray
    torque_nm: np.ndarray
    bodies: dict[str, np.ndarray]
    events: tuple[tuple[str, float], ...]
    limits: np.ndarray  # (2,): largest |q̇|/rated limit and largest |τ|/rated limit over the execution


def execute_task(task, reference: np.ndarray, stiffness: np.ndarray, draws: dict[str, float], oracle,
                 cfg: RunConfig, *, gui: bool = False, label: str = "") -> Execution:
    """Build the task's scene in a fresh world of ``cfg``'s robot and execute the reference at the control rate
    under ``cfg``'s controller.

    An unstable simulation is re-raised with ``label`` (which round, which execution) in its reason.
    """
    with World(gui=gui, dt_s=cfg.control_dt_s, robot_model=cfg.robot_model) as world:
        scene = task.build(world, draws)
        try:
            record = execute(world, reference, stiffness, q_nominal=np.asarray(task.nominal_orientation_xyzw),
                             force_fn=oracle, on_step=scene.on_step, tracked_bodies=scene.bodies,
                             log_every=cfg.log_every, controller=cfg.controller,
                             stiffness_range_n_per_m=cfg.stiffness_bounds_n_per_m)
        except UnstableSimulationError as exc:
            if not label:
                raise
            raise UnstableSimulationError(f"{label}: {exc.reason}", exc.time_s) from None
    return Execution(record.pose, record.stiffness, record.force_n, record.torque_nm, dict(record.bodies),
                     tuple(scene.events), np.array([record.max_joint_speed_ratio, record.max_torque_ratio]))


def _final(task, t_log, ex: Execution, draws, xi_ref: np.ndarray, k_max: float) -> FinalRecord:
    cost = task.cost(t_log, ex.pose, ex.stiffness, ex.bodies, stiffness_max_n_per_m=k_max)
    extras = _body_extras(task, ex, "") | {"xi_ref": xi_ref}
    return FinalRecord(ex.pose, ex.stiffness, cost, ex.events, draws, extras)


def _body_extras(task, ex: Execution, suffix: str) -> dict[str, np.ndarray]:
    """What a run stores of an execution besides its pose: the moving bodies' positions and the limits."""
    bodies = {f"{name}_xyz{suffix}": xyz for name, xyz in ex.bodies.items() if name not in task.static_bodies}
    return bodies | {f"limits{suffix}": ex.limits}


def check_seed(seed) -> None:
    """Refuse a seed that is not a non-negative integer."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")


def run_experiment(task_name: str, learner_name: str, cfg: RunConfig, seed: int, *, variant: str = "default",
                   progress: Callable[[str, int, int], None] | None = None, gui: bool = False) -> RunRecord:
    """Run Algorithm 1 and return its record (nothing is written here; see :func:`pastil.dataset.write_run`).

    Parameters
    ----------
    progress : callable, optional
        ``progress(stage, round_index, rounds)`` before each execution (stage: 'nc', 'corr', 'final', ...).
    """
    check_seed(seed)
    task = make_task(task_name, cfg.task)
    learner = make_learner(learner_name, cfg.learner)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    n_ctrl = int(round(task.config.duration_s / cfg.control_dt_s))
    t_ctrl = np.arange(n_ctrl) * cfg.control_dt_s
    t_log = t_ctrl[:: cfg.log_every]
    policy = Policy.from_demonstration(*task.demonstration(rate_hz=1.0 / (cfg.log_every * cfg.control_dt_s)),
                                       config=cfg.policy)
    w_k0, w_p0 = policy.w_k.copy(), policy.w_p.copy()
    note = progress or (lambda stage, i, n: None)
    kw = dict(gui=gui)
    k_max = cfg.policy.stiffness_max_n_per_m

    rounds = []
    for i in range(cfg.rounds):
        draws = task.draw(rng)
        reference, stiffness = policy.rollout(t_ctrl), policy.stiffness(t_ctrl)
        note("nc", i, cfg.rounds)
        nc = execute_task(task, reference, stiffness, draws, None, cfg, label=f"round {i}, xi_nc", **kw)
        note("corr", i, cfg.rounds)
        corr = execute_task(task, reference, stiffness, draws, task.oracle(i), cfg, label=f"round {i}, xi_corr",
                            **kw)
        xi_ref = reference[:: cfg.log_every]
        update = learner.update(t_log, xi_ref, nc.pose, corr.pose, policy)
        policy = policy.updated(update)
        rounds.append(RoundRecord(
            index=i, xi_ref=xi_ref, xi_nc=nc.pose, xi_corr=corr.pose, stiffness=nc.stiffness,
            dK=update.dK, dP=update.dP, segment=update.segment, prev_segment=update.prev_segment,
            dw_k=update.dw_k, dw_p=update.dw_p, w_k=policy.w_k, w_p=policy.w_p,
            cost=task.cost(t_log, nc.pose, nc.stiffness, nc.bodies, stiffness_max_n_per_m=k_max), events=nc.events,
            draws=draws,
            oracle_force_n=corr.force_n, extras=_body_extras(task, nc, "_nc") | _body_extras(task, corr, "_corr"),
        ))

    draws = task.draw(rng)
    reference = policy.rollout(t_ctrl)
    note("final", cfg.rounds, cfg.rounds)
    final = _final(task, t_log, execute_task(task, reference, policy.stiffness(t_ctrl), draws, None, cfg,
                                             label="final evaluation", **kw), draws, reference[:: cfg.log_every],
                   k_max)
    evaluations = {}
    for k in cfg.constant_stiffness_evaluations_n_per_m:
        note(f"constant {k:g} N/m", cfg.rounds, cfg.rounds)
        constant = np.full((n_ctrl, 3), float(k))
        ex = execute_task(task, reference, constant, draws, None, cfg, label=f"constant {k:g} N/m evaluation", **kw)
        evaluations[f"constant_{k:g}"] = _final(task, t_log, ex, draws, reference[:: cfg.log_every], k_max)
    return RunRecord(
        task=task_name, learner=learner_name, variant=variant, seed=int(seed),
        config=cfgmod.to_dict(cfg) | {"task_name": task_name, "learner_name": learner_name},
        t_s=t_log, features=policy.features(t_log), rounds=tuple(rounds), final=final,
        learner_state=learner.state(), segment_names=tuple(SEGMENT_NAMES[i] for i in range(len(SEGMENT_NAMES))),
        w_k0=w_k0, w_p0=w_p0,
        evaluations=evaluations,
    )


def run_file_name(task: str, learner: str, variant: str, seed: int) -> str:
    """The file name of a run, unique per (task, learner, variant, seed)."""
    return f"{task}_{learner}_{variant}_seed{seed:03d}.h5"


def check_output(path: Path, *, force: bool) -> None:
    """Refuse, before any simulation, an output that exists (unless ``force``) or cannot be written (its folder is
    created and a file written and removed there)."""
    if path.exists() and not force:
        raise OutputExistsError(f"{path} exists; pass --force to overwrite it")
    ensure_writable(path.parent)


def _rescue(record: RunRecord, path: Path) -> Path | None:
    """Write ``record`` under ``path``'s name in a new folder of the current directory, else of the temporary
    directory; return where, or None if neither can be written."""
    for parent in (Path.cwd(), Path(tempfile.gettempdir())):
        try:
            folder = Path(tempfile.mkdtemp(prefix="pastil-rescued-", dir=parent))
            return write_run(folder / path.name, record)
        except (OSError, PastilError):
            continue
    return None


def run_to_file(task: str, learner: str, *, seed: int, out_dir: Path, variant: str = "default",
                profile: str = "default", rounds: int | None = None, toml_path=None, assignments=(),
                force: bool = False, progress=None, gui: bool = False) -> tuple[Path, RunRecord]:
    """Resolve the configuration, run Algorithm 1 and write the run file; return its path and the record."""
    check_seed(seed)  # before anything is simulated
    cfg = resolve_config(task, learner, variant, profile=profile, toml_path=toml_path, assignments=assignments,
                         rounds=rounds)
    path = Path(out_dir) / run_file_name(task, learner, variant, seed)
    check_output(path, force=force)
    record = run_experiment(task, learner, cfg, seed, variant=variant, progress=progress, gui=gui)
    try:
        return write_run(path, record, force=force), record
    except (OSError, OutputExistsError) as exc:  # e.g. a full disk, or another process wrote the file meanwhile
        rescued = _rescue(record, path)
        kept = f"the run is kept in {rescued}" if rescued else "no other folder could be written, the run is lost"
        raise PastilError(f"cannot write {path} ({getattr(exc, 'strerror', None) or exc}); {kept}") from None
