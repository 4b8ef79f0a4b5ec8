"""In-memory records of a learning run (Algorithm 1): what the run loop produces and :mod:`pastil.dataset` stores.

Notation: ``T`` samples at the logging rate (100 Hz, so T = 520 for a 5.2 s episode); poses are
``(x, y, z)`` in m followed by three orientation coordinates in rad; stiffness is the translational
``(K_x, K_y, K_z)`` in N/m; joint positions are the Panda's seven arm joints in rad, then its two fingers in m.
The records check shapes and dtypes on construction so that a bug in the run loop surfaces where it is made, not
when a figure looks odd.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any, Mapping

import numpy as np

from pastil.learning import Update

__all__ = ["ExecutionRecord", "RoundRecord", "RunRecord"]

Events = tuple[tuple[str, float], ...]


def _float_array(name: str, value: Any, shape: tuple[int | None, ...]) -> np.ndarray:
    """``value`` as float64 of the given shape (``None`` matches any length); lossless for float32 input."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    _check_shape(name, arr, shape)
    return arr


def _check_shape(name: str, arr: np.ndarray, shape: tuple[int | None, ...]) -> None:
    ok = arr.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, arr.shape))
    if not ok:
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")


def _cost(value: Mapping[str, float]) -> dict[str, float]:
    cost = _numbers("cost component", value)
    if "total" not in cost:
        raise ValueError(f"cost must contain 'total' and its components, got keys {sorted(cost)}")
    return cost


def _events(value: Any) -> Events:
    events = tuple((str(name), float(time_s)) for name, time_s in value)
    for name, time_s in events:
        if not math.isfinite(time_s):
            raise ValueError(f"event {name!r} has a non-finite time {time_s}")
    return events


def _name(kind: str, key: Any) -> str:
    # names become HDF5 links and attribute suffixes: a '/' would silently create a subgroup
    key = str(key)
    if not key or "/" in key:
        raise ValueError(f"{kind} name must be non-empty without '/', got {key!r}")
    return key


def _arrays(kind: str, value: Mapping[str, Any]) -> dict[str, np.ndarray]:
    out = {_name(kind, k): np.asarray(v) for k, v in value.items()}
    for key, arr in out.items():
        if arr.dtype.kind not in "biuf":
            raise ValueError(f"{kind} {key!r} must be a numeric or boolean array, got dtype {arr.dtype}")
    return out


def _numbers(kind: str, value: Mapping[str, Any]) -> dict[str, float]:
    return {_name(kind, k): float(v) for k, v in value.items()}


def _set(obj: Any, name: str, value: Any) -> None:
    # frozen dataclasses normalise their fields in __post_init__ through object.__setattr__
    object.__setattr__(obj, name, value)


