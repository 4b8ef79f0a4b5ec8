"""One BLAS thread in pastil's own processes, without touching the environment of a program that imports pastil.

The math here is thousands of tiny matrix products; BLAS worker threads only add contention (measured 10x slower
on a shared 2-core machine), and sweeps parallelise over processes instead. A BLAS library reads its thread count
from the environment once, when numpy loads it, so the setting must be in place before that: the command line sets
it for itself at start, and a sweep for the worker processes it starts. A user's explicit setting always wins.

This module imports nothing but the standard library, so that it can run before numpy loads.
"""

from __future__ import annotations

import contextlib
import os
from typing import Iterator

__all__ = ["BLAS_THREAD_VARIABLES", "limit_blas_threads", "one_blas_thread_for_children"]

#: The environment variables OpenBLAS, MKL and OpenMP read their thread count from.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")


def limit_blas_threads() -> None:
    """One BLAS thread in this process and the processes it starts, where the user has not chosen otherwise.

    Only the command line calls this (its process is pastil's own); it works only before numpy is imported.
    """
    for var in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(var, "1")


@contextlib.contextmanager
def one_blas_thread_for_children() -> Iterator[None]:
    """Inside the block, processes started (a sweep's worker pool) inherit one BLAS thread each, where the user
    has not chosen otherwise; the environment is restored afterwards.

    The setting must reach a worker before it imports numpy, which unpickling its first task already does, so it
    travels in the environment the worker starts with rather than in its initializer.
    """
    unset = [var for var in BLAS_THREAD_VARIABLES if var not in os.environ]
    for var in unset:
        os.environ[var] = "1"
    try:
        yield
    finally:
        for var in unset:
            os.environ.pop(var, None)
