"""Conformance checkers of learners and tasks, as Gymnasium ships its environment checker: the package's own
learners and tasks are tested with them, and so can be a user's own, before a long run or sweep.

:func:`check_learner` gives a learner synthetic rounds of the right shapes (no simulator); :func:`check_task`
simulates one short round of a task, without and with its oracle, twice. Both raise a :class:`CheckError` that lists
every failed check, one line each, rather than stopping at the first: a user fixing a learner sees all that is wrong
at once. It is a :class:`pastil.errors.PastilError` and not an ``AssertionError`` because the checks are part of the
library, not of a test: they must hold under ``python -O`` (which removes ``assert``), and a caller can catch
exactly this failure. A check that cannot go on (an update that raises, an episode that diverges) ends the list.
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from pastil.errors import PastilError
from pastil.learning import SEGMENT_NAMES, Learner, Update, learner_config, make_learner
from pastil.policy import Policy, PolicyConfig, circle_arc
from pastil.sim.engines import DEFAULT_ENGINE
from pastil.tasks import Task, make_task

#: The fields of an update, each an array.
UPDATE_FIELDS = tuple(f.name for f in dataclasses.fields(Update))
#: The synthetic rounds of :func:`check_learner`: a 2 cm tracking error under load, corrected back by 1.2 cm in X.
TRACKING_ERROR_M = 0.02
CORRECTION_M = 0.012
#: Smallest largest oracle force (N) and pose change (m) of a round that counts as a correction.
MIN_CORRECTION_FORCE_N = 1.0
MIN_CORRECTION_M = 1e-3
#: Slack of the force and torque limits, for the rounding of the saturation itself.
LIMIT_SLACK = 1e-9


class CheckError(PastilError):
    """A learner or task fails conformance checks.

    Attributes
    ----------
    subject : str
        What was checked (``"learner 'pastil'"``).
    failures : tuple of str
        One line per failed check.
    """

    def __init__(self, subject: str, failures: Sequence[str]):
        self.subject = subject
        self.failures = tuple(failures)
        super().__init__(f"{subject} fails {len(self.failures)} check(s):\n"
                         + "\n".join(f"- {line}" for line in self.failures))


class _Report:
    """The failures found so far, raised together."""

    def __init__(self, subject: str):
        self.subject = subject
        self.failures: list[str] = []

    def expect(self, ok: bool, line: str) -> bool:
        if not ok:
            self.failures.append(line)
        return bool(ok)

    def stop(self, line: str, exc: BaseException | None = None) -> CheckError:
        """The error to raise when a check cannot go on, with what was found before."""
        detail = f": {type(exc).__name__}: {' '.join(str(exc).split())}" if exc is not None else ""
        return CheckError(self.subject, [*self.failures, line + detail])

    def done(self) -> None:
        if self.failures:
            raise CheckError(self.subject, self.failures)


def _same_bits(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _finite(a) -> bool:
    return bool(np.all(np.isfinite(np.asarray(a, dtype=float))))


def _subject(kind: str, thing: Any) -> str:
    """``learner 'pastil'`` for a name, else the name of the class, function or task given."""
    if isinstance(thing, str):
        return f"{kind} {thing!r}"
    return f"{kind} {getattr(thing, '__name__', None) or getattr(thing, 'name', None) or type(thing).__name__}"


def synthetic_rounds() -> tuple[np.ndarray, Policy, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """What :func:`check_learner` feeds a learner: sample times (T,), a policy, and two rounds' (xi_ref, xi_nc,
    xi_corr) of shape (T, 6).

    The policy is fitted to the default arc (:func:`pastil.policy.circle_arc`, 100 Hz); ``xi_nc`` lags its rollout
    by 2 cm in X, Y and Z; ``xi_corr`` moves ``xi_nc`` 1.2 cm back in X, everywhere in the first round and in the
    first half only in the second (so a learner's history sees a correction end).
    """
    t, demo = circle_arc()
    policy = Policy.from_demonstration(t, demo, config=PolicyConfig())
    ref = policy.rollout(t)
    nc = ref.copy()
    nc[:, :3] -= TRACKING_ERROR_M
    corr = nc.copy()
    corr[:, 0] += CORRECTION_M
    half = corr.copy()
    half[t.size // 2:, 0] = nc[t.size // 2:, 0]
    return t, policy, [(ref, nc, corr), (ref, nc, half)]


def check_learner(learner: str | Callable[[], Learner]) -> None:
    """Check a learner on synthetic rounds (:func:`synthetic_rounds`), without the simulator.

    Parameters
    ----------
    learner : str or callable
        A registered name (:data:`pastil.learning.LEARNERS`, plugins included), or a callable without arguments
        returning a fresh learner: its class when the configuration has defaults, or e.g.
        ``lambda: MyLearner(MyConfig(alpha=2.0))``.

    Raises
    ------
    CheckError
        Listing what fails, of: every update is an :class:`pastil.learning.Update` whose ``dK``, ``dP``,
        ``segment`` and ``prev_segment`` have shape (T, 6), the segments int8 codes of
        :data:`pastil.learning.SEGMENT_NAMES`, and ``dw_k``, ``dw_p`` the shapes of the policy's ``w_k``, ``w_p``;
        the arrays are finite; ``state()`` is a dict of arrays; a second fresh learner given the same rounds returns
        bit-identical updates and state; the rounds' arrays and the policy's weights are left unchanged; a round
        with a NaN, or of a length other than ``t_s``'s, is refused with a ValueError; and, for a learner with
        ``load_state``, a fresh learner loaded with the state after the first round continues with bit-identical
        updates.
    """
    if isinstance(learner, str):
        learner_config(learner)  # an unknown name or a broken plugin fails as such, not as a finding of the check
    make = (lambda: make_learner(learner)) if isinstance(learner, str) else learner
    report = _Report(_subject("learner", learner))
    t, policy, rounds = synthetic_rounds()
    before = [a.copy() for a in (t, policy.w_k, policy.w_p, *(a for r in rounds for a in r))]

    runs = []
    for _ in range(2):
        try:
            fresh = make()
            updates = [fresh.update(t, *r, policy) for r in rounds]
            state = fresh.state()
        except Exception as exc:  # whatever a user's learner raises is a finding, not a crash of the checker
            raise report.stop("update or state() on valid rounds raised", exc) from exc
        runs.append((updates, state))
    (updates, state), (again, state_again) = runs

    for i, u in enumerate(updates):
        if not report.expect(isinstance(u, Update), f"round {i}: update returned a {type(u).__name__}, not an Update"):
            continue
        shapes = {"dK": (t.size, 6), "dP": (t.size, 6), "segment": (t.size, 6), "prev_segment": (t.size, 6),
                  "dw_k": policy.w_k.shape, "dw_p": policy.w_p.shape}
        for field, shape in shapes.items():
            got = np.shape(getattr(u, field))
            report.expect(got == shape, f"round {i}: {field} has shape {got}, expected {shape}")
        for field in ("segment", "prev_segment"):
            codes = np.asarray(getattr(u, field))
            report.expect(codes.dtype == np.int8, f"round {i}: {field} is {codes.dtype}, expected int8")
            unknown = sorted(set(np.unique(codes).tolist()) - set(SEGMENT_NAMES))
            report.expect(not unknown, f"round {i}: {field} holds codes {unknown} outside SEGMENT_NAMES")
        for field in ("dK", "dP", "dw_k", "dw_p"):
            report.expect(_finite(getattr(u, field)), f"round {i}: {field} is not finite")
        if isinstance(again[i], Update):
            differ = [f for f in UPDATE_FIELDS if not _same_bits(getattr(u, f), getattr(again[i], f))]
            report.expect(not differ, f"round {i}: a second fresh learner's update differs in {', '.join(differ)}")

    if report.expect(isinstance(state, dict) and all(isinstance(k, str) and isinstance(v, np.ndarray)
                                                     for k, v in state.items()),
                     "state() is not a dict of str to numpy arrays"):
        differ = sorted(set(state) ^ set(state_again)
                        | {k for k in set(state) & set(state_again) if not _same_bits(state[k], state_again[k])})
        report.expect(not differ, f"state() of a second fresh learner differs in {differ}")
    if hasattr(runs_learner := make(), "load_state"):
        try:
            runs_learner.update(t, *rounds[0], policy)
            resumed = make()
            resumed.load_state(runs_learner.state())
            later = [resumed.update(t, *r, policy) for r in rounds[1:]]
        except Exception as exc:  # a user's learner may raise anything: a finding
            raise report.stop("load_state() with the state after the first round, then update, raised", exc) from exc
        for i, (u, v) in enumerate(zip(updates[1:], later), start=1):
            differ = [f for f in UPDATE_FIELDS if not _same_bits(getattr(u, f), getattr(v, f))]
            report.expect(not differ, f"round {i}: a learner loaded with the state after round 0 differs in "
                                      f"{', '.join(differ)}")
    after = (t, policy.w_k, policy.w_p, *(a for r in rounds for a in r))
    report.expect(all(_same_bits(a, b) for a, b in zip(before, after)),
                  "update changed its arguments (t_s, a round's arrays or the policy's weights)")

    ref, nc, corr = rounds[0]
    bad = nc.copy()
    bad[3, 2] = np.nan
    for what, args in (("a NaN in xi_nc", (t, ref, bad, corr)), ("xi_nc one sample short", (t, ref, nc[:-1], corr))):
        try:
            make().update(*args, policy)
            report.expect(False, f"a round with {what} was accepted; expected a ValueError")
        except ValueError:
            pass
        except Exception as exc:  # the wrong exception is a finding too
            report.expect(False, f"a round with {what} raised {type(exc).__name__}, expected a ValueError")
    report.done()


@dataclass(frozen=True)
class TaskEpisodes:
    """The round :func:`check_task` simulated (the first of its two runs), for checks of a caller's own.

    Attributes
    ----------
    task : Task
        The task, configured as checked (shortened).
    draws : dict of str to float
        The round's random draws.
    nc, corr : pastil.records.ExecutionRecord
        The executions without and with the oracle's correction of round 0.
    """

    task: Task
    draws: dict[str, float]
    nc: Any
    corr: Any


def _protocol_members() -> tuple[list[str], list[str]]:
    """The attributes and the methods the :class:`pastil.tasks.Task` protocol declares (read from it, so that the
    check follows the protocol)."""
    methods = [n for n, v in vars(Task).items() if inspect.isfunction(v) and not n.startswith("_")]
    return list(getattr(Task, "__annotations__", {})), methods


def _check_static(task, report: _Report, seed: int) -> None:
    """What a task must declare and do before it is simulated."""
    attributes, methods = _protocol_members()
    missing = [a for a in attributes if not hasattr(task, a)]
    missing += [m for m in methods if not callable(getattr(task, m, None))]
    if missing:
        raise report.stop(f"the task lacks {', '.join(missing)} of the Task protocol")
    ranges = task.cost_ranges
    report.expect("total" in ranges, "cost_ranges has no 'total'")
    for key, bounds in ranges.items():
        ok = np.shape(bounds) == (2,) and _finite(bounds) and bounds[0] <= bounds[1]
        report.expect(ok, f"cost_ranges[{key!r}] = {bounds!r} is not a finite (low, high) with low <= high")
    weights = getattr(task.config, "cost_weights", None)
    report.expect(weights is not None and len(weights) == len(task.weight_names),
                  f"config.cost_weights {weights!r} does not match weight_names {task.weight_names!r}")
    q = np.asarray(task.nominal_orientation_xyzw, dtype=float)
    report.expect(q.shape == (4,) and _finite(q) and abs(np.linalg.norm(q) - 1.0) < 1e-6,
                  f"nominal_orientation_xyzw {tuple(q.tolist())} is not a unit quaternion (x, y, z, w)")
    t, poses = task.demonstration(rate_hz=100.0)
    t, poses = np.asarray(t), np.asarray(poses)
    report.expect(t.ndim == 1 and poses.shape == (t.size, 6) and _finite(poses),
                  f"demonstration() gave times {t.shape} and poses {poses.shape}, expected (T,) and finite (T, 6)")
    report.expect(t.ndim == 1 and t.size > 1 and t[0] == 0.0 and bool(np.all(np.diff(t) > 0)),
                  "demonstration() times do not start at 0 and increase")
    draws = task.draw(np.random.default_rng(seed))
    report.expect(isinstance(draws, dict) and all(isinstance(k, str) and np.isscalar(v) for k, v in draws.items()),
                  f"draw() gave {draws!r}, expected a dict of str to numbers")
    report.expect(task.draw(np.random.default_rng(seed)) == draws, "draw() differs for the same seed")
    report.done()


def _check_rerun(first, second, report: _Report) -> None:
    for label, a, b in (("xi_nc", first[0], second[0]), ("xi_corr", first[1], second[1])):
        differ = [f for f in ("pose", "stiffness", "teacher_force_n", "torque_nm") if not _same_bits(getattr(a, f),
                                                                                            getattr(b, f))]
        if set(a.bodies) != set(b.bodies):
            differ.append("bodies")
        else:
            differ += [f"bodies[{k!r}]" for k in a.bodies if not _same_bits(a.bodies[k], b.bodies[k])]
        if tuple(a.events) != tuple(b.events):
            differ.append("events")
        report.expect(not differ, f"{label}: a rerun with the same seed differs in {', '.join(differ)}")


def check_task(task: str | Task, *, seed: int = 0, duration_s: float | None = 2.5,
               engine: str = DEFAULT_ENGINE) -> TaskEpisodes:
    """Check a task on one simulated round, shortened to ``duration_s``: declarations, reruns, costs, forces.

    The round is simulated as :func:`pastil.run.run_experiment` simulates round 0 of a default run (its policy,
    controller and robot): the demonstration's rollout, once without and once with ``task.oracle(0)``, and all of
    it again with a second task built from the same configuration (a task is ``cls(config)``, as
    :func:`pastil.tasks.make_task` builds it). A few seconds for 2.5 s episodes.

    Parameters
    ----------
    task : str or Task
        A registered name (:data:`pastil.tasks.TASKS`, plugins included) with its default configuration, or a task.
        Either way the checked tasks are built as ``type(task)(config)``.
    seed : int
        Seed of the round's draws.
    duration_s : float or None
        Episode duration replacing ``config.duration_s``; None keeps the task's. Push-type tasks need more than
        the 2 s t_min of their time cost.
    engine : str
        The physics engine (:data:`pastil.sim.engines.ENGINES`) the round is simulated in.

    Returns
    -------
    TaskEpisodes
        The first run's round, for checks of the caller's own.

    Raises
    ------
    CheckError
        Listing what fails, of: the task has every attribute and method of the :class:`pastil.tasks.Task`
        protocol; ``cost_ranges`` are finite (low, high) pairs and include ``total``; ``config.cost_weights``
        matches ``weight_names``; the nominal orientation is a unit quaternion; the demonstration's times start at
        0 and increase and its poses are finite (T, 6); ``draw`` is a dict of numbers, the same for the same seed
        (these before anything is simulated); the rerun is bit-identical (poses, stiffness, forces, torques, bodies,
        events); every cost component is finite and within its ``cost_ranges``; the oracle's force never exceeds
        ``config.oracle.max_force_n``, is zero without the oracle, and corrects (over 1 N, moving the end effector
        over 1 mm); the commanded torques stay within the Panda's limits; the events are time-ordered within the
        episode; the tracked bodies' positions are finite, one per logged sample.
    """
    from pastil.config.run_config import RunConfig, check_log_rate
    from pastil.run import execute_task  # the simulator, imported only when a task is checked
    from pastil.sim import panda

    report = _Report(_subject("task", task))
    given = make_task(task) if isinstance(task, str) else task  # an unknown name fails as such
    cls, config = type(given), given.config
    try:
        if duration_s is not None:
            config = dataclasses.replace(config, duration_s=duration_s)
        tasks = cls(config), cls(config)
    except Exception as exc:  # e.g. a configuration without duration_s, or a duration it refuses
        raise report.stop("the task could not be built from its configuration", exc) from exc
    try:
        _check_static(tasks[0], report, seed)
    except CheckError:
        raise
    except Exception as exc:  # a declaration of the wrong kind, or a demonstration or draw that raises
        raise report.stop("the task's declarations could not be checked", exc) from exc

    cfg = RunConfig(task=config, learner=None, engine=engine)
    dt = cfg.control_dt_s
    t_ctrl = np.arange(int(round(config.duration_s / dt))) * dt
    t_log = t_ctrl[:: cfg.log_every]
    policy = Policy.from_demonstration(*tasks[0].demonstration(rate_hz=check_log_rate(cfg)), config=cfg.policy)
    reference, stiffness = policy.rollout(t_ctrl), policy.stiffness(t_ctrl)
    runs = []
    for each in tasks:
        draws = each.draw(np.random.default_rng(seed))
        try:
            runs.append([execute_task(each, reference, stiffness, draws, oracle, cfg)
                         for oracle in (None, each.oracle(0))])
        except Exception as exc:  # an unstable simulation, or a scene that cannot be built
            raise report.stop("round 0 could not be simulated", exc) from exc
    _check_rerun(*runs, report)

    task0, (nc, corr) = tasks[0], runs[0]
    draws = task0.draw(np.random.default_rng(seed))
    for label, ex in (("xi_nc", nc), ("xi_corr", corr)):
        report.expect(np.shape(ex.pose) == (t_log.size, 6), f"{label}: pose has shape {np.shape(ex.pose)}, "
                                                             f"expected ({t_log.size}, 6)")
        for body, xyz in ex.bodies.items():
            report.expect(np.shape(xyz) == (t_log.size, 3) and _finite(xyz),
                          f"{label}: bodies[{body!r}] is not finite of shape ({t_log.size}, 3)")
        try:
            cost = task0.cost(t_log, ex.pose, ex.stiffness, ex.bodies,
                              stiffness_max_n_per_m=cfg.policy.stiffness_max_n_per_m)
        except Exception as exc:  # a finding: the cost of a real episode must be computable
            report.expect(False, f"{label}: cost() raised {type(exc).__name__}: {exc}")
        else:
            missing = sorted(set(task0.cost_ranges) - set(cost))
            report.expect(not missing, f"{label}: cost() lacks {missing} of cost_ranges")
            for key, (lo, hi) in task0.cost_ranges.items():
                if key in cost:
                    report.expect(np.isfinite(cost[key]) and lo <= cost[key] <= hi,
                                  f"{label}: cost {key} = {cost[key]!r} is outside [{lo}, {hi}]")
        excess = np.abs(ex.torque_nm) - panda.TORQUE_LIMITS_NM
        report.expect(np.all(excess <= LIMIT_SLACK), f"{label}: a commanded torque exceeds the Panda's limit by "
                                                      f"{float(np.max(excess)):.3g} N m")
        times = [time for _, time in ex.events]
        report.expect(times == sorted(times) and all(0.0 <= time <= config.duration_s for time in times),
                      f"{label}: events are not time-ordered within [0, {config.duration_s}] s: {list(ex.events)}")

    max_force = getattr(getattr(config, "oracle", None), "max_force_n", None)
    if report.expect(max_force is not None, "config.oracle.max_force_n, the oracle's saturation, is missing"):
        largest = float(np.max(np.linalg.norm(corr.teacher_force_n, axis=1)))
        report.expect(largest <= max_force + LIMIT_SLACK,
                      f"xi_corr: the oracle's force reaches {largest:.6g} N, beyond its saturation {max_force} N")
    moved = float(np.max(np.abs(np.asarray(corr.pose) - np.asarray(nc.pose))[:, :3]))
    report.expect(np.abs(corr.teacher_force_n).max() > MIN_CORRECTION_FORCE_N and moved > MIN_CORRECTION_M,
                  f"xi_corr: the oracle does not correct (largest force {np.abs(corr.teacher_force_n).max():.3g} N, "
                  f"largest change of position {moved * 1e3:.3g} mm)")
    report.done()
    return TaskEpisodes(task0, draws, nc, corr)