@dataclasses.dataclass(frozen=True, eq=False)
class ExecutionRecord:
    """One execution of a reference under impedance control, at the log rate: what the episode loop logs
    (:func:`pastil.episode.execute`) and what a run keeps of each of its executions (ξ_nc and ξ_corr of a round,
    the final evaluation and the others).

    What a run file does not store of an execution is None (or empty) in a run's record, so that a record reads back
    as it was made: the loop's times and torques, the cost and events of a ξ_corr (a round's are its ξ_nc's), the
    teacher's force where no teacher acts, and the static bodies.

    Parameters
    ----------
    pose : array, shape (T, 6)
        The executed end-effector pose (m, m, m, rad, rad, rad relative to the nominal orientation).
    stiffness : array, shape (T, 3)
        The translational stiffness used (N/m): the policy's, or a constant for the Table 5.4 evaluations.
    reference : array, shape (T, 6), or None
        The reference pose at the same samples (ξ_ref); None in an evaluation read from a file that kept none.
    teacher_force_n : array, shape (T, 3), or None
        The force the teacher (an oracle, a user's teacher, a person) applied to the end effector (N, world frame);
        None where no teacher acted (ξ_nc, the evaluations), whose force is zero.
    q : array, shape (T, 9), or None
        Joint positions, the seven arm joints (rad) then the two fingers (m), which replay the execution with the
        bodies (:mod:`pastil.gui.replay`); None in a record read from a file older than schema 3.
    bodies : dict of str to array, shape (T, 3)
        Positions of the tracked bodies (m); a run keeps the moving ones.
    limits : array, shape (2,), or None
        ``[max joint speed ratio, max torque ratio]``: the largest absolute joint speed / velocity limit and torque /
        limit over all control steps (1 means saturated).
    cost : dict of str to float, or None
        The task's cost: ``'total'`` and its named components (e.g. ``'c_y'``, ``'c_t'``); None where not costed.
    events : tuple of (str, float)
        Named events and their times (s), e.g. ``('contact_start', 1.23)``; the tasks emit ``contact_start``,
        ``contact_end`` and ``mass_change`` (:mod:`pastil.tasks.base`).
    draws : dict of str to float
        The random draws of the execution (e.g. ``{'mass_kg': 2.4}``), the same for a round's two.
    t_s : array, shape (T,), or None
        Time of each sample (s), from the loop; a run's are its ``t_s``.
    torque_nm : array, shape (T, 7), or None
        Commanded (clamped) joint torques (N·m), from the loop; not stored in a run file.
    """

    pose: np.ndarray
    stiffness: np.ndarray
    reference: np.ndarray | None = None
    teacher_force_n: np.ndarray | None = None
    q: np.ndarray | None = None
    bodies: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    limits: np.ndarray | None = None
    cost: dict[str, float] | None = None
    events: Events = ()
    draws: dict[str, float] = dataclasses.field(default_factory=dict)
    t_s: np.ndarray | None = None
    torque_nm: np.ndarray | None = None

    def __post_init__(self):
        n = np.asarray(self.pose).shape[0] if np.ndim(self.pose) else None
        _set(self, "pose", _float_array("pose", self.pose, (n, 6)))
        _set(self, "stiffness", _float_array("stiffness", self.stiffness, (n, 3)))
        for name, shape in (("reference", (n, 6)), ("teacher_force_n", (n, 3)), ("q", (n, 9)), ("limits", (2,)),
                            ("t_s", (n,)), ("torque_nm", (n, 7))):
            if getattr(self, name) is not None:
                _set(self, name, _float_array(name, getattr(self, name), shape))
        _set(self, "bodies", {_name("body", k): _float_array(f"bodies[{k!r}]", v, (n, 3))
                              for k, v in self.bodies.items()})
        if self.cost is not None:
            _set(self, "cost", _cost(self.cost))
        _set(self, "events", _events(self.events))
        _set(self, "draws", _numbers("draw", self.draws))

    @property
    def n_samples(self) -> int:
        """T, the number of logged samples."""
        return self.pose.shape[0]


def _update(value: Update, n: int) -> Update:
    """The learner's update with its shapes checked, as float64 and int8 segment codes (the dtypes it is stored in)."""
    fields = {}
    for name in ("dK", "dP"):
        fields[name] = _float_array(name, getattr(value, name), (n, 6))
    for name in ("segment", "prev_segment"):
        codes = np.asarray(getattr(value, name))
        if codes.dtype.kind not in "iu" or (codes.size and (codes.min() < 0 or codes.max() > 127)):
            raise ValueError(f"{name} must hold integer codes 0..127, got dtype {codes.dtype}")
        codes = codes.astype(np.int8, copy=False)
        _check_shape(name, codes, (n, 6))
        fields[name] = codes
    for name in ("dw_k", "dw_p"):
        fields[name] = _float_array(name, getattr(value, name), (None, None))
    return dataclasses.replace(value, **fields)


@dataclasses.dataclass(frozen=True, eq=False)
class RoundRecord:
    """One round of Algorithm 1: its two executions, the learner's update and the weights after it.

    Parameters
    ----------
    index : int
        Round number, from 0.
    nc, corr : ExecutionRecord
        The execution without correction (its cost and events are the round's) and the execution with the
        teacher's corrections (its ``teacher_force_n``), under the same reference, stiffness and draws.
    update : pastil.learning.Update
        The learner's update from them (dK, dP, segments, weight increments); ``RunRecord.segment_names[code]``
        names its segment codes.
    w_k, w_p : array, same shapes as ``update.dw_k``, ``update.dw_p``
        The weights after this round's update.
    """

    index: int
    nc: ExecutionRecord
    corr: ExecutionRecord
    update: Update
    w_k: np.ndarray
    w_p: np.ndarray

    def __post_init__(self):
        if isinstance(self.index, bool) or int(self.index) != self.index or self.index < 0:
            raise ValueError(f"index must be a non-negative int, got {self.index!r}")
        _set(self, "index", int(self.index))
        n = self.nc.n_samples
        if self.corr.n_samples != n:
            raise ValueError(f"corr has {self.corr.n_samples} samples, nc has {n}")
        if self.nc.cost is None:
            raise ValueError("nc must have its cost: the round's")
        _set(self, "update", _update(self.update, n))
        for inc, w in (("dw_k", "w_k"), ("dw_p", "w_p")):
            _set(self, w, _float_array(w, getattr(self, w), getattr(self.update, inc).shape))

    @property
    def n_samples(self) -> int:
        """T, the number of logged samples per execution."""
        return self.nc.n_samples


