"""Reading a run file back: the checks every reader makes first (:func:`open_run`), the whole run, and readers of
one part of it for the figures that need only that part."""

from __future__ import annotations

import json
import os
from typing import Any

import h5py
import numpy as np

from pastil import config as cfgmod
from pastil.errors import DataFileError
from pastil.io.provenance import open_checked
from pastil.io.schema import (
    BODY_SUFFIX,
    FINAL_ARRAYS,
    FINAL_JOINTS,
    FINAL_REFERENCE,
    KIND,
    LIMITS,
    ROUND_ARRAYS,
    ROUND_JOINTS,
    ROUND_SUFFIXES,
    SCHEMA_VERSION,
    round_name,
)
from pastil.learning import Update
from pastil.records import ExecutionRecord, RoundRecord, RunRecord
from pastil.tasks import TASKS, Task, make_task


def open_run(path: str | os.PathLike) -> h5py.File:
    """Open a run file read-only for plain-h5py access, after the checks of :func:`read_run`.

    Use as ``with open_run(path) as f: xi = f["round_003/xi_nc"][()]``.

    Raises
    ------
    pastil.errors.DataFileError
        Missing, not HDF5 (or truncated), not a pastil file, another kind of pastil file, a newer schema
        version, or partial; the message says which.
    """
    return open_checked(path, kind=KIND, max_schema_version=SCHEMA_VERSION)


def read_schema_version(path: str | os.PathLike) -> int:
    """The schema version a run file was written with (1 to :data:`SCHEMA_VERSION`; what it holds:
    docs/dataset.md).

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`open_run`.
    """
    with open_run(path) as f:
        return int(f.attrs["schema_version"])


def run_identity(path: str | os.PathLike) -> tuple[str, str, str]:
    """``(task, learner, variant)`` of a run file, e.g. ``("reuse", "ha-pastil", "default")``."""
    with open_run(path) as f:
        return str(f.attrs["task"]), str(f.attrs["learner"]), str(f.attrs["variant"])


def read_run(path: str | os.PathLike) -> RunRecord:
    """Read a whole run file back into a :class:`~pastil.records.RunRecord` (arrays bit-identical).

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`open_run`, and for a file whose content is damaged or lacks a dataset of the schema.
    """
    with open_run(path) as f, damaged(path):
        a = f.attrs
        n_rounds = int(a["n_rounds"])
        segment_names = tuple(_strs(a["segment_names"]))
        rounds = [_read_round(f, i) for i in range(n_rounds)]
        return RunRecord(
            task=str(a["task"]),
            learner=str(a["learner"]),
            variant=str(a["variant"]),
            seed=int(a["seed"]),
            config=json.loads(a["config"]),
            t_s=f["t"][()],
            features=f["features"][()],
            rounds=tuple(rounds),
            final=_read_final(f["final"]) if "final" in f else None,
            learner_state=_read_arrays(f["learner_state"]),
            segment_names=segment_names,
            w_k0=f["w_k0"][()] if "w_k0" in f else None,
            w_p0=f["w_p0"][()] if "w_p0" in f else None,
            evaluations=_read_evaluations(f),
        )


# Readers of one part of a run file, for the figures that need only that part: every round's arrays make up most of
# a run file, and read_final reads a 15-round file some 20 times faster than read_run.

def read_time(path: str | os.PathLike) -> np.ndarray:
    """The logged times of the run's executions (every round's and the final ones share them).

    Returns
    -------
    ndarray, shape (N,)
        Time from the start of each execution, s.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`.
    """
    with open_run(path) as f, damaged(path):
        return f["t"][()]


def read_round(path: str | os.PathLike, index: int) -> RoundRecord:
    """One round of a run, as ``read_run(path).rounds[index]``: its arrays (ξ_ref, ξ_nc, ξ_corr in m and rad, the
    stiffness in N/m, ...), cost, events, draws and extras.

    Parameters
    ----------
    path : path
        Run file.
    index : int
        Round number, from 0 (the round executed with the policy fitted to the demonstration).

    Raises
    ------
    IndexError
        The run has no round ``index``.
    pastil.errors.DataFileError
        As :func:`read_run`.
    """
    with open_run(path) as f, damaged(path):
        n_rounds = int(f.attrs["n_rounds"])
        if not 0 <= index < n_rounds:
            raise IndexError(f"{path}: no round {index} in a run of {n_rounds} rounds")
        return _read_round(f, index)


def read_final(path: str | os.PathLike) -> ExecutionRecord:
    """The final execution of a run: the learned policy executed without the teacher
    (:attr:`~pastil.records.RunRecord.final`).

    Its ``xi`` is in m and rad, its ``stiffness`` in N/m, its event times in s; ``extras["xi_ref"]`` is the
    learned reference as executed.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`, and for a run file without a final execution.
    """
    with open_run(path) as f, damaged(path):
        if "final" not in f:
            raise DataFileError(f"{path}: the run has no final execution")
        return _read_final(f["final"])


