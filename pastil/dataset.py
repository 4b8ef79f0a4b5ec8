"""The run file: how a :class:`~pastil.records.RunRecord` lies in HDF5, and the reader API over it.

This is the only module that knows the layout; ``docs/dataset.md`` describes it for readers with plain h5py.
Arrays are stored bit-for-bit (gzip + shuffle + Fletcher-32, lossless), so a read gives back exactly what the
run produced.

Examples
--------
>>> path = write_run("data/push_ha-pastil_default_s3.h5", record)   # doctest: +SKIP
>>> run = read_run(path)                                              # doctest: +SKIP
>>> costs_table([path]).query("component == 'total'")                 # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import h5py
import numpy as np
import pandas as pd

from pastil import config as cfgmod
from pastil.errors import DataFileError
from pastil.io.provenance import atomic_h5, open_checked, stamp
from pastil.records import FinalRecord, RoundRecord, RunRecord
from pastil.tasks import TASKS, Task, make_task

__all__ = ["SCHEMA_VERSION", "JOINTS_SINCE_VERSION", "KIND", "write_run", "read_run", "open_run", "read_schema_version",
           "run_identity", "read_time", "read_round",
           "read_final", "read_evaluations", "read_task", "costs_table", "rounds_table", "summary", "changed_settings",
           "RunConfiguration", "read_configuration", "check_one_configuration", "same_config",
           "StudyData", "read_study", "write_study", "study_name"]

#: Version of the layout below; readers accept 1..SCHEMA_VERSION (see docs/dataset.md for the policy). Version 2:
#: the ``config`` holds the controller, the robot model and the profile, under which the stiffness (closed-loop
#: inertia), the features and ``w_p`` (DMP forcing) mean different things; a version-1 file was made with our
#: defaults of those and reads as such. Version 3: every execution's joint positions (``q_nc``, ``q_corr`` in a round,
#: ``q`` in ``final`` and each evaluation), which replay it; an older file reads with none (``None`` in the records).
SCHEMA_VERSION = 3
#: The first version whose executions carry their joint positions.
JOINTS_SINCE_VERSION = 3
#: The ``kind`` attribute of a run file.
KIND = "run"

POSE_UNITS = "m, m, m, rad, rad, rad"
#: The Panda's seven arm joints, then its two fingers.
JOINT_UNITS = "rad, rad, rad, rad, rad, rad, rad, m, m"
# dataset name in a round group -> (RoundRecord field, units)
_ROUND_ARRAYS = {
    "xi_ref": ("xi_ref", POSE_UNITS),
    "xi_nc": ("xi_nc", POSE_UNITS),
    "xi_corr": ("xi_corr", POSE_UNITS),
    "stiffness": ("stiffness", "N/m"),
    "dK": ("dK", "N/m"),
    "dP": ("dP", POSE_UNITS),
    "segment": ("segment", "code"),
    "prev_segment": ("prev_segment", "code"),
    "dw_k": ("dw_k", "N/m"),
    "dw_p": ("dw_p", "m or rad"),
    "w_k": ("w_k", "N/m"),
    "w_p": ("w_p", "m or rad"),
    "oracle_force": ("oracle_force_n", "N"),
}
_FINAL_ARRAYS = {"xi": ("xi", POSE_UNITS), "stiffness": ("stiffness", "N/m")}
# The joint positions of a round's and of a final group's executions (same dataset name as field); a record read
# from an older file has None, and a record built without them (a synthetic one) is written without them.
_ROUND_JOINTS = ("q_nc", "q_corr")
_FINAL_JOINTS = ("q",)
# Whole-array chunks up to this size: the arrays of a run are read whole, and one chunk compresses best.
_WHOLE_CHUNK_BYTES = 1 << 20


# ---------------------------------------------------------------------------------------------------- writing

def write_run(path: str | os.PathLike, record: RunRecord, *, force: bool = False) -> Path:
    """Write one run to an HDF5 file, atomically (built in memory, temporary name, fsync, rename).

    Parameters
    ----------
    path : path
        Destination ``.h5`` file; its folder is created.
    record : RunRecord
        The run, as produced by the run loop.
    force : bool
        Overwrite an existing file. Without it an existing file is refused and left untouched.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    pastil.errors.OutputExistsError
        ``path`` exists and ``force`` is False.
    pastil._util.writing.WriteError
        The file cannot be written (a full disk, a read-only folder, ...); the run is then kept in a rescue folder
        if one has room, and the message says where.
    """
    path = Path(path)
    with atomic_h5(path, force=force, result="the run") as f:
        stamp(f, kind=KIND, schema_version=SCHEMA_VERSION, config=record.config)
        f.attrs["task"] = record.task
        f.attrs["learner"] = record.learner
        f.attrs["variant"] = record.variant
        f.attrs["seed"] = np.int64(record.seed)
        f.attrs["n_rounds"] = np.int64(len(record.rounds))
        f.attrs["segment_names"] = _str_array(record.segment_names)
        _array(f, "t", record.t_s, "s")
        _array(f, "features", record.features, "1")
        for name in ("w_k0", "w_p0"):
            value = getattr(record, name)
            if value is not None:
                _array(f, name, value, _ROUND_ARRAYS[name[:-1]][1])
        _arrays(f.create_group("learner_state", track_order=True), record.learner_state)
        for rnd in record.rounds:
            g = f.create_group(_round_name(rnd.index), track_order=True)
            g.attrs["index"] = np.int64(rnd.index)
            for ds_name, (field, units) in _ROUND_ARRAYS.items():
                ds = _array(g, ds_name, getattr(rnd, field), units)
                if ds_name in ("segment", "prev_segment"):
                    ds.attrs["code_names"] = _str_array(record.segment_names)
            _joints(g, rnd, _ROUND_JOINTS)
            _execution(g, rnd.cost, rnd.events, rnd.draws, rnd.extras)
        if record.final is not None:
            _final(f.create_group("final", track_order=True), record.final)
        if record.evaluations:
            ev = f.create_group("evaluations", track_order=True)
            for name, rec in record.evaluations.items():
                _final(ev.create_group(name, track_order=True), rec)
    return path


def _round_name(index: int) -> str:
    return f"round_{index:03d}"


def _str_array(names: Iterable[str]) -> np.ndarray:
    return np.array(list(names), dtype=h5py.string_dtype())


def _array(g: h5py.Group, name: str, value: np.ndarray, units: str | None = None) -> h5py.Dataset:
    value = np.asarray(value)
    if value.ndim == 0 or value.size == 0:
        ds = g.create_dataset(name, data=value)
    else:
        chunks = value.shape if value.nbytes <= _WHOLE_CHUNK_BYTES else True
        ds = g.create_dataset(name, data=value, chunks=chunks, compression="gzip", compression_opts=4,
                              shuffle=True, fletcher32=True)
    if units is not None:
        ds.attrs["units"] = units
    return ds


def _arrays(g: h5py.Group, arrays: Mapping[str, np.ndarray]) -> None:
    for name, value in arrays.items():
        _array(g, name, value)


def _execution(g: h5py.Group, cost: Mapping[str, float], events, draws: Mapping[str, float],
               extras: Mapping[str, np.ndarray]) -> None:
    """Cost attributes and the events, draws and extras subgroups shared by round and final groups."""
    g.attrs["cost"] = float(cost["total"])
    for name, value in cost.items():
        if name != "total":
            g.attrs[f"cost_{name}"] = float(value)
    ev = g.create_group("events")
    ev.create_dataset("name", data=_str_array(name for name, _ in events), dtype=h5py.string_dtype())
    ds = ev.create_dataset("time_s", data=np.array([t for _, t in events], dtype=np.float64))
    ds.attrs["units"] = "s"
    dr = g.create_group("draws", track_order=True)
    for name, value in draws.items():
        dr.attrs[name] = float(value)
    _arrays(g.create_group("extras", track_order=True), extras)


def _joints(g: h5py.Group, rec: RoundRecord | FinalRecord, names: tuple[str, ...]) -> None:
    for name in names:
        if getattr(rec, name) is not None:
            _array(g, name, getattr(rec, name), JOINT_UNITS)


def _final(g: h5py.Group, rec: FinalRecord) -> None:
    for ds_name, (field, units) in _FINAL_ARRAYS.items():
        _array(g, ds_name, getattr(rec, field), units)
    _joints(g, rec, _FINAL_JOINTS)
    _execution(g, rec.cost, rec.events, rec.draws, rec.extras)


# ---------------------------------------------------------------------------------------------------- reading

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
    with open_run(path) as f, _damaged(path):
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
    with open_run(path) as f, _damaged(path):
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
    with open_run(path) as f, _damaged(path):
        n_rounds = int(f.attrs["n_rounds"])
        if not 0 <= index < n_rounds:
            raise IndexError(f"{path}: no round {index} in a run of {n_rounds} rounds")
        return _read_round(f, index)


def read_final(path: str | os.PathLike) -> FinalRecord:
    """The final execution of a run: the learned policy executed without the teacher
    (:attr:`~pastil.records.RunRecord.final`).

    Its ``xi`` is in m and rad, its ``stiffness`` in N/m, its event times in s; ``extras["xi_ref"]`` is the
    learned reference as executed.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`, and for a run file without a final execution.
    """
    with open_run(path) as f, _damaged(path):
        if "final" not in f:
            raise DataFileError(f"{path}: the run has no final execution")
        return _read_final(f["final"])


def read_evaluations(path: str | os.PathLike) -> dict[str, FinalRecord]:
    """The further named evaluations of a run's final policy (:attr:`~pastil.records.RunRecord.evaluations`), e.g.
    ``constant_50`` and ``constant_1500``, the learned trajectory at a constant stiffness of 50 and 1500 N/m;
    empty when the run made none.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_run`.
    """
    with open_run(path) as f, _damaged(path):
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
    with open_run(path) as f, _damaged(path):
        name = str(f.attrs["task"])
        stored = json.loads(f.attrs["config"])["task"]
        return make_task(name, cfgmod.from_dict(TASKS[name][1], stored))


@dataclass(frozen=True)
class StudyData:
    """The content of an appendix study's file (:mod:`pastil.studies`): its name, configuration and arrays.

    Attributes
    ----------
    name : str
        The study's name (``pastil study NAME``).
    config : dict
        Its configuration, as stored.
    arrays : dict of str to ndarray
        The file's top-level datasets, by name.
    groups : dict of str to dict of str to ndarray
        The datasets of each top-level group, by group and name (``dmp-increments`` keeps one group per
        trajectory); empty for a flat study.
    """

    name: str
    config: dict[str, Any]
    arrays: dict[str, np.ndarray]
    groups: dict[str, dict[str, np.ndarray]] = dataclasses.field(default_factory=dict)


def read_study(path: str | os.PathLike, max_schema_version: int = 1) -> StudyData:
    """Read a study file's datasets, top-level and one group deep (each study's are listed in its module's
    ``run``; their units are in the names, e.g. ``t_s``, ``force_n``).

    Raises
    ------
    pastil.errors.DataFileError
        Missing, partial, corrupt, foreign, not a study file, or of a schema newer than ``max_schema_version``.
    """
    with open_checked(path, kind="study", max_schema_version=max_schema_version) as f, _damaged(path):
        config = json.loads(f.attrs["config"])
        groups = {name: _datasets(g) for name, g in f.items() if isinstance(g, h5py.Group)}
        return StudyData(name=str(config["study"]), config=config, arrays=_datasets(f), groups=groups)


def write_study(path: str | os.PathLike, config: Mapping[str, Any],
                arrays: Mapping[str, np.ndarray | Mapping[str, np.ndarray]], *, schema_version: int,
                force: bool = False, compress: bool = False) -> Path:
    """Write one appendix study's file atomically, in the layout :func:`read_study` reads.

    Parameters
    ----------
    path : path
        Destination ``<out_dir>/<name>.h5``; its folder is created.
    config : mapping
        The study's configuration, stored as the file's ``config``; ``config["study"]`` is its name
        (:func:`study_name`).
    arrays : mapping
        Top-level datasets by name; a mapping as a value is a group of datasets one level deep.
    schema_version : int
        The version of the study's own layout, which its figure functions check.
    force : bool
        Overwrite an existing file. Without it an existing file is refused and left untouched.
    compress : bool
        Store every dataset with gzip and shuffle (lossless), for large arrays such as images.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    pastil.errors.OutputExistsError
        ``path`` exists and ``force`` is False.
    pastil._util.writing.WriteError
        The file cannot be written; the study is then kept in a rescue folder if one has room, as a run is.
    """
    path = Path(path)
    options = {"compression": "gzip", "shuffle": True} if compress else {}
    with atomic_h5(path, force=force, result="the study") as f:
        stamp(f, kind="study", schema_version=schema_version, config=dict(config))
        for name, value in arrays.items():
            if isinstance(value, Mapping):
                g = f.create_group(name)
                for inner, array in value.items():
                    g.create_dataset(inner, data=array, **options)
            else:
                f.create_dataset(name, data=value, **options)
    return path


def study_name(path: str | os.PathLike) -> str:
    """The name of the study a complete pastil study file holds.

    Any schema version is accepted here: each study's figure functions refuse the versions they cannot read.

    Raises
    ------
    pastil.errors.DataFileError
        ``path`` is missing, partial, corrupt, foreign or not a study file (one line naming why).
    """
    with open_checked(path, kind="study", max_schema_version=sys.maxsize) as f:
        return str(json.loads(f.attrs["config"])["study"])


def _datasets(g: h5py.Group) -> dict[str, np.ndarray]:
    return {name: ds[()] for name, ds in g.items() if isinstance(ds, h5py.Dataset)}


class _damaged:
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
    g = f[_round_name(index)]
    arrays = {field: g[ds][()] for ds, (field, _) in _ROUND_ARRAYS.items()}
    cost, events, draws, extras = _read_execution(g)
    return RoundRecord(index=index, cost=cost, events=events, draws=draws, extras=extras, **arrays,
                       **_read_joints(g, _ROUND_JOINTS))


def _read_evaluations(f: h5py.File) -> dict[str, FinalRecord]:
    return {name: _read_final(g) for name, g in f.get("evaluations", {}).items()}


def _read_execution(g: h5py.Group) -> tuple[dict[str, float], tuple[tuple[str, float], ...], dict[str, float],
                                             dict[str, np.ndarray]]:
    cost = _read_cost(g)
    names = g["events/name"].asstr()[()]
    times = g["events/time_s"][()]
    events = tuple((str(n), float(t)) for n, t in zip(names, times))
    draws = {k: float(v) for k, v in g["draws"].attrs.items()}
    return cost, events, draws, _read_arrays(g["extras"])


def _read_cost(g: h5py.Group) -> dict[str, float]:
    cost = {"total": float(g.attrs["cost"])}
    cost.update({k[5:]: float(v) for k, v in g.attrs.items() if k.startswith("cost_")})
    return cost


def _read_final(g: h5py.Group) -> FinalRecord:
    cost, events, draws, extras = _read_execution(g)
    return FinalRecord(xi=g["xi"][()], stiffness=g["stiffness"][()], cost=cost, events=events, draws=draws,
                       extras=extras, **_read_joints(g, _FINAL_JOINTS))


def _read_joints(g: h5py.Group, names: tuple[str, ...]) -> dict[str, np.ndarray | None]:
    return {name: g[name][()] if name in g else None for name in names}


# ----------------------------------------------------------------------------------------------------- tables

_ID_COLUMNS = ["file", "task", "learner", "variant", "seed"]


def _evaluated_groups(f: h5py.File) -> Iterable[tuple[int, str, h5py.Group]]:
    """(round, label, group) for every execution with a cost: rounds, then ``final`` and ``evaluations/*``.

    The final evaluations get ``round = n_rounds``: the policy after all ``n_rounds`` updates, just as the
    ξ_nc of round ``i`` executes the policy after ``i`` updates.
    """
    n_rounds = int(f.attrs["n_rounds"])
    for i in range(n_rounds):
        yield i, _round_name(i), f[_round_name(i)]
    if "final" in f:
        yield n_rounds, "final", f["final"]
    for name, g in f.get("evaluations", {}).items():
        yield n_rounds, f"evaluations/{name}", g


def _table(paths: Iterable[str | os.PathLike] | str | os.PathLike, kind: str) -> list[tuple[Any, ...]]:
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    rows: list[tuple[Any, ...]] = []
    for path in paths:
        try:
            st = os.stat(path)
        except OSError:
            open_run(path).close()  # raises the one-line error for a missing or unreadable file
            raise
        rows.extend(_file_rows(str(path), kind, st.st_mtime_ns, st.st_size, st.st_ino))
    return rows


#: How :func:`_file_rows` turns an evaluated execution's group into the value columns of its rows.
_ROW_VALUES = {"costs": lambda g: list(_read_cost(g).items()), "rounds": lambda g: [(float(g.attrs["cost"]),)]}


@functools.lru_cache(maxsize=4096)
def _file_rows(path: str, kind: str, *identity: int) -> tuple[tuple[Any, ...], ...]:
    # The analysis builds several tables from the same files (figures, tables, claims); reading each file once
    # saves seconds on a thesis-sized sweep. ``identity`` (mtime, size, inode) makes a rewritten file read again.
    with open_run(path) as f, _damaged(path):
        ident = (path, str(f.attrs["task"]), str(f.attrs["learner"]), str(f.attrs["variant"]), int(f.attrs["seed"]))
        return tuple((*ident, rnd, label, *values) for rnd, label, g in _evaluated_groups(f)
                     for values in _ROW_VALUES[kind](g))


def costs_table(paths: Iterable[str | os.PathLike] | str | os.PathLike) -> pd.DataFrame:
    """Tidy cost table: one row per (file, evaluated execution, cost component).

    Parameters
    ----------
    paths : path or iterable of paths
        Run files.

    Returns
    -------
    pandas.DataFrame
        Columns ``file, task, learner, variant, seed, round, label, component, value``. ``label`` is the
        HDF5 group (``round_000``, ..., ``final``, ``evaluations/<name>``); ``round`` is the number of updates
        before the execution (``n_rounds`` for the final ones); ``component`` is ``total`` or a component
        name (``c_y``, ...), ``value`` the dimensionless cost.
    """
    rows = _table(paths, "costs")
    columns = [*_ID_COLUMNS, "round", "label", "component", "value"]
    return _typed(pd.DataFrame(rows, columns=columns))


def rounds_table(paths: Iterable[str | os.PathLike] | str | os.PathLike) -> pd.DataFrame:
    """One row per evaluated execution (rounds, ``final``, ``evaluations/<name>``) with its total cost.

    Returns
    -------
    pandas.DataFrame
        Columns ``file, task, learner, variant, seed, round, label, cost``; see :func:`costs_table`.
    """
    rows = _table(paths, "rounds")
    return _typed(pd.DataFrame(rows, columns=[*_ID_COLUMNS, "round", "label", "cost"]))


def _typed(df: pd.DataFrame) -> pd.DataFrame:
    return df.astype({"seed": "int64", "round": "int64"})


def summary(path: str | os.PathLike) -> str:
    """A few lines for ``pastil inspect``: identity, provenance, rounds and costs, final cost, events."""
    run = read_run(path)
    with open_run(path) as f:
        a = f.attrs
        made = f"{a.get('created_utc', '?')}, pastil {a.get('pastil_version', '?')}, " \
               f"commit {str(a.get('git_commit', '?'))[:10]}, schema {int(a['schema_version'])}"
    n = run.t_s.shape[0]
    rate = f"{(n - 1) / (run.t_s[-1] - run.t_s[0]):.0f} Hz" if n > 1 and run.t_s[-1] > run.t_s[0] else "?"
    lines = [
        str(path),
        f"  run          {run.task} / {run.learner} / {run.variant}, seed {run.seed}",
        f"  profile      {run.config.get('profile', 'default')}; settings not at their defaults: "
        + (", ".join(f"{k}={v}" for k, v in changed_settings(run).items()) or "none"),
        f"  written      {made}",
        f"  samples      {n} per execution at {rate}, {run.features.shape[1]} features",
        f"  rounds       {len(run.rounds)}; cost of xi_nc per round: "
        + (" ".join(f"{r.cost['total']:.4g}" for r in run.rounds) or "-"),
    ]
    if run.final is not None:
        lines.append(f"  final        {_cost_text(run.final.cost)}")
        lines.append(f"  events       {_events_text(run.final.events)} (final execution)")
    for name, rec in run.evaluations.items():
        lines.append(f"  {name:<12} {_cost_text(rec.cost)}")
    limits = [(r.index, kind, r.extras[f"limits_{kind}"]) for r in run.rounds for kind in ("nc", "corr")
              if f"limits_{kind}" in r.extras]
    if limits:
        beyond = [f"{i}{'c' if kind == 'corr' else ''}" for i, kind, lim in limits if lim[0] > 1.0]
        worst = max(lim[0] for _, _, lim in limits)
        lines.append(f"  limits       largest joint speed {worst:.2f}x the rated limit; beyond it in "
                     + (f"{len(beyond)} of {len(limits)} executions (rounds {' '.join(beyond)}; c = corrected)"
                        if beyond else "no execution"))
    return "\n".join(lines)


def summary_data(path: str | os.PathLike) -> dict[str, Any]:
    """The facts of :func:`summary` as a JSON-able dict (``pastil inspect --json``)."""
    run = read_run(path)
    with open_run(path) as f:
        written = {k: (f.attrs[k].item() if hasattr(f.attrs[k], "item") else str(f.attrs[k]))
                   for k in ("created_utc", "pastil_version", "git_commit", "schema_version") if k in f.attrs}

    def execution(rec: FinalRecord) -> dict[str, Any]:
        return {"cost": rec.cost, "events": [[name, t] for name, t in rec.events]}

    return {"path": str(path), "kind": "run", "task": run.task, "learner": run.learner, "variant": run.variant,
            "seed": run.seed, "profile": run.config.get("profile", "default"),
            "changed_settings": changed_settings(run), "written": written, "samples": int(run.t_s.shape[0]),
            "rounds": [{"index": r.index, "cost": r.cost} for r in run.rounds],
            "final": execution(run.final) if run.final is not None else None,
            "evaluations": {name: execution(rec) for name, rec in run.evaluations.items()}}


def folder_summary_data(folder: str | os.PathLike) -> dict[str, Any]:
    """``pastil inspect DIR --json`` of a folder of run files that is not a sweep: the ``*.h5`` directly in it.

    Returns
    -------
    dict
        ``runs`` (how many complete run files), ``groups`` (per task, learner and variant: the seeds and the mean
        final cost) and ``skipped`` (file -> why it is not a complete run file).

    Raises
    ------
    pastil.errors.DataFileError
        The folder holds no ``.h5`` file at all.
    """
    runs, skipped = [], {}
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            open_run(path).close()
            runs.append(path)
        except DataFileError as exc:
            skipped[str(path)] = str(exc)
    if not runs and not skipped:
        raise DataFileError(f"{folder}: no run files (*.h5) and no sweep manifest")
    groups = []
    if runs:
        table = costs_table(runs)
        final = table[(table["label"] == "final") & (table["component"] == "total")]
        for (task, learner, variant), g in table.groupby(["task", "learner", "variant"], sort=False):
            costs = final[(final["task"] == task) & (final["learner"] == learner) & (final["variant"] == variant)]
            groups.append({"task": task, "learner": learner, "variant": variant,
                           "seeds": sorted(int(s) for s in g["seed"].unique()),
                           "mean_final_cost": float(costs["value"].mean()) if len(costs) else None})
    return {"path": str(folder), "kind": "folder", "runs": len(runs), "groups": groups, "skipped": skipped}


def folder_summary(folder: str | os.PathLike) -> str:
    """A few lines for ``pastil inspect DIR`` of a folder of run files that is not a sweep."""
    data = folder_summary_data(folder)
    lines = [str(folder), f"  runs         {data['runs']} complete run files"
             + (f", {len(data['skipped'])} other .h5 files" if data["skipped"] else "")]
    if data["groups"]:
        lines.append("  per task / learner / variant: seeds, mean final cost")
        for g in data["groups"]:
            cost = "-" if g["mean_final_cost"] is None else f"{g['mean_final_cost']:.4g}"
            lines.append(f"    {g['task']} / {g['learner']} / {g['variant']}: {_seeds_text(g['seeds'])}, {cost}")
    lines += [f"  skipped      {reason}" for reason in data["skipped"].values()]
    return "\n".join(lines)


def _seeds_text(seeds: list[int]) -> str:
    """``[0, 1, 2, 5]`` -> ``"0-2,5"``, the syntax of every ``--seeds``."""
    parts: list[str] = []
    for seed in seeds:
        if parts and int(parts[-1].rpartition("-")[2]) == seed - 1:
            parts[-1] = f"{parts[-1].partition('-')[0]}-{seed}"
        else:
            parts.append(str(seed))
    return ",".join(parts)


def changed_settings(run: RunRecord, profile: str = "default") -> dict[str, Any]:
    """The settings of a run (dotted keys) that differ from ``profile``'s configuration of its task, learner and
    variant, with their values. A key missing from an older file has its default."""
    return _departures(run.task, run.learner, run.variant, run.config, profile)


@functools.lru_cache(maxsize=None)
def _resolved_defaults(task: str, learner: str, variant: str, profile: str) -> tuple[tuple[str, Any], ...]:
    from pastil.config.run_config import resolve_config  # imports this module's readers' users: pastil.tasks, learners

    return tuple(_flat(cfgmod.to_dict(resolve_config(task, learner, variant, profile=profile))).items())


def _flat(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        out |= _flat(v, f"{prefix}{k}.") if isinstance(v, Mapping) else {f"{prefix}{k}": v}
    return out


def same_config(stored: Mapping[str, Any], wanted: Mapping[str, Any], task: str, learner: str) -> bool:
    """Whether a run file's stored ``config`` is the configuration ``wanted`` (both as JSON gives them back).

    A setting added to pastil after the file was written is missing from it; the file was made with that setting's
    default (a new setting's default keeps the behaviour from before it existed), so a missing key reads as its
    default for ``task`` and ``learner``, and a sweep or an attribution extended by a later pastil keeps its runs.
    """
    mine, theirs = _flat(stored), _flat(wanted)  # to_dict's values are JSON's: lists, not tuples
    defaults = dict(_resolved_defaults(task, learner, "default", "default"))
    return {k: mine.get(k, defaults.get(k)) for k in theirs} == theirs and mine.keys() <= theirs.keys()


def _departures(task: str, learner: str, variant: str, config: Mapping[str, Any], profile: str) -> dict[str, Any]:
    mine = _flat(config)
    return {k: mine[k] for k, v in _resolved_defaults(task, learner, variant, profile)
            if k in mine and mine[k] != v and k != "profile"}


@dataclass(frozen=True)
class RunConfiguration:
    """Which configuration a run file belongs to: its identity, its profile and what departs from that profile.

    Attributes
    ----------
    path : str
        The file.
    task, learner, variant : str
        Its cell.
    seed : int
        Its seed.
    profile : str
        The profile it was resolved under.
    settings : dict
        Dotted key -> value of every setting that differs from ``profile``'s configuration of its cell: what
        ``--set``, ``--rounds``, a TOML file or an attribution factor changed.
    """

    path: str
    task: str
    learner: str
    variant: str
    seed: int
    profile: str
    settings: dict[str, Any]


def read_configuration(path: str | os.PathLike) -> RunConfiguration:
    """The configuration of one run file, from its attributes alone (no array is read).

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`open_run`.
    """
    with open_run(path) as f, _damaged(path):
        a = f.attrs
        task, learner, variant = str(a["task"]), str(a["learner"]), str(a["variant"])
        config = json.loads(a["config"])
        seed = int(a["seed"])
    profile = str(config.get("profile", "default"))
    try:
        settings = _departures(task, learner, variant, config, profile)
    except ValueError as exc:  # a plugin's task or learner that is not installed here
        raise DataFileError(f"{path}: {exc}") from None
    return RunConfiguration(str(path), task, learner, variant, seed, profile, settings)


#: How far files must agree, from the widest scope to the narrowest: (scope, what groups the files, which settings
#: must be equal within a group). A learner's own rates (``learner.*``) differ between learners by design (and
#: between the attribution's rate configurations), a task's settings between tasks.
_SCOPES = (
    ("every task", lambda c: (), lambda key: not key.startswith(("learner.", "task."))),
    ("one task", lambda c: (c.task,), lambda key: not key.startswith("learner.")),
    ("one cell", lambda c: (c.task, c.learner, c.variant), lambda key: True),
)


def check_one_configuration(paths: Iterable[str | os.PathLike]) -> list[RunConfiguration]:
    """Refuse run files that mix configurations or repeat a seed; what every table, figure and claim reads.

    Files of one experiment share a profile and every setting their user chose. Within one cell (task, learner,
    variant) every setting must agree; between learners of a task all but the learners' own rates
    (``learner.*``); between tasks all but those and the tasks' own settings (``task.*``). Two files of one cell
    and seed are a duplicate, never averaged.

    Returns
    -------
    list of RunConfiguration
        The files' configurations, in the order given.

    Raises
    ------
    pastil.errors.DataFileError
        One line naming the duplicate seed's two files, or the settings that differ with an example file of each.
    """
    configurations = [read_configuration(p) for p in paths]
    seen: dict[tuple[str, str, str, int], str] = {}
    for c in configurations:
        identity = (c.task, c.learner, c.variant, c.seed)
        if identity in seen:
            raise DataFileError(f"{seen[identity]} and {c.path} are both {'/'.join(identity[:3])} seed {c.seed}: "
                                "one file per configuration and seed (pass one experiment's folder)")
        seen[identity] = c.path
    for scope, group_of, compared in _SCOPES:
        groups: dict[tuple[str, ...], list[RunConfiguration]] = {}
        for c in configurations:
            groups.setdefault(group_of(c), []).append(c)
        for members in groups.values():
            first = members[0]
            for other in members[1:]:
                differing = _differing(first, other, compared)
                if differing:
                    keys = ", ".join(f"{k} {a} vs {b}" for k, a, b in differing[:3])
                    raise DataFileError(
                        f"run files of two configurations ({scope} must share its settings): {keys}"
                        f"{', ...' if len(differing) > 3 else ''} ({first.path} vs {other.path}); draw each "
                        "configuration from its own folder")
    return configurations


def _differing(a: RunConfiguration, b: RunConfiguration, compared) -> list[tuple[str, Any, Any]]:
    """(key, value in a, value in b) of the compared settings, the profile first; an unchanged setting reads as
    ``default``."""
    out = [("profile", a.profile, b.profile)] if a.profile != b.profile else []
    for key in sorted(k for k in a.settings.keys() | b.settings.keys() if compared(k)):
        va, vb = a.settings.get(key, "default"), b.settings.get(key, "default")
        if va != vb:
            out.append((key, va, vb))
    return out


def _cost_text(cost: Mapping[str, float]) -> str:
    parts = ", ".join(f"{k} {v:.4g}" for k, v in cost.items() if k != "total")
    return f"cost {cost['total']:.4g}" + (f" ({parts})" if parts else "")


def _events_text(events) -> str:
    return ", ".join(f"{name} at {t:.2f} s" for name, t in events) or "none"