@dataclasses.dataclass(frozen=True, eq=False)
class RunRecord:
    """A whole learning run: identity, resolved configuration, features, rounds and final evaluations.

    Parameters
    ----------
    task, learner, variant : str
        Registered names (e.g. ``'push'``, ``'ha-pastil'``, ``'default'``).
    seed : int
        Seed of the run's random generator (>= 0).
    config : dict
        The resolved configuration (:func:`pastil.config.to_dict`), JSON-able.
    t_s : array, shape (T,)
        Time of each logged sample (s).
    features : array, shape (T, n_features)
        The policy's feature matrix φ over time.
    rounds : tuple of RoundRecord
        In order, ``rounds[i].index == i``.
    final : ExecutionRecord or None
        The evaluation after the last update (None if the run stored none).
    learner_state : dict of str to array
        The learner's state after the last round (e.g. its database of previous segments).
    segment_names : tuple of str
        Name of each segment code: ``segment_names[code]``.
    w_k0, w_p0 : array or None
        Initial stiffness and position weights, before round 0.
    evaluations : dict of str to ExecutionRecord
        Further named evaluations of the final policy, e.g. the constant-stiffness ones of Table 5.4
        (``'constant_50'``, ``'constant_1500'``).
    """

    task: str
    learner: str
    variant: str
    seed: int
    config: dict[str, Any]
    t_s: np.ndarray
    features: np.ndarray
    rounds: tuple[RoundRecord, ...]
    final: ExecutionRecord | None
    learner_state: dict[str, np.ndarray]
    segment_names: tuple[str, ...]
    w_k0: np.ndarray | None = None
    w_p0: np.ndarray | None = None
    evaluations: dict[str, ExecutionRecord] = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        for name in ("task", "learner", "variant"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ValueError(f"{name} must be a non-empty name, got {value!r}")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed must be a non-negative int, got {self.seed!r}")
        _set(self, "seed", int(self.seed))
        t_s = _float_array("t_s", self.t_s, (None,))
        n = t_s.shape[0]
        _set(self, "t_s", t_s)
        _set(self, "features", _float_array("features", self.features, (n, None)))
        _set(self, "rounds", tuple(self.rounds))
        names = tuple(self.segment_names)
        if not all(isinstance(s, str) for s in names):
            raise ValueError(f"segment_names must be str names indexed by code, got {names!r}")
        _set(self, "segment_names", names)
        for i, rnd in enumerate(self.rounds):
            if rnd.index != i:
                raise ValueError(f"rounds[{i}] has index {rnd.index}; rounds must be in order from 0")
            if rnd.n_samples != n:
                raise ValueError(f"round {i} has {rnd.n_samples} samples, t_s has {n}")
            for name in ("segment", "prev_segment"):
                codes = getattr(rnd.update, name)
                if codes.size and codes.max() >= len(self.segment_names):
                    raise ValueError(
                        f"round {i} {name} uses code {codes.max()}, segment_names has {len(self.segment_names)}"
                    )
        for label, rec in [("final", self.final), *self.evaluations.items()]:
            if rec is not None and rec.n_samples != n:
                raise ValueError(f"evaluation {label!r} has {rec.n_samples} samples, t_s has {n}")
        for name in ("w_k0", "w_p0"):
            if getattr(self, name) is not None:
                _set(self, name, _float_array(name, getattr(self, name), (None, None)))
        _set(self, "learner_state", _arrays("learner state", self.learner_state))
        _set(self, "evaluations", {_name("evaluation", k): v for k, v in self.evaluations.items()})
        try:
            # stored as JSON: refuse what JSON cannot hold now, and compare equal after a read
            _set(self, "config", json.loads(json.dumps(self.config, allow_nan=False)))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"config must be JSON-able with finite numbers ({exc})") from None
