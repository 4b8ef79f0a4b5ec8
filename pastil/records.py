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

__all__ = ["RoundRecord", "FinalRecord", "RunRecord"]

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


def _joints(name: str, value: Any, n: int | None) -> np.ndarray | None:
    """Joint positions of an execution, (T, 9) float64, or None where they were not logged."""
    return None if value is None else _float_array(name, value, (n, 9))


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
class RoundRecord:
    """One round of Algorithm 1: the three executions, the learner's update and the cost of ξ_nc.

    Parameters
    ----------
    index : int
        Round number, from 0.
    xi_ref, xi_nc, xi_corr : array, shape (T, 6)
        The DMP rollout, the execution without correction and the execution with the oracle's corrections
        (m, m, m, rad, rad, rad).
    stiffness : array, shape (T, 3)
        Translational stiffness profile used in this round's executions (N/m).
    dK, dP : array, shape (T, 6)
        The intended stiffness and position updates per timestep and DOF (thesis Tables 3.1/3.2).
    segment, prev_segment : array of int8, shape (T, 6)
        Segment codes of this and of the previous correction; ``RunRecord.segment_names[code]`` names them.
    dw_k, dw_p : array, shape (n_features, n_k), (n_features, n_p)
        Weight increments of the stiffness and position policies (shapes set by the policy).
    w_k, w_p : array, same shapes as dw_k, dw_p
        The weights after this round's update.
    cost : dict of str to float
        Task cost of the ξ_nc execution: ``'total'`` and its named components (e.g. ``'c_y'``, ``'c_t'``).
    events : tuple of (str, float)
        Named events of the ξ_nc execution and their times (s), e.g. ``('contact_start', 1.23)``; the tasks emit
        ``contact_start``, ``contact_end`` and ``mass_change`` (:mod:`pastil.tasks.base`).
    draws : dict of str to float
        The round's random draws, used for both executions (e.g. ``{'mass_kg': 2.4}``).
    oracle_force_n : array, shape (T, 3)
        Force the oracle applied to the end effector during ξ_corr (N).
    extras : dict of str to array
        Task-specific per-round arrays the costs and figures need (e.g. ``box_xyz_nc``, shape (T, 3), m).
    q_nc, q_corr : array, shape (T, 9), or None
        Joint positions of the two executions (rad, then m for the fingers), which replay them; None in a record
        read from a file older than schema 3.
    """

    index: int
    xi_ref: np.ndarray
    xi_nc: np.ndarray
    xi_corr: np.ndarray
    stiffness: np.ndarray
    dK: np.ndarray
    dP: np.ndarray
    segment: np.ndarray
    prev_segment: np.ndarray
    dw_k: np.ndarray
    dw_p: np.ndarray
    w_k: np.ndarray
    w_p: np.ndarray
    cost: dict[str, float]
    events: Events
    draws: dict[str, float]
    oracle_force_n: np.ndarray
    extras: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    q_nc: np.ndarray | None = None
    q_corr: np.ndarray | None = None

    def __post_init__(self):
        if isinstance(self.index, bool) or int(self.index) != self.index or self.index < 0:
            raise ValueError(f"index must be a non-negative int, got {self.index!r}")
        _set(self, "index", int(self.index))
        n = np.asarray(self.xi_ref).shape[0] if np.ndim(self.xi_ref) else None
        for name in ("xi_ref", "xi_nc", "xi_corr", "dK", "dP"):
            _set(self, name, _float_array(name, getattr(self, name), (n, 6)))
        for name in ("stiffness", "oracle_force_n"):
            _set(self, name, _float_array(name, getattr(self, name), (n, 3)))
        for name in ("q_nc", "q_corr"):
            _set(self, name, _joints(name, getattr(self, name), n))
        for name in ("segment", "prev_segment"):
            codes = np.asarray(getattr(self, name))
            if codes.dtype.kind not in "iu" or (codes.size and (codes.min() < 0 or codes.max() > 127)):
                raise ValueError(f"{name} must hold integer codes 0..127, got dtype {codes.dtype}")
            codes = codes.astype(np.int8, copy=False)
            _check_shape(name, codes, (n, 6))
            _set(self, name, codes)
        for inc, w in (("dw_k", "w_k"), ("dw_p", "w_p")):
            _set(self, inc, _float_array(inc, getattr(self, inc), (None, None)))
            _set(self, w, _float_array(w, getattr(self, w), getattr(self, inc).shape))
        _set(self, "cost", _cost(self.cost))
        _set(self, "events", _events(self.events))
        _set(self, "draws", _numbers("draw", self.draws))
        _set(self, "extras", _arrays("extra", self.extras))

    @property
    def n_samples(self) -> int:
        """T, the number of logged samples per execution."""
        return self.xi_ref.shape[0]


@dataclasses.dataclass(frozen=True, eq=False)
class FinalRecord:
    """An evaluation of the policy after the last update: one execution without correction and its cost.

    Parameters
    ----------
    xi : array, shape (T, 6)
        The executed pose (m, m, m, rad, rad, rad).
    stiffness : array, shape (T, 3)
        The stiffness profile used (N/m): the learned one, or a constant for the Table 5.4 evaluations.
    cost : dict of str to float
        ``'total'`` and its named components.
    events : tuple of (str, float)
        Named events and their times (s).
    draws : dict of str to float
        Random draws of this execution (e.g. ``{'mass_kg': 2.7}``).
    extras : dict of str to array
        Task-specific arrays, as in :class:`RoundRecord`.
    q : array, shape (T, 9), or None
        Joint positions, as in :class:`RoundRecord`.
    """

    xi: np.ndarray
    stiffness: np.ndarray
    cost: dict[str, float]
    events: Events = ()
    draws: dict[str, float] = dataclasses.field(default_factory=dict)
    extras: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)
    q: np.ndarray | None = None

    def __post_init__(self):
        n = np.asarray(self.xi).shape[0] if np.ndim(self.xi) else None
        _set(self, "xi", _float_array("xi", self.xi, (n, 6)))
        _set(self, "stiffness", _float_array("stiffness", self.stiffness, (n, 3)))
        _set(self, "q", _joints("q", self.q, n))
        _set(self, "cost", _cost(self.cost))
        _set(self, "events", _events(self.events))
        _set(self, "draws", _numbers("draw", self.draws))
        _set(self, "extras", _arrays("extra", self.extras))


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
    final : FinalRecord or None
        The evaluation after the last update (None if the run stored none).
    learner_state : dict of str to array
        The learner's state after the last round (e.g. its database of previous segments).
    segment_names : tuple of str
        Name of each segment code: ``segment_names[code]``.
    w_k0, w_p0 : array or None
        Initial stiffness and position weights, before round 0.
    evaluations : dict of str to FinalRecord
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
    final: FinalRecord | None
    learner_state: dict[str, np.ndarray]
    segment_names: tuple[str, ...]
    w_k0: np.ndarray | None = None
    w_p0: np.ndarray | None = None
    evaluations: dict[str, FinalRecord] = dataclasses.field(default_factory=dict)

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
                codes = getattr(rnd, name)
                if codes.size and codes.max() >= len(self.segment_names):
                    raise ValueError(
                        f"round {i} {name} uses code {codes.max()}, segment_names has {len(self.segment_names)}"
                    )
        for label, rec in [("final", self.final), *self.evaluations.items()]:
            if rec is not None and rec.xi.shape[0] != n:
                raise ValueError(f"evaluation {label!r} has {rec.xi.shape[0]} samples, t_s has {n}")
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
