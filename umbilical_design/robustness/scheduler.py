"""Reaching an existing Dask scheduler: the address checked, TLS certificates, and one deadline
for the connection and the protocol handshake.

Dask bounds the TCP connect by its timeout but waits for the peer's handshake without one, and
a peer that answers with other bytes makes its reader fail in whatever way the bytes lead it
to. So before the client is made, :func:`probe_scheduler` connects and reads the handshake
itself, under ``connect_timeout_s`` in all, without unpickling anything the peer sends, and
turns any failure into one line naming the address. The client then connects within what is
left of the same deadline.

A scheduler is trusted code: once connected, it can make the client unpickle (run) what it
sends. TLS (``tls://`` with a CA, and the client's certificate and key: Dask's TLS is mutual)
authenticates the scheduler; it does not make an untrusted one safe.
"""

from __future__ import annotations

import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from ..core.errors import ParameterError, one_line

SCHEMES = ("tcp", "tls")
DEFAULT_CONNECT_TIMEOUT_S = 30.0
"""Connect and handshake of a scheduler [s]: Dask's own default connect timeout."""
_FORM = "tcp://HOST:PORT or tls://HOST:PORT (PORT 1..65535)"


def parse_address(text: str, *, field: str = "--scheduler") -> str:
    """A scheduler address: ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (``HOST:PORT`` means
    tcp); IPv6 hosts in brackets.

    Raises
    ------
    ParameterError
        Naming ``field``, the value and the accepted form.
    """
    raw = str(text).strip()
    if not raw or any(ch.isspace() for ch in raw):
        raise ParameterError(field, text, f"is not a scheduler address: must be {_FORM}")
    if "://" not in raw:
        raw = "tcp://" + raw
    parts = urlsplit(raw)
    try:
        port = parts.port
    except ValueError:
        port = None
    if (parts.scheme not in SCHEMES or not parts.hostname or port is None or not 1 <= port <= 65535
            or parts.path not in ("", "/") or parts.query or parts.fragment or parts.username is not None):
        raise ParameterError(field, text, f"is not a scheduler address: must be {_FORM}")
    host = f"[{parts.hostname}]" if ":" in parts.hostname else parts.hostname
    return f"{parts.scheme}://{host}:{port}"


@dataclass(frozen=True)
class TlsFiles:
    """The client's TLS files (PEM): the CA that signed the scheduler's certificate, and the
    client's certificate and key (the key may be in the certificate's file). Dask's TLS is
    mutual: the certificate is required."""

    ca_file: str
    cert: str | None = None
    key: str | None = None


def _readable(option: str, path: str | None) -> None:
    if path is None:
        return
    p = Path(path)
    if not p.is_file() or not os.access(p, os.R_OK):
        raise ParameterError(option, str(path), "must be a readable PEM file")


def security_for(address: str, tls: TlsFiles | None) -> Any:
    """Dask's ``distributed.security.Security`` for ``address`` (None for ``tcp://`` without
    TLS files).

    Raises
    ------
    ParameterError
        TLS files with a ``tcp://`` address, a ``tls://`` address without a CA file and a
        certificate, a file that is missing or not a certificate / key.
    """
    scheme = address.split("://", 1)[0]
    if tls is None:
        if scheme == "tls":
            raise ParameterError("--scheduler", address, "a tls:// scheduler needs --tls-ca-file and --tls-cert "
                                 "(and --tls-key unless the key is in the certificate's file)")
        return None
    if scheme != "tls":
        raise ParameterError("--tls-ca-file", tls.ca_file, f"TLS options need a tls:// scheduler, not {address}")
    if tls.cert is None:
        raise ParameterError("--tls-ca-file", tls.ca_file, "needs --tls-cert: Dask's TLS authenticates both ends "
                             "(and --tls-key unless the key is in the certificate's file)")
    for option, path in (("--tls-ca-file", tls.ca_file), ("--tls-cert", tls.cert), ("--tls-key", tls.key)):
        _readable(option, path)
    import ssl

    from distributed.security import Security

    sec = Security(tls_ca_file=tls.ca_file, tls_client_cert=tls.cert, tls_client_key=tls.key,
                   require_encryption=True)
    try:
        sec.get_connection_args("client")       # loads the files now: a bad one is named here
    except (ssl.SSLError, OSError, ValueError) as exc:
        raise ParameterError("--tls-cert" if tls.cert else "--tls-ca-file", tls.cert or tls.ca_file,
                             f"cannot be loaded as a certificate (and key): {one_line(exc, 160)}") from None
    return sec