def read_evaluations(path: str | os.PathLike) -> dict[str, ExecutionRecord]:
    """The further named evaluations of a run's final policy (:attr:`~pastil.records.RunRecord.evaluations`), e.g.
    ``constant_50`` and ``constant_1500``, the learned trajectory at a constant stiffness of 50 and 1500 N/m;
    empty when the run made none.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`.
    """
    with open_run(path) as f, damaged(path):
        return _read_evaluations(f)


def read_task(path: str | os.PathLike) -> Task:
    """The run's task, configured as it ran: built through the task registry (:data:`pastil.tasks.TASKS`) from
    the task configuration stored in the file, so its geometry, cost weights (:func:`pastil.tasks.base.named_weights`)
    and cost function are those of the run.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`, and for a configuration that does not fit the task's configuration class.
    """
    with open_run(path) as f, damaged(path):
        name = str(f.attrs["task"])
        stored = json.loads(f.attrs["config"])["task"]
        return make_task(name, cfgmod.from_dict(TASKS[name][1], stored))


class damaged:
    """Turn a missing item or a failed read inside a file that passed its checks into a DataFileError."""

    def __init__(self, path: str | os.PathLike):
        self.path = path

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is None or issubclass(kind, DataFileError):
            return False
        if issubclass(kind, (KeyError, OSError, ValueError, TypeError, json.JSONDecodeError)):
            raise DataFileError(f"{self.path}: damaged run file or not of schema {SCHEMA_VERSION} ({exc})") from None
        return False


def _strs(values: Any) -> list[str]:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.atleast_1d(values)]


def _read_arrays(g: h5py.Group) -> dict[str, np.ndarray]:
    return {name: ds[()] for name, ds in g.items()}


def _read_round(f: h5py.File, index: int) -> RoundRecord:
    g = f[round_name(index)]
    parts: dict[str, dict] = {"nc": {}, "corr": {}, "update": {}, "": {}}
    for ds, (where, _) in ROUND_ARRAYS.items():
        part, _, field = where.rpartition(".")
        parts[part][field] = g[ds][()]
    for ds, where in ROUND_JOINTS.items():
        part, _, field = where.rpartition(".")
        parts[part][field] = g[ds][()] if ds in g else None  # none before schema 3
    cost, events, draws, extras = _read_execution(g)
    nc, corr = ({**parts[part], **_from_extras(extras, suffix), "draws": draws}
                for part, suffix in ROUND_SUFFIXES.items())
    shared = {"reference": nc["reference"], "stiffness": nc["stiffness"]}  # stored once, the ξ_nc's
    return RoundRecord(index=index, nc=ExecutionRecord(**nc, cost=cost, events=events),
                       corr=ExecutionRecord(**corr, **shared), update=Update(**parts["update"]), **parts[""])


def _from_extras(extras: dict[str, np.ndarray], suffix: str) -> dict[str, Any]:
    """An execution's bodies and limits from the ``extras`` of a round (``suffix`` ``_nc`` or ``_corr``) or final
    group (``suffix`` empty)."""
    bodies, limits = {}, None
    for key, value in extras.items():
        if not key.endswith(suffix):
            continue
        base = key[: len(key) - len(suffix)]
        if base == LIMITS:
            limits = value
        elif base.endswith(BODY_SUFFIX):
            bodies[base[: -len(BODY_SUFFIX)]] = value
    return {"bodies": bodies, "limits": limits}


def _read_evaluations(f: h5py.File) -> dict[str, ExecutionRecord]:
    return {name: _read_final(g) for name, g in f.get("evaluations", {}).items()}


def _read_execution(g: h5py.Group) -> tuple[dict[str, float], tuple[tuple[str, float], ...], dict[str, float],
                                             dict[str, np.ndarray]]:
    cost = read_cost(g)
    names = g["events/name"].asstr()[()]
    times = g["events/time_s"][()]
    events = tuple((str(n), float(t)) for n, t in zip(names, times))
    draws = {k: float(v) for k, v in g["draws"].attrs.items()}
    return cost, events, draws, _read_arrays(g["extras"])


def read_cost(g: h5py.Group) -> dict[str, float]:
    cost = {"total": float(g.attrs["cost"])}
    cost.update({k[5:]: float(v) for k, v in g.attrs.items() if k.startswith("cost_")})
    return cost


def _read_final(g: h5py.Group) -> ExecutionRecord:
    cost, events, draws, extras = _read_execution(g)
    arrays = {field: g[ds][()] for ds, (field, _) in FINAL_ARRAYS.items()}
    joints = {field: g[ds][()] if ds in g else None for ds, field in FINAL_JOINTS.items()}
    # an evaluation's body named xi_ref would be xi_ref_xyz: the reference is no body
    return ExecutionRecord(**arrays, **joints, **_from_extras(extras, ""), reference=extras.get(FINAL_REFERENCE),
                           cost=cost, events=events, draws=draws)
