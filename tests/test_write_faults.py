"""A failing write never crashes pastil and never loses a result (issue 26): every file goes through one writer
(:mod:`pastil._util.writing`), whose failure at any step (the temporary file, its bytes, fsync, the rename) is one line
naming the file, the cause and what is kept, with a non-zero exit; a run, a study or a taught run that cannot be
written is in the rescue folder the line names, byte for byte the file an ordinary write makes; a sweep stops with
every complete run kept and a consistent manifest, and a rerun resumes. The faults are injected into the writer
(runs everywhere, no root needed); a real full disk (a small tmpfs) is tried where the test may mount one."""

from __future__ import annotations

import builtins
import contextlib
import dataclasses
import datetime as _dt
import errno
import fcntl
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

import pastil._util.writing as writing
import pastil.dataset
import pastil.experiments.sweep.driver
import pastil.experiments.sweep.executor
import pastil.io.provenance
import pastil.io.writer
import pastil.run
from pastil.cli import main
from pastil.dataset import read_run, write_run
from pastil.errors import WriteError
from pastil.experiments.sweep.executor import Backend, Outcome
from pastil.run import run_file_name
from test_dataset import synthetic_run

STEPS = ("open", "write", "fsync", "rename")
RUN_NAME = run_file_name("push", "ha-pastil", "default", 0)
GRID_TOML = """
[[block]]
tasks = ["push"]
learners = ["ha-pastil", "pastil", "position-only"]
seeds = [0]
rounds = 1
"""


class _Clock:
    """``datetime`` as :mod:`pastil.io.provenance` sees it, always at one time: the creation time is the one attribute
    two writes of a record differ in."""
    timezone = _dt.timezone

    class datetime:
        @staticmethod
        def now(tz=None):
            return _dt.datetime(2024, 1, 1, tzinfo=_dt.timezone.utc)


@pytest.fixture(autouse=True)
def same_stamp(monkeypatch, tmp_path):
    """A fixed creation time, and a rescue folder of the test's own."""
    monkeypatch.setattr(pastil.io.provenance, "_dt", _Clock)
    monkeypatch.setenv(writing.RESCUE_DIR_VARIABLE, str(tmp_path / "rescue"))


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    """The file of the quickest study, written as ``pastil study`` writes it."""
    from pastil.studies import run_study

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(pastil.io.provenance, "_dt", _Clock)
        return run_study("dmp-increments", tmp_path_factory.mktemp("study"))


