"""Tidy pandas tables over many run files: one row per evaluated execution (and cost component), each file read
once."""

from __future__ import annotations

import functools
import os
from typing import Any, Iterable

import h5py
import pandas as pd

from pastil.io.readers import damaged, open_run, read_cost
from pastil.io.schema import round_name

_ID_COLUMNS = ["file", "task", "learner", "variant", "seed"]


def _evaluated_groups(f: h5py.File) -> Iterable[tuple[int, str, h5py.Group]]:
    """(round, label, group) for every execution with a cost: rounds, then ``final`` and ``evaluations/*``.

    The final evaluations get ``round = n_rounds``: the policy after all ``n_rounds`` updates, just as the
    ξ_nc of round ``i`` executes the policy after ``i`` updates.
    """
    n_rounds = int(f.attrs["n_rounds"])
    for i in range(n_rounds):
        yield i, round_name(i), f[round_name(i)]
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
_ROW_VALUES = {"costs": lambda g: list(read_cost(g).items()), "rounds": lambda g: [(float(g.attrs["cost"]),)]}


@functools.lru_cache(maxsize=4096)
def _file_rows(path: str, kind: str, *identity: int) -> tuple[tuple[Any, ...], ...]:
    # The analysis builds several tables from the same files (figures, tables, claims); reading each file once
    # saves seconds on a thesis-sized sweep. ``identity`` (mtime, size, inode) makes a rewritten file read again.
    with open_run(path) as f, damaged(path):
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
