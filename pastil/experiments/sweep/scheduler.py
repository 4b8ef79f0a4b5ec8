"""Reaching a Dask scheduler safely: the client's TLS from the Dask configuration, every failure in one line.

A Dask scheduler runs whatever Python its clients send, on its workers; TLS with a cluster's own CA is what keeps
strangers out (docs/cluster.md). The client's certificates come from where Dask's own tools read them: the Dask
configuration (``distributed.comm.tls.*`` in ``~/.config/dask/*.yaml``, or ``DASK_DISTRIBUTED__COMM__TLS__*``
environment variables), or a configured ``distributed.client.security-loader``. pastil adds no option of its own,
so a sweep and ``dask`` itself always agree on which certificates a user holds.
"""

from __future__ import annotations

import os
import ssl

from pastil.errors import MissingDependencyError, PastilError

__all__ = ["connect", "temporary_security"]

_TLS_KEYS = {"ca-file": "tls_ca_file", "client.cert": "tls_client_cert", "client.key": "tls_client_key"}
_HOW = ("set distributed.comm.tls.ca-file, .client.cert and .client.key in the Dask configuration "
        "(or DASK_DISTRIBUTED__COMM__TLS__CA_FILE, __CLIENT__CERT, __CLIENT__KEY): see docs/cluster.md")


def connect(address: str, timeout_s: float):
    """A ``distributed.Client`` of the scheduler at ``address``, with the security the Dask configuration gives.

    Parameters
    ----------
    address : str
        ``tls://host:port`` (or ``tcp://``, for a trusted network or an SSH tunnel only).
    timeout_s : float
        How long to try to reach the scheduler.

    Raises
    ------
    pastil.errors.PastilError
        The scheduler does not answer in time; (for ``tls://``) the client's certificates are not configured,
        cannot be read, or are refused; or the configuration requires encryption and the address is not ``tls://``.
        One line, which says which.
    """
    import dask
    from distributed import Client, Security

    tls = address.startswith("tls://")
    if not tls and Security().require_encryption:
        # Dask would refuse it too, with a RuntimeError mid-connection
        raise PastilError(f"the Dask configuration requires encryption (distributed.comm.require-encryption), "
                          f"so the scheduler's address must start with tls://, not {address!r}")
    if tls and not dask.config.get("distributed.client.security-loader", None):
        _check_tls_configuration(address, Security())
    try:
        return Client(address, timeout=timeout_s)
    except (OSError, ValueError) as exc:  # OSError: refused, timed out, closed, TLS; ValueError: a bad address
        failure = _tls_error(exc)
        if failure is not None:
            raise PastilError(f"TLS certificate problem with the Dask scheduler at {address}: "
                              f"{type(failure).__name__}: {_one_line(failure)}; the client's certificate must be "
                              f"signed by the scheduler's CA, and the scheduler's by the client's; {_HOW}") from None
        hint = "is `dask scheduler` running there" + (", with --tls-ca-file, --tls-cert and --tls-key?" if tls else "?")
        if address.startswith("tcp://") and any(isinstance(link, ConnectionResetError) for link in _chain(exc)):
            hint = "it closed the connection: a TLS scheduler's address starts with tls://"
        raise PastilError(f"cannot reach the Dask scheduler at {address} within {timeout_s:g} s "
                          f"({type(exc).__name__}); {hint}") from None


def temporary_security():
    """TLS with throw-away certificates, for an embedded ``LocalCluster``.

    Its scheduler listens on the loopback interface, which every user of a shared machine (a login node) can
    reach; with certificates that exist only in this process and its workers, none of them can send it work.
    """
    from distributed import Security

    try:
        return Security.temporary()
    except ImportError:
        raise MissingDependencyError("--scheduler local secures its cluster with TLS, which needs the package "
                                     "cryptography: pip install 'pastil[cluster]'") from None


def _check_tls_configuration(address: str, security) -> None:
    # Dask itself would fail with a TypeError about an ``ssl_context`` (no certificate configured) or a bare
    # FileNotFoundError without the file's name; say which setting is missing or names no file
    missing = [key for key, attr in _TLS_KEYS.items() if key != "client.key" and not getattr(security, attr)]
    if missing:
        raise PastilError(f"{address} is a TLS scheduler, but the Dask configuration gives the client no "
                          f"{' and no '.join(missing)}: {_HOW}")
    for key, attr in _TLS_KEYS.items():
        value = getattr(security, attr)
        if value and "\n" not in value and not os.path.isfile(value):  # a value with a newline is the PEM itself
            raise PastilError(f"TLS certificate problem: distributed.comm.tls.{key} is {value!r}, which is not a "
                              f"file; {_HOW}")


def _tls_error(exc: BaseException) -> BaseException | None:
    """The TLS failure behind a failed connection (a refused certificate, a key that does not match), if any."""
    from distributed.comm.core import FatalCommClosedError

    for link in _chain(exc):
        if isinstance(link, ssl.SSLError):
            return link
    for link in _chain(exc):
        if isinstance(link, FatalCommClosedError):  # Dask's "TLS certificate does not match"
            return link
    return None


def _chain(exc: BaseException | None):
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        yield exc
        exc = exc.__cause__ or exc.__context__


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())
