"""The configuration of a run and of its controller, resolved from the defaults, a profile, a variant, a TOML file
and ``--set``, without the simulator: the analysis resolves a file's defaults to say which settings it changed
(:func:`pastil.dataset.read_configuration`), with PyBullet not even installed.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from typing import Any

from pastil import config as cfgmod
from pastil.config.profiles import check_profile, profile_overrides
from pastil.config.variants import DEFAULT_ROUNDS, VARIANTS
from pastil.errors import ConfigError
from pastil.learning import learner_config
from pastil.policy import PolicyConfig
from pastil.sim.engines import DEFAULT_ENGINE, check_engine
from pastil.sim.impedance import ControllerConfig
from pastil.tasks import TASKS
from pastil.teachers import HUMAN, TEACHERS

__all__ = ["RunConfig", "resolve_config"]


def check_rounds(rounds: int | None) -> None:
    """Refuse a number of correction rounds that is not an integer >= 1 (None: the task's default)."""
    if rounds is not None and (isinstance(rounds, bool) or int(rounds) != rounds or rounds < 1):
        raise ConfigError(f"rounds must be an integer >= 1, got {rounds!r}")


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
    engine : str
        The physics engine every execution runs in (:data:`pastil.sim.engines.ENGINES`): ``pybullet``, the
        reference of every table, or ``mujoco``, a second engine (the ``mujoco`` extra). The file records its
        version with the other libraries'.
    teacher : str
        Who corrects each round's second execution (:data:`pastil.teachers.TEACHERS`): the task's ``oracle`` by
        default.
    profile : str
        The profile the configuration was resolved under (:data:`pastil.config.profiles.PROFILES`): a label,
        stored in the file; the settings themselves are the other fields.
    rounds : int
        Correction rounds (10 for Push and Lift, 15 for Reuse by default).
    control_dt_s : float
        Control and physics period (1 kHz, as libfranka).
    contact_friction : float
        Lateral friction coefficient of every task body and table (PyBullet's default 0.5; Bullet multiplies the
        two bodies' coefficients at a contact). The thesis names none; Gazebo's ODE gives a body without a
        ``<surface>`` element mu = 1.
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
    engine: str = DEFAULT_ENGINE
    teacher: str = "oracle"
    profile: str = "default"
    rounds: int = 10
    control_dt_s: float = 0.001
    contact_friction: float = 0.5
    log_every: int = 10
    constant_stiffness_evaluations_n_per_m: tuple[float, ...] = ()

    def __post_init__(self):
        check_rounds(self.rounds)
        if not 0 < self.control_dt_s <= 0.01:
            raise ConfigError(f"control_dt_s must be in (0, 0.01] s, got {self.control_dt_s}")
        if self.log_every < 1:
            raise ConfigError(f"log_every must be >= 1, got {self.log_every}")
        if not 0.0 <= self.contact_friction <= 10.0:
            raise ConfigError(f"contact_friction must be in [0, 10], got {self.contact_friction!r}")
        check_profile(self.profile)
        check_engine(self.engine)
        from pastil.sim.robot_model import ROBOT_MODELS

        if self.robot_model not in ROBOT_MODELS:
            raise ConfigError(f"unknown robot_model {self.robot_model!r}; expected one of: {', '.join(ROBOT_MODELS)}")
        if self.teacher == HUMAN:
            raise ConfigError(f"teacher {HUMAN!r} is a person at the window: `pastil teach` asks one; a run, sweep "
                             f"or tune has nobody to ask (teachers: {', '.join(TEACHERS)})")
        if self.teacher not in TEACHERS:
            raise ConfigError(f"unknown teacher {self.teacher!r}; expected one of: {', '.join(TEACHERS)}")

    @property
    def stiffness_bounds_n_per_m(self) -> tuple[float, float]:
        """The stiffness bounds of the policy, which the controller checks and c_s normalises by."""
        return self.policy.stiffness_min_n_per_m, self.policy.stiffness_max_n_per_m


#: The rate of every stored trajectory and of learning (every 10th step of the 1 kHz loop): the rates of the
#: learners, their tuning and the DMP fit of the demonstration all assume it.
LEARNING_RATE_HZ = 100.0


class LogRateWarning(UserWarning):
    """A run logs and learns at another rate than :data:`LEARNING_RATE_HZ`."""


def check_log_rate(cfg: RunConfig) -> float:
    """The rate ``cfg`` logs and learns at, Hz; warn when it is not :data:`LEARNING_RATE_HZ`.

    ``control_dt_s`` and ``log_every`` set it together, so a changed control rate alone changes what a learner's
    rates mean (its updates sum over the logged samples): warned, not refused, since studying that is legitimate.
    """
    rate_hz = 1.0 / (cfg.log_every * cfg.control_dt_s)
    if not math.isclose(rate_hz, LEARNING_RATE_HZ, rel_tol=1e-9):
        keep = 1.0 / (LEARNING_RATE_HZ * cfg.control_dt_s)
        fits = round(keep) >= 1 and math.isclose(keep, round(keep), rel_tol=1e-9)
        advice = f"; log_every={round(keep)} keeps {LEARNING_RATE_HZ:g} Hz" if fits else ""
        warnings.warn(f"logging and learning at {rate_hz:g} Hz (control_dt_s {cfg.control_dt_s:g} s, log_every "
                      f"{cfg.log_every}), not the {LEARNING_RATE_HZ:g} Hz the learners' rates and their tuning "
                      f"assume{advice}", LogRateWarning, stacklevel=2)
    return rate_hz


def resolve_config(task: str, learner: str, variant: str = "default", *, profile: str = "default", toml_path=None,
                   assignments=(), rounds: int | None = None) -> RunConfig:
    """The run configuration: defaults of the task and learner, then the profile, the variant, the TOML file,
    ``--set``."""
    if task not in TASKS:
        raise ConfigError(f"unknown task {task!r}; expected one of: {', '.join(TASKS)}")
    if variant not in VARIANTS:
        raise ConfigError(f"unknown variant {variant!r}; expected one of: {', '.join(VARIANTS)}")
    check_profile(profile)
    base = RunConfig(task=TASKS[task][1](), learner=learner_config(learner), profile=profile,
                     rounds=DEFAULT_ROUNDS.get(task, RunConfig.rounds) if rounds is None else rounds)  # plugin: 10
    base = cfgmod.apply_overrides(base, profile_overrides(profile, task, learner))
    base = cfgmod.apply_overrides(base, VARIANTS[variant])
    cfg = cfgmod.resolve(base, toml_path=toml_path, assignments=assignments)
    if rounds is not None:
        cfg = dataclasses.replace(cfg, rounds=rounds)
    return cfg
