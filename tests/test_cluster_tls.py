"""The cluster path, secured: a sweep over a TLS scheduler, with the client's certificates from the Dask
configuration, writes the local pool's files bit for bit; a client without the right certificates is refused in one
line within the timeout; docs/cluster.md's recipe (openssl, ``dask scheduler``, ``dask worker``) works as written;
and nothing in pastil or analysis can unpickle or evaluate what it reads. One tiny run per sweep keeps it fast."""

from __future__ import annotations

import ast
import contextlib
import logging
import os
import re
import shutil
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from pastil.cli import main
from pastil.errors import PastilError
from pastil.experiments.sweep import load_grid, run_sweep
from test_sweep import assert_same_runs

#: Simulates whole runs or sweeps: the full tier only (`make test`), not `make test-fast`; on one xdist worker, so
#: that the module's sweeps (its fixtures) are made once, not once per worker.
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group(__name__)]


distributed = pytest.importorskip("distributed")
pytest.importorskip("cryptography")  # distributed.Security.temporary()
dask = pytest.importorskip("dask")

ROOT = Path(__file__).resolve().parents[1]
GRID_TOML = """
tasks = ["push"]
learners = ["ha-pastil"]
seeds = [0]
rounds = 1
set = ["task.duration_s=2.5"]
"""
N_RUNS = 1
TIMEOUT_S = 3.0
#: The refused client's timeout against the real scheduler and worker processes.
REAL_TIMEOUT_S = 15.0
#: The client's side of the Dask configuration, unset: the tests see neither the user's files nor their variables
NO_CLIENT_TLS = {"distributed.comm.tls.ca-file": None, "distributed.comm.tls.client.cert": None,
                 "distributed.comm.tls.client.key": None, "distributed.client.security-loader": None,
                 "distributed.comm.require-encryption": None}


@pytest.fixture(autouse=True)
def no_client_tls():
    with dask.config.set(NO_CLIENT_TLS):
        yield


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grid") / "tiny.toml"
    path.write_text(GRID_TOML)
    return path


@pytest.fixture(scope="module")
def reference(grid_file, tmp_path_factory) -> Path:
    """The tiny grid on the local process pool."""
    out = tmp_path_factory.mktemp("reference")
    assert run_sweep(load_grid(grid_file), out, workers=1, progress=None).done == N_RUNS
    return out


@pytest.fixture(scope="module")
def tls_cluster():
    """A LocalCluster that speaks TLS only, with throw-away certificates: (scheduler address, its Security)."""
    security = distributed.Security.temporary()
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, security=security,
                                  dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR) as cluster:
        yield cluster.scheduler_address, security


def _client_configuration(folder: Path, ca: str, cert: str, key: str) -> dict[str, str]:
    """The Dask configuration of a client whose CA, certificate and key (PEM texts) are files in ``folder``."""
    folder.mkdir(exist_ok=True)
    paths = {}
    for name, text in (("ca.pem", ca), ("client.pem", cert), ("client.key", key)):
        (folder / name).write_text(text)
        paths[name] = str(folder / name)
    return {"distributed.comm.tls.ca-file": paths["ca.pem"], "distributed.comm.tls.client.cert": paths["client.pem"],
            "distributed.comm.tls.client.key": paths["client.key"]}


def test_a_sweep_over_a_tls_scheduler_with_the_configured_certificates_writes_the_pool_s_files(
        tls_cluster, reference, grid_file, tmp_path):
    address, security = tls_cluster
    assert address.startswith("tls://")
    config = _client_configuration(tmp_path / "tls", security.tls_ca_file, security.tls_client_cert,
                                   security.tls_client_key)
    with dask.config.set(config):
        summary = run_sweep(load_grid(grid_file), tmp_path / "out", scheduler=address, progress=None)
    assert summary.done == N_RUNS and f"the Dask scheduler at {address}" in summary.backend
    assert_same_runs(reference, tmp_path / "out", N_RUNS)