def check_timeout(seconds: float) -> float:
    """A connect timeout: finite and > 0 [s]."""
    if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0):
        raise ParameterError("--connect-timeout", seconds, "must be a finite number of seconds > 0")
    return float(seconds)


async def _handshake(address: str, connection_args: dict[str, Any], timeout_s: float) -> None:
    import asyncio

    from distributed.comm import connect

    comm = await asyncio.wait_for(connect(address, timeout=timeout_s, deserialize=False, **connection_args),
                                  timeout_s)
    try:
        if not isinstance(comm.remote_info, dict) or "compression" not in comm.remote_info:
            raise ValueError("the answer is not a Dask handshake")
    finally:
        comm.abort()


def _host_port(address: str) -> tuple[str, int]:
    parts = urlsplit(address)
    return parts.hostname or "", int(parts.port or 0)


def probe_scheduler(address: str, security: Any = None, *, timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S) -> None:
    """Connect to ``address`` and read its Dask handshake, all within ``timeout_s``; nothing
    the peer sends is unpickled. A refused connection fails at once (Dask would retry it
    until the timeout).

    Raises
    ------
    ParameterError
        ``--scheduler = address``: nothing listens, no answer within the timeout, or an answer
        that is not a Dask scheduler's (one line, the cause named).
    """
    import asyncio
    import socket

    import distributed.comm  # noqa: F401 - imported before the clock starts

    timeout_s = check_timeout(timeout_s)
    deadline = Deadline.after(timeout_s)
    args = {} if security is None else security.get_connection_args("client")
    try:
        socket.create_connection(_host_port(address), timeout=timeout_s).close()
    except TimeoutError:
        raise ParameterError("--scheduler", address, f"no connection within --connect-timeout {timeout_s:g} s") from None
    except OSError as exc:
        raise ParameterError("--scheduler", address, f"no Dask scheduler reachable there "
                             f"({one_line(exc.strerror or exc, 160)})") from None
    left = max(deadline.left(), 1e-3)
    outcome: list[BaseException | None] = []

    def run() -> None:                 # its own thread and loop: safe under a caller's running loop
        try:
            asyncio.run(_handshake(address, args, left))
            outcome.append(None)
        except BaseException as exc:   # noqa: BLE001 - every failure of the peer becomes one line
            outcome.append(exc)

    thread = threading.Thread(target=run, name="scheduler-probe", daemon=True)
    thread.start()
    thread.join(left + 1.0)            # wait_for cancels at the deadline; the second lets it unwind
    exc = outcome[0] if outcome else TimeoutError()
    if exc is None:
        return
    if isinstance(exc, TimeoutError) or (isinstance(exc, OSError) and "Timed out" in str(exc)):
        why = (f"accepted the connection but sent no Dask handshake within --connect-timeout {timeout_s:g} s "
               "(not a Dask scheduler, or a tls:// one reached as tcp://)")
    elif isinstance(exc, OSError):
        why = f"no Dask scheduler reachable there ({type(exc).__name__}: {one_line(exc, 160)})"
    else:
        why = f"the peer did not answer as a Dask scheduler ({type(exc).__name__}: {one_line(exc, 120)})"
    raise ParameterError("--scheduler", address, why)


@dataclass(frozen=True)
class Deadline:
    """What is left of one timeout [s]."""

    end: float

    @classmethod
    def after(cls, seconds: float) -> "Deadline":
        return cls(time.monotonic() + seconds)

    def left(self) -> float:
        return max(0.0, self.end - time.monotonic())


__all__ = ["DEFAULT_CONNECT_TIMEOUT_S", "Deadline", "SCHEMES", "TlsFiles", "check_timeout", "parse_address",
           "probe_scheduler", "security_for"]