def fail_writes(monkeypatch, under: Path, step: str, code: int, *, nth: int = 1) -> None:
    """Make the ``nth`` and later writes of files under ``under`` raise ``OSError(code)`` at ``step``; the bytes
    already written stay on the disk, as a failing disk leaves them."""
    error = OSError(code, os.strerror(code))
    writing_now, count = [], [0]
    real_replace, real_open, real_fsync, real_rename = writing._replace, builtins.open, os.fsync, os.replace

    def replace(path, data):
        inside = Path(path).is_relative_to(under)
        count[0] += inside
        writing_now.append(inside and count[0] >= nth)
        try:
            return real_replace(path, data)
        finally:
            writing_now.pop()

    def failing():
        return bool(writing_now) and writing_now[-1]

    class HalfWritten:
        def __init__(self, fh):
            self.fh = fh

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

        def write(self, data):
            self.fh.write(data[: len(data) // 2])
            raise error

    def open_(path, *args, **kwargs):
        if failing() and step == "open":
            raise error
        fh = real_open(path, *args, **kwargs)
        return HalfWritten(fh) if failing() and step == "write" else fh

    monkeypatch.setattr(writing, "_replace", replace)
    monkeypatch.setattr(writing, "open", open_, raising=False)
    if step == "fsync":
        monkeypatch.setattr(writing.os, "fsync", lambda fd: raise_(error) if failing() else real_fsync(fd))
    if step == "rename":
        monkeypatch.setattr(writing.os, "replace", lambda a, b: raise_(error) if failing() else real_rename(a, b))


def raise_(error: OSError):
    raise error


def one_line(capsys) -> str:
    """The command's stderr, asserted to be one ``pastil: error:`` line and nothing else."""
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pastil: error: ") and "Traceback" not in err, err
    return err.strip().removeprefix("pastil: error: ")


def kept_path(message: str, what: str) -> Path:
    """The file the message says ``what`` is kept in."""
    return Path(message.split(f"{what} is kept in ")[1].split(";")[0])


def nothing_partial(folder: Path) -> list[str]:
    """What ``folder`` holds besides complete pastil files: partial or temporary files (must be nothing)."""
    left = []
    for path in sorted(folder.rglob("*")) if folder.exists() else []:
        if path.is_dir() or path.suffix in (".json", ".lock", ".csv"):
            continue
        if path.suffix != ".h5":
            left.append(path.name)
            continue
        with h5py.File(path, "r") as f:
            if not f.attrs.get("complete", False):
                left.append(path.name)
    return left


# ------------------------------------------------------------------------------------------------- the writer

def test_the_in_memory_hdf5_file_is_byte_for_byte_the_file_hdf5_writes_to_a_disk(tmp_path, monkeypatch):
    record = synthetic_run()
    ours = write_run(tmp_path / "memory.h5", record)

    @contextlib.contextmanager
    def on_disk(path, *, force=False, result=None):  # the writer before issue 26: HDF5's own file on the disk
        with h5py.File(path, "w", libver=("v110", "latest")) as f:
            f.attrs["complete"] = False
            yield f
            f.attrs["complete"] = True

    monkeypatch.setattr(pastil.io.writer, "atomic_h5", on_disk)
    disk = write_run(tmp_path / "disk.h5", record)
    assert ours.read_bytes() == disk.read_bytes()


@pytest.mark.parametrize("code, cause", [(errno.ENOSPC, "no space left on device"), (errno.EIO, "input/output error"),
                                         (errno.EDQUOT, "disk quota exceeded"), (errno.EROFS, "read-only file system")])
@pytest.mark.parametrize("step", STEPS)
def test_a_failing_write_is_one_error_that_leaves_the_old_file_and_no_temporary_one(tmp_path, monkeypatch, step,
                                                                                    code, cause):
    path = writing.write_file(tmp_path / "table.csv", "old\n")
    fail_writes(monkeypatch, tmp_path, step, code)
    with pytest.raises(WriteError) as failed:
        writing.write_file(path, "new\n")
    assert str(failed.value) == f"{cause} writing {path}; the file there is unchanged"
    assert path.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["table.csv"]


# ------------------------------------------------------------------------------------------------- pastil run

@pytest.mark.parametrize("code, cause", [(errno.ENOSPC, "no space left on device"), (errno.EIO, "input/output error")])
@pytest.mark.parametrize("step", STEPS)
def test_a_run_whose_file_cannot_be_written_is_rescued_byte_for_byte(tmp_path, monkeypatch, capsys, step, code,
                                                                     cause):
    record = synthetic_run()
    ordinary = write_run(tmp_path / "ordinary" / RUN_NAME, record)
    monkeypatch.setattr(pastil.run, "run_experiment", lambda *a, **k: record)
    out = tmp_path / "out"
    fail_writes(monkeypatch, out, step, code)
    assert main(["run", "push", "--out", str(out)]) == 1
    message = one_line(capsys)
    assert message.startswith(f"{cause} writing {out / RUN_NAME}; the run is kept in {tmp_path / 'rescue'}")
    assert kept_path(message, "the run").read_bytes() == ordinary.read_bytes()
    assert list(out.iterdir()) == []  # no file, not even a temporary one


def test_a_read_only_output_folder_rescues_the_run(tmp_path, monkeypatch, capsys):
    record = synthetic_run()
    monkeypatch.setattr(pastil.run, "run_experiment", lambda *a, **k: record)
    out = tmp_path / "out"
    real_check = pastil.run.check_output

    def becomes_read_only(path, *, force):  # once proven writable, the folder turns read-only during the run
        real_check(path, force=force)
        path.parent.mkdir(parents=True, exist_ok=True)
        if os.geteuid() == 0:  # root writes into any folder: a read-only file system is the same error
            fail_writes(monkeypatch, out, "open", errno.EROFS)
        else:
            path.parent.chmod(0o555)

    monkeypatch.setattr(pastil.run, "check_output", becomes_read_only)
    try:
        assert main(["run", "push", "--out", str(out)]) == 1
    finally:
        out.chmod(0o755)
    message = one_line(capsys)
    assert message.split(" writing ")[0] in ("read-only file system", "permission denied")
    assert read_run(kept_path(message, "the run")).final.cost == record.final.cost
    assert list(out.iterdir()) == []


def test_with_no_room_anywhere_the_line_says_the_run_is_lost(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(pastil.run, "run_experiment", lambda *a, **k: synthetic_run())
    out = tmp_path / "out"
    fail_writes(monkeypatch, Path("/"), "write", errno.ENOSPC)
    assert main(["run", "push", "--out", str(out)]) == 1
    assert one_line(capsys) == (f"no space left on device writing {out / RUN_NAME}; "
                                "nothing could be written anywhere: the run is lost")
    assert not (tmp_path / "rescue").exists() or not any((tmp_path / "rescue").rglob("*.h5"))


# ------------------------------------------------------------------------------------------------- pastil sweep

def _fake_runs(monkeypatch):
    """Sweeps of this file run in the test's process, each run a synthetic record made for its spec (the writes
    are the driver's, as in a real sweep)."""
    def run_one(spec):
        record = dataclasses.replace(synthetic_run(n_rounds=1, seed=spec.seed), learner=spec.learner,
                                     config=spec.stored_config)
        return Outcome(spec.key, record, "", 0.0, 0.0, "test:0")

    class InProcess(contextlib.AbstractContextManager):
        def __init__(self, *args, **kwargs):
            from concurrent.futures import ThreadPoolExecutor

            self.pool = ThreadPoolExecutor(max_workers=1)

        def __enter__(self):
            return Backend(self.pool, "the test's process")

        def __exit__(self, *exc):
            self.pool.shutdown(wait=True, cancel_futures=True)

    monkeypatch.setattr(pastil.experiments.sweep.executor, "run_one", run_one)
    monkeypatch.setattr(pastil.experiments.sweep.driver, "open_backend", InProcess)


def _sweep(tmp_path, out: Path) -> int:
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID_TOML)
    return main(["sweep", "--grid", str(grid), "--workers", "1", "--out", str(out)])


@pytest.fixture
def reference_sweep(tmp_path, monkeypatch):
    _fake_runs(monkeypatch)
    out = tmp_path / "reference"
    assert _sweep(tmp_path, out) == 0
    return out


@pytest.mark.parametrize("step", STEPS)
def test_a_sweep_stops_at_a_run_file_it_cannot_write_keeps_the_others_and_a_rerun_resumes(
        tmp_path, monkeypatch, capsys, reference_sweep, step):
    out = tmp_path / "s"
    with monkeypatch.context() as faults:
        fail_writes(faults, out / "runs", step, errno.ENOSPC, nth=2)
        assert _sweep(tmp_path, out) == 1
    message = one_line(capsys)
    assert message.startswith(f"no space left on device writing {out / 'runs'}/")
    assert message.endswith(f"; 1 complete run is kept in {out / 'runs'}; free space and rerun to resume")
    lost = Path(message.split(" writing ")[1].split(";")[0])
    rescued = kept_path(message, "the run")
    assert rescued.read_bytes() == (reference_sweep / "runs" / lost.name).read_bytes()
    written = sorted(p.name for p in (out / "runs").iterdir())
    assert len(written) == 1 and nothing_partial(out) == []
    statuses = {r["file"]: r["status"] for r in json.loads((out / "manifest.json").read_text())["runs"]}
    assert statuses[f"runs/{lost.name}"] == "pending" and statuses[f"runs/{written[0]}"] == "done"
    with open(out / ".sweep.lock") as lock:  # released
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    capsys.readouterr()
    assert _sweep(tmp_path, out) == 0
    assert "2 done, 1 skipped" in capsys.readouterr().out
    for path in (reference_sweep / "runs").iterdir():
        assert (out / "runs" / path.name).read_bytes() == path.read_bytes(), path.name


def test_a_sweep_whose_manifest_cannot_be_written_stops_with_its_runs_kept(tmp_path, monkeypatch, capsys,
                                                                            reference_sweep):
    out = tmp_path / "s"
    with monkeypatch.context() as faults:
        # the first save is the sweep's start, the second after its first run
        fail_writes(faults, out / "manifest.json", "fsync", errno.EIO, nth=3)
        assert _sweep(tmp_path, out) == 1
    assert one_line(capsys) == (f"input/output error writing {out / 'manifest.json'}; the file there is unchanged; "
                                f"2 complete runs are kept in {out / 'runs'}; free space and rerun to resume")
    manifest = json.loads((out / "manifest.json").read_text())  # the last one written, whole
    assert [r["status"] for r in manifest["runs"]].count("done") == 1 and nothing_partial(out) == []
    assert _sweep(tmp_path, out) == 0
    for path in (reference_sweep / "runs").iterdir():
        assert (out / "runs" / path.name).read_bytes() == path.read_bytes(), path.name


def test_a_second_sweep_on_a_busy_folder_is_still_refused_in_one_line(tmp_path, monkeypatch, capsys):
    _fake_runs(monkeypatch)
    out = tmp_path / "s"
    out.mkdir()
    with open(out / ".sweep.lock", "w") as lock:  # a sweep running there
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert _sweep(tmp_path, out) == 1
    assert one_line(capsys) == f"another sweep is running in {out}; wait for it or use another --out"
    assert not (out / "runs").exists() or list((out / "runs").iterdir()) == []


# ------------------------------------------------------------------------------------------------- studies, figures

@pytest.mark.parametrize("step", ["write", "rename"])
def test_a_study_whose_file_cannot_be_written_is_rescued_byte_for_byte(tmp_path, monkeypatch, capsys, step,
                                                                       study_file):
    out = tmp_path / "out"
    fail_writes(monkeypatch, out, step, errno.ENOSPC)
    assert main(["study", "dmp-increments", "--out", str(out)]) == 1
    message = one_line(capsys)
    assert message.startswith(f"no space left on device writing {out / study_file.name}; the study is kept in ")
    assert kept_path(message, "the study").read_bytes() == study_file.read_bytes()
    assert list(out.rglob("*")) == []  # nor a figure


def test_figures_that_cannot_be_written_stop_in_one_line_and_leave_no_partial_figure(tmp_path, monkeypatch, capsys,
                                                                                     study_file):
    figures = tmp_path / "figures"
    fail_writes(monkeypatch, figures, "write", errno.ENOSPC, nth=3)
    assert main(["figures", str(study_file.parent), "--out", str(figures)]) == 1
    message = one_line(capsys)
    assert message.startswith(f"no space left on device writing {figures}/") and message.endswith(
        "; the file there is unchanged")
    assert sorted(p.suffix for p in figures.iterdir()) == [".pdf", ".png"]  # the two written before, whole


# ------------------------------------------------------------------------------------------------- pastil teach

def test_a_taught_run_whose_checkpoint_cannot_be_written_is_rescued_byte_for_byte(tmp_path, monkeypatch):
    from pastil.gui.teach import teach
    from pastil.gui.views import task_view
    from pastil.sim.world import World
    from test_teach import GO_KEY, POLLS, SHORT, Script, idle, tap

    with World() as world:
        camera = world.camera(*task_view("lift"), width=640, height=480)

    def session(out):
        frames = idle(POLLS) + tap(GO_KEY) + idle(POLLS) + tap(GO_KEY)  # watch, correct without a force, accept
        return teach("lift", "pastil", out_dir=out, rounds=1, assignments=SHORT, events=Script(camera, frames),
                     sleep=lambda s: None, say=lambda line: None)

    ordinary = session(tmp_path / "ordinary").path
    out = tmp_path / "out"
    fail_writes(monkeypatch, out, "fsync", errno.ENOSPC)
    with pytest.raises(WriteError) as failed:
        session(out)
    message = str(failed.value)
    assert "\n" not in message and message.startswith(f"no space left on device writing {out}/")
    assert kept_path(message, "the run").read_bytes() == ordinary.read_bytes()
    assert list(out.iterdir()) == []


# ------------------------------------------------------------------------------------------------- a real full disk

def _mount_tmpfs(folder: Path, size: str) -> bool:
    folder.mkdir(parents=True)
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                          capture_output=True).returncode == 0


def test_a_sweep_on_a_full_tmpfs_stops_in_one_line_and_a_rerun_on_a_roomy_copy_is_bit_identical(
        tmp_path, monkeypatch, capsys, reference_sweep):
    small = tmp_path / "small"
    room_kb = sum(p.stat().st_size for p in sorted((reference_sweep / "runs").iterdir())[:2]) // 1024 + 64
    if not _mount_tmpfs(small, f"{room_kb}k"):
        pytest.skip("mounting a tmpfs needs root and mount(8); the injected faults above stand for a full disk")
    try:
        # room for two runs (and the manifest), not for the third
        assert _sweep(tmp_path, small / "s") == 1
        message = one_line(capsys)
        assert message.startswith(f"no space left on device writing {small / 's' / 'runs'}/")
        assert "; 2 complete runs are kept in " in message and nothing_partial(small / "s") == []
        roomy = tmp_path / "roomy"
        shutil.copytree(small / "s", roomy)
    finally:
        subprocess.run(["umount", str(small)], check=True)
    assert _sweep(tmp_path, roomy) == 0
    for path in (reference_sweep / "runs").iterdir():
        assert (roomy / "runs" / path.name).read_bytes() == path.read_bytes(), path.name


@pytest.mark.slow
def test_no_traceback_reaches_the_user_of_a_real_process(tmp_path):
    """The one line is the whole of stderr in a process of its own too (no h5py deallocator tracebacks)."""
    code = ("import errno, sys, pastil._util.writing as w\n"
            "real = w._replace\n"
            "def full(path, data):\n"
            "    raise OSError(errno.ENOSPC, 'No space left on device')\n"
            "w._replace = full\n"
            "import pastil.run\n"
            "sys.path.insert(0, 'tests')\n"
            "from test_dataset import synthetic_run\n"
            "pastil.run.run_experiment = lambda *a, **k: synthetic_run()\n"
            "from pastil.cli import main\n"
            f"sys.exit(main(['run', 'push', '--out', {str(tmp_path / 'out')!r}]))\n")
    root = Path(__file__).parent.parent
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root,
                          env=os.environ | {"PYTHONPATH": str(root)})
    assert done.returncode == 1
    assert done.stderr == (f"pastil: error: no space left on device writing {tmp_path / 'out' / RUN_NAME}; "
                           "nothing could be written anywhere: the run is lost\n")