def _refusals(security, folder: Path) -> dict[str, tuple[dict, str]]:
    """Clients the TLS cluster must not serve: their configuration, and what the one line says."""
    stranger = distributed.Security.temporary()  # another cluster's CA, certificate and key
    return {
        "no certificate": ({}, "is a TLS scheduler, but the Dask configuration gives the client no ca-file"),
        "a certificate of another CA": (
            _client_configuration(folder / "stranger", security.tls_ca_file, stranger.tls_client_cert,
                                  stranger.tls_client_key), "TLS certificate problem with the Dask scheduler"),
        "trusting another CA": (
            _client_configuration(folder / "gullible", stranger.tls_ca_file, security.tls_client_cert,
                                  security.tls_client_key), "TLS certificate problem with the Dask scheduler"),
        "a CA file that is not there": (
            {**_client_configuration(folder / "lost", security.tls_ca_file, security.tls_client_cert,
                                     security.tls_client_key),
             "distributed.comm.tls.ca-file": str(folder / "nowhere.pem")},
            "TLS certificate problem: distributed.comm.tls.ca-file is"),
    }


def test_a_client_without_the_cluster_s_certificates_is_refused_in_one_line_within_the_timeout(
        tls_cluster, grid_file, tmp_path, capsys):
    address, security = tls_cluster
    for case, (config, words) in _refusals(security, tmp_path).items():
        out = tmp_path / case.replace(" ", "-")
        start = time.perf_counter()
        with dask.config.set(config):
            code = main(["sweep", "--grid", str(grid_file), "--scheduler", address,
                         "--scheduler-timeout", str(TIMEOUT_S), "--out", str(out)])
        elapsed = time.perf_counter() - start
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 1 and len(err) == 1 and words in err[0], (case, err)
        assert elapsed < TIMEOUT_S + 2.0, (case, elapsed)
        assert not list(out.glob("runs/*.h5")), case


def test_a_tls_address_where_nothing_listens_asks_for_a_tls_scheduler_within_the_timeout(tls_cluster, tmp_path):
    from pastil.experiments.sweep.scheduler import connect

    _, security = tls_cluster
    start = time.perf_counter()
    with dask.config.set(_client_configuration(tmp_path, security.tls_ca_file, security.tls_client_cert,
                                               security.tls_client_key)), \
            pytest.raises(PastilError, match=r"cannot reach the Dask scheduler at tls://127\.0\.0\.1:9 within 1 s "
                                             r"\(OSError\); is `dask scheduler` running there, with --tls-ca-file"):
        connect("tls://127.0.0.1:9", 1.0)
    assert time.perf_counter() - start < 1.0 + 2.0


def test_a_configuration_that_requires_encryption_refuses_a_tcp_address_before_connecting():
    from pastil.experiments.sweep.scheduler import connect

    with dask.config.set({"distributed.comm.require-encryption": True}), \
            pytest.raises(PastilError, match=r"requires encryption .* must start with tls://, not 'tcp://"):
        connect("tcp://127.0.0.1:9", TIMEOUT_S)


def test_the_embedded_local_cluster_speaks_tls_and_refuses_other_certificates(tmp_path):
    from pastil.experiments.sweep.executor import open_backend
    from pastil.experiments.sweep.scheduler import connect

    stranger = distributed.Security.temporary()
    with open_backend(1, "local"):
        address = distributed.default_client().scheduler.address
        with dask.config.set(_client_configuration(tmp_path, stranger.tls_ca_file, stranger.tls_client_cert,
                                                   stranger.tls_client_key)), \
                pytest.raises(PastilError, match="TLS certificate problem"):
            connect(address, TIMEOUT_S)
    assert address.startswith("tls://127.0.0.1:")


# ------------------------------------------------------------- the docs' recipe, with a real scheduler and worker

def _docs_block(language: str, containing: str) -> str:
    """The one code block of docs/cluster.md in ``language`` that contains ``containing``, dedented."""
    page = (ROOT / "docs" / "cluster.md").read_text()
    blocks = [textwrap.dedent(b) for b in re.findall(rf"```{language}\n(.*?)```", page, re.S) if containing in b]
    assert len(blocks) == 1, f"docs/cluster.md: {len(blocks)} {language} blocks with {containing!r}"
    return blocks[0]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_port(port: int, proc: subprocess.Popen, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=1.0):
            return
        time.sleep(0.2)
    raise AssertionError(f"the scheduler did not listen on port {port} (exit status {proc.poll()})")


