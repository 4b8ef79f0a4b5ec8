"""Writing a :class:`~pastil.records.RunRecord` into the layout of :mod:`pastil.io.schema`, atomically.

Arrays are stored bit-for-bit (gzip + shuffle + Fletcher-32, lossless), so a read gives back exactly what the run
produced.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Mapping

import h5py
import numpy as np

from pastil.io.provenance import atomic_h5, stamp
from pastil.io.schema import (
    FINAL_ARRAYS,
    FINAL_JOINTS,
    JOINT_UNITS,
    KIND,
    ROUND_ARRAYS,
    ROUND_JOINTS,
    SCHEMA_VERSION,
    WHOLE_CHUNK_BYTES,
    round_name,
)
from pastil.records import FinalRecord, RoundRecord, RunRecord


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
    pastil.errors.WriteError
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
                _array(f, name, value, ROUND_ARRAYS[name[:-1]][1])
        _arrays(f.create_group("learner_state", track_order=True), record.learner_state)
        for rnd in record.rounds:
            g = f.create_group(round_name(rnd.index), track_order=True)
            g.attrs["index"] = np.int64(rnd.index)
            for ds_name, (field, units) in ROUND_ARRAYS.items():
                ds = _array(g, ds_name, getattr(rnd, field), units)
                if ds_name in ("segment", "prev_segment"):
                    ds.attrs["code_names"] = _str_array(record.segment_names)
            _joints(g, rnd, ROUND_JOINTS)
            _execution(g, rnd.cost, rnd.events, rnd.draws, rnd.extras)
        if record.final is not None:
            _final(f.create_group("final", track_order=True), record.final)
        if record.evaluations:
            ev = f.create_group("evaluations", track_order=True)
            for name, rec in record.evaluations.items():
                _final(ev.create_group(name, track_order=True), rec)
    return path


def _str_array(names: Iterable[str]) -> np.ndarray:
    return np.array(list(names), dtype=h5py.string_dtype())


def _array(g: h5py.Group, name: str, value: np.ndarray, units: str | None = None) -> h5py.Dataset:
    value = np.asarray(value)
    if value.ndim == 0 or value.size == 0:
        ds = g.create_dataset(name, data=value)
    else:
        chunks = value.shape if value.nbytes <= WHOLE_CHUNK_BYTES else True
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
    for ds_name, (field, units) in FINAL_ARRAYS.items():
        _array(g, ds_name, getattr(rec, field), units)
    _joints(g, rec, FINAL_JOINTS)
    _execution(g, rec.cost, rec.events, rec.draws, rec.extras)
