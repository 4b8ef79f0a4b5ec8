"""Where the runs of a sweep execute: a local process pool or a Dask cluster, both as ``concurrent.futures``.

Workers only compute: :func:`run_one` returns the :class:`~pastil.records.RunRecord` (or the reason it failed)
and the driver writes every file, so an HDF5 file is never written by two processes. Every PyBullet world is
built and destroyed inside one execution (``pastil.sim.world.World``), so each worker has its own DIRECT client.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import logging
import math
import multiprocessing
import os
import resource
import signal
import socket
import threading
import time
from dataclasses import dataclass
from typing import Any, Iterator

from pastil._util.threads import one_blas_thread_for_children
from pastil.errors import ConfigError, PastilError, one_line_warnings
from pastil.experiments.sweep.grid import RunSpec

__all__ = ["Outcome", "Backend", "run_one", "open_backend", "INSTALL_HINT"]

INSTALL_HINT = "pip install 'pastil[cluster]'"


@dataclass(frozen=True)
class Outcome:
    """What a worker sends back for one run: the record, or the reason it failed, and what it cost.

    Attributes
    ----------
    record : RunRecord or None
        None when the run failed.
    reason : str
        Empty on success; otherwise the error's class and message (e.g. the unstable round and time).
    wall_s : float
        Wall time of the run in the worker.
    peak_rss_mb : float
        Peak resident memory of the worker process so far (``getrusage``), in MB.
    worker : str
        ``host:pid`` of the worker.
    """

    key: str
    record: Any
    reason: str
    wall_s: float
    peak_rss_mb: float
    worker: str


def run_one(spec: RunSpec) -> Outcome:
    """Run one spec of a sweep (in a worker); an error of the run becomes a failed :class:`Outcome`."""
    from pastil.run import run_experiment

    start = time.perf_counter()
    record, reason = None, ""
    try:
        record = run_experiment(spec.task, spec.learner, spec.cfg, spec.seed, variant=spec.variant)
    except Exception as exc:  # a failed run is data for the summary, never the end of the sweep
        reason = f"{type(exc).__name__}: {exc}"
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux
    return Outcome(spec.key, record, reason, time.perf_counter() - start, peak_mb,
                   f"{socket.gethostname()}:{os.getpid()}")


def _init_local_worker(parent_pid: int) -> None:
    # Ctrl-C is the driver's to handle (it cancels and stops the pool); a worker whose driver died (kill -9)
    # exits instead of computing results nobody will read.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    one_line_warnings()
    os.environ.setdefault("MPLBACKEND", "Agg")  # a worker draws only into files (a study's figures), never a window

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """A batch system's SIGTERM stops the work (a sweep, the studies) as cleanly as Ctrl-C."""
    def handler(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class Backend:
    """An executor and how to submit a run to it, stop it at once, and describe it."""

    def __init__(self, executor: concurrent.futures.Executor, description: str, *, dask: bool = False):
        self.executor = executor
        self.description = description
        self.dask = dask

    def submit(self, spec: RunSpec) -> concurrent.futures.Future:
        if self.dask:
            # the key names the run exactly (config hash included), so Dask's de-duplication never merges two runs
            return self.executor.submit(run_one, spec, key=spec.key)
        return self.executor.submit(run_one, spec)

    def stop_now(self) -> None:
        """Cancel pending runs and stop running ones (after Ctrl-C); their results are not wanted."""
        if self.dask:
            self.executor.shutdown(wait=False)  # cancels its futures on the cluster
            return
        # ProcessPoolExecutor lets running tasks finish before its workers exit; terminate them instead. Take the
        # processes first: shutdown() drops the executor's reference to them.
        processes = list((getattr(self.executor, "_processes", None) or {}).values())
        self.executor.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            proc.terminate()


def check_workers(workers: int | None) -> int:
    """The number of local worker processes that ``workers`` asks for: 0 or None, one per core; a negative number or
    a non-integer is refused."""
    if isinstance(workers, bool) or (workers is not None and (int(workers) != workers or workers < 0)):
        raise ConfigError(f"workers must be an integer >= 0 (0: one per core), got {workers!r}")
    return int(workers) if workers else os.cpu_count() or 1


def check_timeout(timeout_s: float) -> float:
    """Refuse a scheduler timeout that is not a finite number of seconds > 0; return it."""
    if not 0.0 < float(timeout_s) < math.inf:
        raise ConfigError(f"the scheduler timeout must be a finite number of seconds > 0, got {timeout_s!r}")
    return float(timeout_s)


@contextlib.contextmanager
def open_backend(workers: int | None = None, scheduler: str | None = None, *,
                 timeout_s: float = 5.0) -> Iterator[Backend]:
    """The executor of a sweep.

    Parameters
    ----------
    workers : int, optional
        Local processes (default: one per core); with ``scheduler="local"`` the LocalCluster's workers.
    scheduler : str, optional
        None for a local process pool; ``"local"`` for an embedded Dask ``LocalCluster`` (processes, one thread
        each, TLS with throw-away certificates); otherwise a Dask scheduler address (``tls://host:8786``, the
        client's certificates from the Dask configuration: :func:`pastil.experiments.sweep.scheduler.connect`).
    timeout_s : float
        How long to try to reach a remote scheduler.

    Raises
    ------
    pastil.errors.PastilError
        Dask is not installed (the message says how to install it), or the scheduler does not answer or refuses
        the client's certificate.
    """
    workers = check_workers(workers)
    if scheduler is None:
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_local_worker, initargs=(os.getpid(),))
        try:
            with one_blas_thread_for_children():  # the pool starts its workers as runs are submitted
                yield Backend(pool, f"{workers} local worker process{'es' if workers > 1 else ''}")
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        return
    try:
        from distributed import Client, LocalCluster

        from pastil.experiments.sweep.scheduler import connect, temporary_security
    except ImportError:
        raise PastilError(f"--scheduler needs Dask distributed, which is not installed: {INSTALL_HINT}") from None
    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            stack.enter_context(one_blas_thread_for_children())
            cluster = stack.enter_context(LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                       dashboard_address=None, silence_logs=logging.ERROR,
                                                       security=temporary_security()))
            client = stack.enter_context(Client(cluster))
            description = f"a Dask LocalCluster of {workers} worker process{'es' if workers > 1 else ''}"
        else:
            client = stack.enter_context(connect(scheduler, timeout_s))
            n = sum(client.nthreads().values())
            description = f"the Dask scheduler at {scheduler} ({n} worker thread{'s' if n != 1 else ''} now)"
        executor = client.get_executor()
        try:
            yield Backend(executor, description, dask=True)
        finally:
            executor.shutdown(wait=False)