def _stop(*procs: subprocess.Popen) -> None:
    for proc in procs:
        proc.terminate()  # all at once: each takes a moment to close its connections
    for proc in procs:
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def test_the_docs_recipe_runs_a_real_tls_scheduler_and_worker_on_loopback(reference, grid_file, tmp_path):
    dask_cli = Path(sys.executable).with_name("dask")
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not on PATH: the docs' certificates cannot be made")
    if not dask_cli.exists():
        pytest.skip(f"no `dask` command next to {sys.executable}")
    # the recipe makes its files in ~/dask-tls: here, a temporary home
    env = {**os.environ, "HOME": str(tmp_path), "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    for key in [k for k in env if k.startswith("DASK_")]:
        del env[key]
    made = subprocess.run(["sh", "-e", "-c", _docs_block("sh", "openssl req -x509")], env=env, capture_output=True,
                          text=True, timeout=60)
    assert made.returncode == 0, made.stderr[-2000:]
    assert made.stdout.splitlines()[-3:] == ["scheduler.pem: OK", "worker.pem: OK", "client.pem: OK"]
    tls = tmp_path / "dask-tls"
    assert (tls / "ca.key").stat().st_mode & 0o077 == 0  # the umask kept the keys private

    port = _free_port()
    address = f"tls://127.0.0.1:{port}"

    def role_flags(role: str) -> list[str]:
        return ["--tls-ca-file", str(tls / "ca.pem"), "--tls-cert", str(tls / f"{role}.pem"),
                "--tls-key", str(tls / f"{role}.key")]

    # the client: the docs' YAML file for the sweep; the docs' variables, which override it, for a client with
    # the CA but a certificate of its own
    yaml_file = tmp_path / ".config" / "dask" / "tls.yaml"
    yaml_file.parent.mkdir(parents=True)
    yaml_file.write_text(_docs_block("yaml", "ca-file:").replace("/home/me", str(tmp_path)))
    exported = dict(re.findall(r"^export (DASK_\w+)=(\S+)$", _docs_block("sh", "export DASK_"), re.M))
    assert len(exported) == 4
    stranger = distributed.Security.temporary()
    (tls / "stranger.pem").write_text(stranger.tls_client_cert)
    (tls / "stranger.key").write_text(stranger.tls_client_key)
    stranger_env = {**env, **{k: v.replace("$HOME", str(tmp_path)).replace("client.", "stranger.")
                              for k, v in exported.items()}}
    sweep = [sys.executable, "-m", "pastil", "sweep", "--grid", str(grid_file), "--scheduler", address]
    started = []
    with open(tmp_path / "cluster.log", "w") as logs:
        try:
            for argv in (["scheduler", "--host", "127.0.0.1", "--port", str(port), *role_flags("scheduler"),
                          "--dashboard-address", "127.0.0.1:0"],
                         ["worker", address, "--host", "127.0.0.1", *role_flags("worker"), "--nworkers", "1",
                          "--nthreads", "1", "--dashboard-address", "127.0.0.1:0",
                          "--local-directory", str(tmp_path / "scratch")]):
                started.append(subprocess.Popen([str(dask_cli), *argv], env=env, stdout=logs, stderr=logs,
                                                cwd=tmp_path))
            _wait_for_port(port, started[0])  # so that only the certificate can fail the refused client
            # the sweep waits for the worker to start; meanwhile, the stranger is refused
            swept = subprocess.Popen([*sweep, "--scheduler-timeout", "30", "--out", str(tmp_path / "out")],
                                     env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            started.append(swept)
            start = time.perf_counter()
            # a real scheduler busy starting its worker beside the sweep answers the handshake late on a loaded
            # machine: a longer timeout than the in-process test's, so that only the certificate can refuse it
            refused = subprocess.run([*sweep, "--scheduler-timeout", str(REAL_TIMEOUT_S), "--out",
                                      str(tmp_path / "no")], env=stranger_env, capture_output=True, text=True,
                                     timeout=90)
            elapsed = time.perf_counter() - start  # its interpreter's start and imports included, on a busy machine
            swept_out, swept_err = swept.communicate(timeout=180)
        finally:
            _stop(*reversed(started))
    assert swept.returncode == 0 and "Traceback" not in swept_err, swept_err[-2000:]
    assert f"on the Dask scheduler at {address}" in swept_out
    assert_same_runs(reference, tmp_path / "out", N_RUNS)
    lines = refused.stderr.strip().splitlines()
    assert refused.returncode == 1 and len(lines) == 1, refused.stderr[-2000:]
    assert lines[0].startswith("pastil: error: TLS certificate problem with the Dask scheduler at")
    assert elapsed < REAL_TIMEOUT_S + 20.0  # a bounded wait, not a hang (the in-process test times it closely)
    assert "Register worker addr: tls://127.0.0.1:" in (tmp_path / "cluster.log").read_text()


# --------------------------------------------------------------------- nothing read is unpickled or evaluated

#: Modules whose readers turn bytes into arbitrary objects (running code on the way): pickle and its kin, and
#: PyTables (what pandas' HDF5 reader pickles object columns with). h5py has no such reader: an HDF5 file read
#: with h5py gives arrays and attributes, unless one of these turns its bytes into objects.
UNPICKLERS = {"pickle", "_pickle", "cPickle", "cloudpickle", "dill", "marshal", "shelve", "joblib", "tables"}
#: Functions that run text as code, and the pandas readers that unpickle
RUNS_TEXT = {"eval", "exec", "__import__"}
PANDAS_UNPICKLING = {"read_pickle", "read_hdf", "HDFStore"}


def unsafe_reads(source: str) -> list[str]:
    """Where ``source`` could unpickle or evaluate data: ``"line N: what"`` for each place (code, not text)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.Import):
            found += [f"line {line}: import {a.name}" for a in node.names if a.name.split(".")[0] in UNPICKLERS]
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in UNPICKLERS:
            found.append(f"line {line}: from {node.module} import")
        elif isinstance(node, ast.Attribute) and node.attr in PANDAS_UNPICKLING:
            found.append(f"line {line}: {node.attr}")
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else ""
            if name in RUNS_TEXT:
                found.append(f"line {line}: {name}()")
            if name == "import_module" and node.args and isinstance(node.args[0], ast.Constant) \
                    and str(node.args[0].value).split(".")[0] in UNPICKLERS:
                found.append(f"line {line}: import_module({node.args[0].value!r})")
            for kw in node.keywords:
                if kw.arg == "allow_pickle" and not (isinstance(kw.value, ast.Constant) and kw.value.value is False):
                    found.append(f"line {line}: allow_pickle")
    return found


def test_the_unpickling_check_finds_what_it_must_and_only_that():
    flagged = ["import pickle", "import cloudpickle as cp", "from marshal import loads", "import shelve",
               "x = eval(text)", "exec(code)", "builtins.eval(s)", "np.load(path, allow_pickle=True)",
               "np.load(path, allow_pickle=flag)", "pd.read_pickle(path)", "pd.read_hdf(path)",
               "store = pandas.HDFStore(path)", "importlib.import_module('pickle')", "__import__('dill')"]
    for code in flagged:
        assert unsafe_reads(code), code
    harmless = ['"""Runs are never unpickled; nothing is eval-ed or exec-ed."""', "# import pickle",
                "evaluate(x)", "np.load(path)", "np.load(path, allow_pickle=False)", "pickled = True",
                "importlib.import_module(f'analysis.{name}')", "name = 'read_hdf'", "df.to_hdf5 = 1"]
    for code in harmless:
        assert not unsafe_reads(code), code


def test_pastil_and_analysis_never_unpickle_or_evaluate_what_they_read():
    files = sorted([*(ROOT / "pastil").rglob("*.py"), *(ROOT / "analysis").rglob("*.py")])
    assert len(files) > 50  # the packages themselves, not an empty glob
    found = {str(f.relative_to(ROOT)): hits for f in files if (hits := unsafe_reads(f.read_text()))}
    assert found == {}
