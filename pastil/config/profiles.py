"""Every departure of ours from the thesis as a named factor, and the two profiles built from them.

A :class:`Factor` is one choice where we and the thesis differ (or one alternative worth measuring): the
configuration overrides that put a run on the thesis's side of it, and those that put it back on ours. The
``default`` profile is ours (every factor on our side: the dataclass defaults); ``--profile thesis`` puts every
departure on the thesis's side, so that each divergence of its results from ours can be attributed, one factor at
a time, to a measured cause (:mod:`pastil.experiments.attribution`). docs/reproduction-notes.md gives the reason for
each of our choices.

Kept free of the simulator so the command line can list profiles without loading PyBullet.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from pastil.errors import ConfigError

__all__ = ["Factor", "FACTORS", "PROFILES", "profile_overrides", "factor_overrides"]


@dataclass(frozen=True)
class Factor:
    """One departure (or alternative) as configuration overrides.

    Attributes
    ----------
    name : str
        Short name used by the attribution (``inertia``, ``forcing``, ...).
    what : str
        One line: our side, then the thesis's.
    thesis : mapping of dotted key to value
        Overrides that take the thesis's side (applied to every run).
    ours : mapping of dotted key to value
        Overrides that take our side (our defaults, written out so a thesis-profile run can be switched back).
    tasks : tuple of str, optional
        The factor applies to these tasks only (None: every task).
    learners : mapping of learner name to overrides, optional
        Learner-specific overrides on the thesis's side (``learner.*`` keys), e.g. the rates tuned under the
        thesis profile; the learners not named keep theirs.
    learners_ours : mapping of learner name to overrides, optional
        Learner-specific overrides on our side.
    departure : bool
        True when the thesis's side differs from ours and belongs to the ``thesis`` profile; False for an
        alternative measured from both profiles (e.g. learning translations only), whose ``thesis`` overrides
        are the alternative and ``ours`` empty.
    by_profile : mapping of profile to (learner to overrides), optional
        For an alternative whose learner overrides depend on the profile it is switched on from (each profile's
        own separately tuned rates).
    profiles : tuple of str
        The profiles it is switched from (the attribution's configurations): both, or the thesis's only for a value
        of a silence swept around the thesis profile.
    silence : bool
        A setting the thesis does not give (friction, rate, pydmps's dt, the loop's timing): the thesis profile's
        verdict on a claim is robust only if it holds at every value swept (:data:`SILENCES`).
    """

    name: str
    what: str
    thesis: Mapping[str, Any]
    ours: Mapping[str, Any]
    tasks: tuple[str, ...] | None = None
    learners: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    learners_ours: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    departure: bool = True
    by_profile: Mapping[str, Mapping[str, Mapping[str, Any]]] = field(default_factory=dict)
    profiles: tuple[str, ...] = ("default", "thesis")
    silence: bool = False

    def overrides(self, side: str, task: str, learner: str, profile: str = "default") -> dict[str, Any]:
        """The overrides of ``side`` (``"thesis"`` or ``"ours"``) for a run of ``task`` with ``learner``; an
        alternative's profile-dependent ones are those of ``profile``."""
        if self.tasks is not None and task not in self.tasks:
            return {}
        if side == "thesis":
            common, per_learner = self.thesis, self.by_profile.get(profile, self.learners)
        elif side == "ours":
            common, per_learner = self.ours, self.learners_ours
        else:
            raise ConfigError(f"unknown side {side!r}; expected 'thesis' or 'ours'")
        return dict(common) | {f"learner.{k}": v for k, v in per_learner.get(learner, {}).items()}


def _our_rates(*names: str) -> dict[str, dict[str, float]]:
    """Our default rates of the rule learners and baselines (their dataclass defaults), written out so that a
    thesis-profile run can be switched back to them."""
    from pastil.learning import learner_config

    keys = {"pastil": ("alpha_n_per_m2", "beta"), "ha-pastil": ("alpha_n_per_m2", "beta"),
            "position-only": ("beta",), "mean-var": ("stiffness_variance_n_m",)}
    return {n: {k: getattr(learner_config(n), k) for k in keys[n]} for n in names}


#: A raw increment sums over its samples: the 520 learning times (100 Hz over the tasks' 5.2 s) of the
#: pydmps-hybrid formulation the thesis profile's rates were tuned with, against the int(1 / 0.01) = 100 of
#: pydmps 0.2's grid at its default dt. Rates of raw increments (α, β) are mapped by this ratio, so that a mapped
#: rate gives the increment the tuned one gave, to the quadrature error of the coarser grid.
LEARNING_SAMPLES = 520
#: The mapping's ratio, the learning times over pydmps 0.2's samples at dt = 0.01.
RAW_SAMPLES_RATIO = LEARNING_SAMPLES / 100


def mapped_rates(rates: Mapping[str, Mapping[str, float]], ratio: float) -> dict[str, dict[str, float]]:
    """``rates`` with every α and β (the rates of raw increments) multiplied by ``ratio``; other settings kept."""
    return {n: {k: v * ratio if k in ("alpha_n_per_m2", "beta") else v for k, v in r.items()}
            for n, r in rates.items()}


#: The learners' rates tuned under the thesis profile, on pydmps 0.2's raw increments (`pastil tune --profile thesis
#: --workers 2 --out docs/tuning/thesis`, best.csv: PASTIL and HA-PASTIL share theirs; the α edge probed past in
#: tuning_beyond_edge.csv). They belong to pydmps's raw increments, so they travel with the forcing.
THESIS_RATES: dict[str, dict[str, float]] = {
    "pastil": {"alpha_n_per_m2": 130.0, "beta": 390.0},
    "ha-pastil": {"alpha_n_per_m2": 130.0, "beta": 390.0},
    "position-only": {"beta": 780.0},
    "mean-var": {"stiffness_variance_n_m": 0.01},
}

#: Each rule learner's separately tuned best where it differs from the shared one, per profile (``best.csv``,
#: ``selection = separate``; docs/tuning/default and docs/tuning/thesis).
SEPARATE_RATES: dict[str, dict[str, dict[str, float]]] = {
    "default": {"pastil": {"alpha_n_per_m2": 500.0, "beta": 2.0}, "ha-pastil": {"alpha_n_per_m2": 2000.0, "beta": 2.0}},
    "thesis": {"ha-pastil": {"alpha_n_per_m2": 520.0, "beta": 1170.0}},
}

#: pydmps's grid at the demonstration's own spacing: int(1 / (1 / 520)) samples (T = 521 at 100 Hz over 5.2 s).
OWN_GRID_SAMPLES = int(1.0 / (1.0 / LEARNING_SAMPLES))


def _around_thesis(name: str, what: str, overrides: Mapping[str, Any],
                   learners: Mapping[str, Mapping[str, Any]] | None = None) -> Factor:
    """Another value of a silence, switched on from the thesis profile only."""
    return Factor(name, what, thesis=overrides, ours={}, departure=False, learners=learners or {},
                  profiles=("thesis",), silence=True)


#: Every factor, in the order of the issue that asked for them. The thesis's values are read from its text: eq. 2.2
#: with K_M = I and no F/T sensor (2.1.3), no force cap (none is described), pydmps (4.4.5, Appendix A), the
#: slightly rising Lift Z (4.4.5), panda_simulator's franka_panda_description with the identified dynamics of Gaz et
#: al. 2019 and its joint damping and friction (Appendix F.2.1); where the thesis is silent, Gazebo's default
#: (the contact friction of a body without a ``<surface>`` element, ODE's mu = 1).
FACTORS: dict[str, Factor] = {f.name: f for f in (
    Factor("inertia", "closed-loop inertia: the robot's own Λ (K in N/m) | the unit inertia of eq. 2.2 (K_M = I)",
           thesis={"controller.inertia": "unit"}, ours={"controller.inertia": "robot"}),
    Factor("spring-cap", "spring force capped at 100 N | no cap",
           thesis={"controller.max_spring_force_n": None}, ours={"controller.max_spring_force_n": 100.0}),
    Factor("forcing", "DMP forcing and the rates tuned for it: attractor shift, averaged increments | pydmps 0.2, "
           "raw increments", thesis={"policy.forcing": "pydmps-0.2"}, ours={"policy.forcing": "shift"},
           learners=THESIS_RATES, learners_ours=_our_rates("pastil", "ha-pastil", "position-only", "mean-var")),
    Factor("robot-model", "robot dynamics: the bundled URDF | identified (Gaz et al. 2019), joint damping, friction",
           thesis={"robot_model": "identified-damped"}, ours={"robot_model": "bundled"}),
    Factor("lift-z-rise", "Lift demonstration: constant Z | Z rising 5 mm (4.4.5, for pydmps)",
           thesis={"task.demo_z_rise_m": 0.005}, ours={"task.demo_z_rise_m": 0.0}, tasks=("lift",)),
    Factor("translations-only", "positions learned on all six DOFs (both) | on x, y, z only",
           thesis={"policy.learn_rotations": False}, ours={}, departure=False),
    Factor("friction", "contact friction of the task bodies and tables: PyBullet's default 0.5 | Gazebo/ODE's "
           "default 1.0 (the thesis names none)", thesis={"contact_friction": 1.0}, ours={"contact_friction": 0.5},
           silence=True),
    Factor("separate-rates", "PASTIL and HA-PASTIL share one tuned (alpha, beta) (both) | each its own best",
           thesis={}, ours={}, departure=False, by_profile=SEPARATE_RATES),
    # the thesis ran Gazebo with ODE, neither engine: the second engine is measured from both profiles, so that a
    # verdict that hangs on Bullet's contacts is seen to (issue 25)
    Factor("engine", "physics engine: PyBullet, the reference of every table (both) | MuJoCo (the thesis ran "
           "Gazebo with ODE)", thesis={"engine": "mujoco"}, ours={}, departure=False),
    # the silences' other values, swept around the thesis profile (its own values: 1 ms, pydmps's dt 0.01, the
    # ideal loop); the rate keeps learning at 100 Hz, and pydmps's dt carries the rates mapped to its grid
    _around_thesis("rate-0.5ms", "control and physics rate 2 kHz (the thesis names none)",
                   {"control_dt_s": 0.0005, "log_every": 20}),
    _around_thesis("rate-2ms", "control and physics rate 500 Hz (the thesis names none)",
                   {"control_dt_s": 0.002, "log_every": 5}),
    _around_thesis("pydmps-dt-own", "pydmps's dt the demonstration's own spacing, 1/(T - 1), instead of its "
                   "default 0.01 (the thesis names none), with the rates mapped to that grid",
                   {"policy.pydmps_dt": None}, learners=mapped_rates(THESIS_RATES, 100 / OWN_GRID_SAMPLES)),
    # the thesis's torques went from a Python ROS node to Gazebo over a topic (F.2); no delay could be calibrated on
    # its spreads (docs/results.md: the calibration cell's outcome is pinned), so a delay of a few milliseconds, as
    # a loaded machine gives a topic, is swept at the 1 ms period and at a 5 ms one
    _around_thesis("loop-d5ms", "control loop: every torque delivered after a random delay of up to 5 ms (the "
                   "thesis names none)", {"controller.max_command_delay_s": 0.005}),
    _around_thesis("loop-p5ms-d5ms", "control loop: a torque every 5 ms, each delivered after a random delay of up to "
                   "5 ms (the thesis names none)",
                   {"controller.command_period_steps": 5, "controller.max_command_delay_s": 0.005}),
)}

#: The factors that are values of a silence of the thesis (:attr:`Factor.silence`).
SILENCES: tuple[str, ...] = tuple(n for n, f in FACTORS.items() if f.silence)

#: Profile name -> one line for ``--help``.
PROFILES: dict[str, str] = {
    "default": "ours: K a physical N/m, corrected DMPs, the bundled robot, a 100 N spring cap",
    "thesis": "the thesis's side of every departure (" + ", ".join(n for n, f in FACTORS.items() if f.departure) + ")",
}


def check_profile(profile: str) -> None:
    """Refuse an unknown profile in one line."""
    if profile not in PROFILES:
        raise ConfigError(f"unknown profile {profile!r}; expected one of: {', '.join(PROFILES)}")


def profile_overrides(profile: str, task: str, learner: str) -> dict[str, Any]:
    """The overrides that make a run of ``task`` with ``learner`` follow ``profile``."""
    check_profile(profile)
    if profile == "default":
        return {}
    out: dict[str, Any] = {}
    for factor in FACTORS.values():
        if factor.departure:
            out |= factor.overrides("thesis", task, learner)
    return out


def factor_overrides(profile: str, factor: str, task: str, learner: str) -> dict[str, Any]:
    """The overrides that switch ``factor`` away from ``profile``'s side: to the thesis's from ``default``, back
    to ours from ``thesis``; an alternative (not a departure) is switched on from either."""
    check_profile(profile)
    if factor not in FACTORS:
        raise ConfigError(f"unknown factor {factor!r}; expected one of: {', '.join(FACTORS)}")
    f = FACTORS[factor]
    side = "thesis" if profile == "default" or not f.departure else "ours"
    return f.overrides(side, task, learner, profile)
