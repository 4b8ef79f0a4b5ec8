"""Writing a :class:`~pastil.records.RunRecord` into the layout of :mod:`pastil.io.schema`, atomically.

Arrays are stored bit-for-bit (gzip + shuffle + Fletcher-32, lossless), so a read gives back exactly what the run
produced.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Iterable, Mapping

import h5py
import numpy as np

from pastil.io.provenance import atomic_h5, stamp
from pastil.io.schema import (
    BODY_SUFFIX,
    FINAL_ARRAYS,
    FINAL_JOINTS,
    FINAL_REFERENCE,
    JOINT_UNITS,
    KIND,
    LIMITS,
    ROUND_ARRAYS,
    ROUND_JOINTS,
    ROUND_SUFFIXES,
    SCHEMA_VERSION,
    WHOLE_CHUNK_BYTES,
    round_name,
)
from pastil.records import ExecutionRecord, RunRecord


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
            for ds_name, (where, units) in ROUND_ARRAYS.items():
                ds = _array(g, ds_name, _at(rnd, where), units)
                if ds_name in ("segment", "prev_segment"):
                    ds.attrs["code_names"] = _str_array(record.segment_names)
            _joints(g, rnd, ROUND_JOINTS)
            # the round's cost, events and draws are its ξ_nc's
            extras = {}
            for part, suffix in ROUND_SUFFIXES.items():
                extras |= _extras(getattr(rnd, part), suffix)
            _execution(g, rnd.nc.cost, rnd.nc.events, rnd.nc.draws, extras)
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


def _at(record, where: str):
    """The value at ``where`` (``"nc.pose"``, ``"w_k"``: :data:`pastil.io.schema.ROUND_ARRAYS`) in ``record``."""
    return functools.reduce(getattr, where.split("."), record)


def _joints(g: h5py.Group, rec, names: Mapping[str, str]) -> None:
    for name, where in names.items():
        if _at(rec, where) is not None:
            _array(g, name, _at(rec, where), JOINT_UNITS)


def _extras(ex: ExecutionRecord, suffix: str) -> dict[str, np.ndarray]:
    """An execution's moving bodies and limits as the ``extras`` of :mod:`pastil.io.schema` name them."""
    extras = {f"{name}{BODY_SUFFIX}{suffix}": xyz for name, xyz in ex.bodies.items()}
    return extras | ({} if ex.limits is None else {f"{LIMITS}{suffix}": ex.limits})


def _final(g: h5py.Group, rec: ExecutionRecord) -> None:
    for ds_name, (field, units) in FINAL_ARRAYS.items():
        _array(g, ds_name, getattr(rec, field), units)
    _joints(g, rec, FINAL_JOINTS)
    reference = {} if rec.reference is None else {FINAL_REFERENCE: rec.reference}
    _execution(g, rec.cost, rec.events, rec.draws, _extras(rec, "") | reference)
