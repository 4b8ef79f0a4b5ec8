"""The driver of a sweep: decide what to run, submit it, write each result as it arrives, keep the manifest.

Layout of a sweep directory ``DIR``: ``DIR/manifest.json``, ``DIR/failures.csv`` (only while some run has
failed), ``DIR/runs/<task>_<learner>_<variant>_seed<NNN>.h5`` (:func:`pastil.run.run_file_name`).

Resume rule: a run is skipped when its file opens with :func:`pastil.dataset.open_run` (complete, ours, a schema
we read) and holds this run's seed, variant and resolved configuration; a missing, partial or truncated file is
redone; a complete file of another configuration is overwritten only with ``force``.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import os
import resource
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

import h5py

from pastil._util.folder_lock import folder_lock
from pastil._util.writing import remove_stale_partials
from pastil.dataset import open_run, same_config, write_run
from pastil.errors import DataFileError, PastilError, WriteError
from pastil.experiments.sweep.executor import (
    Outcome,
    check_timeout,
    check_workers,
    open_backend,
    sigterm_as_interrupt,
)
from pastil.experiments.sweep.grid import Grid, RunSpec, resolve_runs
from pastil.io import manifest as mf

__all__ = ["Summary", "Progress", "run_sweep", "RUNS"]

#: Subfolder of the sweep directory holding the run files.
RUNS = "runs"


@dataclass
class Summary:
    """What a sweep did: counts, where the files are, the failures (file, reason), whether it was interrupted."""

    out: Path
    total: int
    done: int = 0
    skipped: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    pending: int = 0
    interrupted: bool = False
    wall_s: float = 0.0
    backend: str = "no worker (nothing to run)"
    peak_worker_rss_mb: float = 0.0
    driver_peak_rss_mb: float = 0.0

    def lines(self) -> list[str]:
        head = (f"sweep {'interrupted' if self.interrupted else 'finished'} in {_duration(self.wall_s)} on "
                f"{self.backend}: {self.done} done, {self.skipped} skipped (already complete), "
                f"{len(self.failed)} failed" + (f", {self.pending} not run" if self.pending else "")
                + f" of {self.total}")
        out = [head, f"run files: {self.out / RUNS}; manifest: {self.out / mf.MANIFEST}"]
        if self.peak_worker_rss_mb:
            out.append(f"peak memory: {self.peak_worker_rss_mb:.0f} MB per worker, {self.driver_peak_rss_mb:.0f} MB "
                       "in the driver")
        if self.failed:
            out.append(f"failures ({self.out / mf.FAILURES}):")
            out += [f"  {name}: {reason}" for name, reason in self.failed]
        return out


def _duration(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    return f"{seconds // 3600}h{seconds // 60 % 60:02d}m" if seconds >= 3600 else \
        f"{seconds // 60}m{seconds % 60:02d}s"


class Progress:
    """A progress bar over a sweep's runs (:func:`pastil._util.progress.bar`), advanced by their executions, so that its
    time left weighs a Reuse run (31 executions) more than a Push run (21)."""

    def __init__(self, total_executions: int, n_runs: int):
        from pastil._util.progress import bar

        self.n_runs, self.done_runs, self.failed = n_runs, 0, 0
        self.bar = bar(total_executions, f"{n_runs} runs", "execution")

    def __call__(self, spec: RunSpec, outcome: Outcome | None) -> None:
        self.done_runs += 1
        self.failed += outcome is None or bool(outcome.reason)
        self.bar.set_postfix_str(f"{self.done_runs}/{self.n_runs} runs, {self.failed} failed, last {spec.file_name}",
                                 refresh=False)
        self.bar.update(spec.executions)

    def close(self) -> None:
        self.bar.close()


def _file_state(path: Path, spec: RunSpec) -> str:
    """``"complete"`` (this run's file), ``"redo"`` (missing, partial, truncated) or ``"other"`` (a complete file
    that is not this run's: another configuration, not ours, a newer schema)."""
    if not path.exists():
        return "redo"
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") == "pastil" and not bool(f.attrs.get("complete", False)):
                return "redo"
    except OSError:
        return "redo"  # truncated, or still marked open by a writer that was killed
    try:
        with open_run(path) as f:
            same = (same_config(json.loads(f.attrs["config"]), spec.stored_config, spec.task, spec.learner)
                    and int(f.attrs["seed"]) == spec.seed and str(f.attrs["variant"]) == spec.variant)
    except (DataFileError, KeyError, ValueError):
        return "other"
    return "complete" if same else "other"


@contextlib.contextmanager
def _stopped_by_write_errors(out: Path, entries: list[dict]) -> Iterator[None]:
    """A file that cannot be written ends the sweep (no write failure clears by itself: a full disk, a read-only
    folder, a quota, an I/O error), its error saying that every complete run is kept and a rerun resumes."""
    try:
        yield
    except WriteError as exc:
        complete = sum(e["status"] == mf.DONE for e in entries)
        raise exc.keeping(f"{complete} complete run{'s are' if complete != 1 else ' is'} kept in {out / RUNS}; "
                          "free space and rerun to resume") from None


def run_sweep(grid: Grid, out: str | os.PathLike, *, workers: int | None = None, scheduler: str | None = None,
              scheduler_timeout_s: float = 5.0, force: bool = False,
              progress: Callable[[int, int], Progress] | None = Progress) -> Summary:
    """Run every run of ``grid`` not yet complete in ``out``, writing each file as its result arrives.

    Parameters
    ----------
    grid : Grid
        The sweep (overrides already applied, see :meth:`Grid.with_overrides`).
    out : path
        The sweep directory (see the module docstring for its layout).
    workers, scheduler, scheduler_timeout_s
        Where the runs execute, see :func:`pastil.experiments.sweep.executor.open_backend`.
    force : bool
        Accept a directory holding another sweep's manifest (replaced), and overwrite complete run files of
        another configuration.
    progress : callable, optional
        ``progress(total_executions, n_runs)`` returning a per-run callback with ``close()``; None for silence.

    Returns
    -------
    Summary
        ``interrupted`` is True after Ctrl-C or SIGTERM: finished runs are written, the rest left pending.

    Raises
    ------
    pastil.errors.PastilError
        Bad grid, another sweep's manifest without ``force``, a busy directory, an unreachable scheduler.
    pastil.errors.WriteError
        A file could not be written: the sweep stopped there, every complete run kept, the manifest the last one
        written, the run that could not be written rescued (the message says where).
    """
    start = time.perf_counter()
    check_workers(workers)  # bad values fail before the sweep directory is touched
    check_timeout(scheduler_timeout_s)
    out = Path(out)
    runs = resolve_runs(grid)
    entries = [{"file": f"{RUNS}/{s.file_name}", "task": s.task, "learner": s.learner, "variant": s.variant,
                "seed": s.seed, "rounds": s.cfg.rounds, "config_hash": s.config_hash, "key": s.key,
                "status": mf.PENDING, "reason": ""} for s in runs]
    manifest = mf.new(grid.to_dict(), entries)
    out.mkdir(parents=True, exist_ok=True)
    (out / RUNS).mkdir(exist_ok=True)
    with folder_lock(out, "sweep"), sigterm_as_interrupt(), _stopped_by_write_errors(out, entries):
        old = mf.load(out)
        # A sweep is its grid as written (blocks, seeds, settings); the hash of its resolved configurations is not
        # its identity: a later pastil with one more setting resolves the same grid to other hashes, and its runs
        # are still this sweep's where their files say so (same_config reads a missing setting as its default).
        if old is not None and old["grid"] != manifest["grid"] and not force:
            raise PastilError(f"{out} holds another sweep (grid {old['grid_hash']}, this one {manifest['grid_hash']}); "
                              "use another --out, or --force to replace its manifest")
        if old is not None and old["grid"] == manifest["grid"]:
            manifest["created_utc"] = old["created_utc"]
        for folder in (out / RUNS, out):
            remove_stale_partials(folder)  # temporary files of a killed driver
        measured = {r["file"]: r for r in (old or {"runs": []})["runs"] if r["status"] == mf.DONE}
        summary = Summary(out=out, total=len(runs))
        todo, conflicts = [], []
        for spec, entry in zip(runs, entries):
            state = _file_state(out / entry["file"], spec)
            if state == "complete":
                entry.update({k: v for k, v in measured.get(entry["file"], {}).items() if k not in entry})
                entry["status"] = mf.DONE
                entry["size_bytes"] = (out / entry["file"]).stat().st_size
                summary.skipped += 1
            else:
                (conflicts if state == "other" else todo).append((spec, entry))
        if conflicts and not force:
            raise PastilError(f"{len(conflicts)} file(s) in {out / RUNS} are not this sweep's runs (e.g. "
                              f"{conflicts[0][1]['file']}: another configuration or not a pastil run); "
                              "use another --out, or --force to overwrite them")
        todo += conflicts
        mf.save(out, manifest)
        mf.write_failures(out, manifest)
        # longest first, so that the last runs to finish are short ones (a shorter tail on few workers)
        todo.sort(key=lambda item: -item[0].executions)
        if todo:
            _execute(todo, out, manifest, summary, workers, scheduler, scheduler_timeout_s, progress)
        summary.pending = sum(e["status"] == mf.PENDING for e in entries)
        summary.failed = [(e["file"], e["reason"]) for e in entries if e["status"] == mf.FAILED]
        mf.save(out, manifest)
        mf.write_failures(out, manifest)
    summary.wall_s = time.perf_counter() - start
    return summary


def _execute(todo, out, manifest, summary, workers, scheduler, timeout_s, progress) -> None:
    bar = progress(sum(s.executions for s, _ in todo), len(todo)) if progress else None
    with open_backend(workers, scheduler, timeout_s=timeout_s) as backend:
        summary.backend = backend.description
        pending = {backend.submit(spec): (spec, entry) for spec, entry in todo}
        try:
            for future in concurrent.futures.as_completed(pending):
                spec, entry = pending.pop(future)  # drop the future, and with it the record, once written
                try:
                    outcome = future.result()
                except Exception as exc:  # a lost worker or a broken pool: this run failed, the others go on
                    outcome = None
                    entry.update(status=mf.FAILED, reason=f"worker lost: {type(exc).__name__}: {exc}")
                else:
                    _store(outcome, out / entry["file"], entry)
                    summary.peak_worker_rss_mb = max(summary.peak_worker_rss_mb, outcome.peak_rss_mb)
                summary.done += entry["status"] == mf.DONE
                mf.save(out, manifest)
                if entry["status"] == mf.FAILED:
                    mf.write_failures(out, manifest)
                if bar:
                    bar(spec, outcome)
                del outcome
        except KeyboardInterrupt:
            summary.interrupted = True
            backend.stop_now()
        except WriteError:  # the runs still running would have nowhere to go
            backend.stop_now()
            raise
        finally:
            if bar:
                bar.close()
    summary.driver_peak_rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _store(outcome: Outcome, path: Path, entry: dict) -> None:
    """Write a worker's result (the driver is the only writer) and record it in the manifest entry."""
    entry.update(wall_s=round(outcome.wall_s, 3), peak_rss_mb=round(outcome.peak_rss_mb, 1), worker=outcome.worker)
    if outcome.reason:
        entry.update(status=mf.FAILED, reason=outcome.reason)
        return
    # force: a partial file or one of another configuration was found there, and this is the run's file now
    write_run(path, outcome.record, force=True)
    entry.update(status=mf.DONE, reason="", size_bytes=path.stat().st_size)
