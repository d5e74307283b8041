"""``--scheduler``: a bad address, a silent peer, a garbled peer, a refused port each give one line
and exit 2 within ``--connect-timeout``; a tls:// scheduler is reached with its certificates.
Every server here listens on 127.0.0.1 and every wait is bounded."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.robustness.scheduler import TlsFiles, parse_address, probe_scheduler, security_for

from .conftest import PROVEN
from .test_cli import cli

TIMEOUT_S = 2.0
SLACK_S = 1.5
"""The probe's own overhead beyond the timeout allowed in a test [s] (a thread and a loop on a
loaded 2-core machine); the hang it guards against was minutes long."""


class Peer:
    """A TCP server on 127.0.0.1 that accepts and then stays silent, or answers ``reply``."""

    def __init__(self, reply: bytes | None = None) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.reply, self.conns, self.stop = reply, [], threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while not self.stop.is_set():
            try:
                c, _ = self.sock.accept()
            except OSError:
                continue
            self.conns.append(c)
            if self.reply is not None:
                try:
                    c.sendall(self.reply)
                except OSError:
                    pass

    def close(self) -> None:
        self.stop.set()
        self.thread.join(5)
        for c in self.conns:
            c.close()
        self.sock.close()

    @property
    def address(self) -> str:
        return f"tcp://127.0.0.1:{self.port}"


@pytest.fixture()
def silent():
    p = Peer()
    yield p
    p.close()


@pytest.fixture()
def garbled():
    p = Peer(b"\xff" * 4096)
    yield p
    p.close()


def _timed_probe(address, security=None):
    import distributed.comm  # noqa: F401 - the import is not what is timed

    t0 = time.monotonic()
    with pytest.raises(ParameterError) as exc:
        probe_scheduler(address, security, timeout_s=TIMEOUT_S)
    return str(exc.value), time.monotonic() - t0


def _one_line_exit_2(*args):
    r = cli(PROVEN, "--samples", 2, "--criteria", "contact", "--quiet", "--connect-timeout", TIMEOUT_S, *args,
            check_rc=2)
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    return r.stderr


@pytest.mark.parametrize("text", ["not a url", "", "http://h:1", "tcp://h", "tcp://h:0", "tcp://h:99999",
                                  "tcp://:8786", "tcp://h:8786/path", "tcp://u@h:8786", "tcp://h:port"])
def test_an_address_that_is_not_one_is_refused(text):
    with pytest.raises(ParameterError, match="is not a scheduler address: must be tcp://HOST:PORT or tls://"):
        parse_address(text)


def test_addresses_are_normalised():
    assert parse_address("127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert parse_address(" tls://sched.example:8786 ") == "tls://sched.example:8786"
    assert parse_address("tcp://[::1]:8786") == "tcp://[::1]:8786"


def test_not_a_url_on_the_command_line_and_in_the_environment(monkeypatch):
    assert "--scheduler = 'not a url': is not a scheduler address" in _one_line_exit_2("--scheduler", "not a url")
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "not a url")
    assert "$DASK_SCHEDULER_ADDRESS = 'not a url'" in _one_line_exit_2()


@pytest.mark.slow
def test_a_silent_peer_is_one_line_within_the_timeout(silent, tmp_path):
    msg, took = _timed_probe(silent.address)
    assert "sent no Dask handshake within --connect-timeout 2 s" in msg
    assert TIMEOUT_S - 0.1 <= took <= TIMEOUT_S + SLACK_S
    res = tmp_path / "r.csv"
    err = _one_line_exit_2("--scheduler", silent.address, "--results", res)
    assert f"--scheduler = '{silent.address}': accepted the connection but sent no Dask handshake" in err
    assert not res.exists()                     # nothing written for a sweep that never started


def test_a_garbled_peer_is_one_line_at_once(garbled):
    msg, took = _timed_probe(garbled.address)
    assert "did not answer as a Dask scheduler" in msg and took <= SLACK_S
    assert "did not answer as a Dask scheduler" in _one_line_exit_2("--scheduler", garbled.address)


def test_a_refused_port_is_one_line_at_once():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()                                   # nothing listens there now
    msg, took = _timed_probe(f"tcp://127.0.0.1:{port}")
    assert "no Dask scheduler reachable there (Connection refused)" in msg and took <= SLACK_S


def test_tls_options_are_checked(tmp_path, silent):
    tls_silent = silent.address.replace("tcp://", "tls://")
    assert "a tls:// scheduler needs --tls-ca-file" in _one_line_exit_2("--scheduler", tls_silent)
    pem = tmp_path / "ca.pem"
    pem.write_text("not a certificate\n")
    assert "TLS options need a tls:// scheduler" in _one_line_exit_2("--scheduler", silent.address,
                                                                     "--tls-ca-file", pem)
    assert "needs --scheduler tls://" in _one_line_exit_2("--tls-ca-file", pem)
    assert "need --tls-ca-file" in _one_line_exit_2("--scheduler", tls_silent, "--tls-cert", pem)
    assert "needs --tls-cert" in _one_line_exit_2("--scheduler", tls_silent, "--tls-ca-file", pem)
    assert "--tls-ca-file = " in _one_line_exit_2("--scheduler", tls_silent, "--tls-ca-file", tmp_path / "none.pem",
                                                  "--tls-cert", pem)
    assert "cannot be loaded as a certificate" in _one_line_exit_2("--scheduler", tls_silent, "--tls-ca-file", pem,
                                                                   "--tls-cert", pem)


# -- a real tls:// scheduler ---------------------------------------------------------------------------------

def _openssl(*args, cwd):
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=60)


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    """A CA, and a certificate it signed for 127.0.0.1 (the scheduler's, the worker's and the
    client's alike); a second CA that signed nothing here."""
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed")
    d = tmp_path_factory.mktemp("tls")
    for ca in ("ca", "other-ca"):
        _openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj", f"/CN={ca}",
                 "-keyout", f"{ca}.key", "-out", f"{ca}.pem", cwd=d)
    (d / "ext.cnf").write_text("subjectAltName=IP:127.0.0.1\n")
    _openssl("req", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=127.0.0.1", "-keyout", "node.key",
             "-out", "node.csr", cwd=d)
    _openssl("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial",
             "-days", "2", "-extfile", "ext.cnf", "-out", "node.pem", cwd=d)
    return d


@pytest.fixture(scope="module")
def tls_cluster(certificates):
    """A tls:// scheduler and one worker on 127.0.0.1, each its own process."""
    import json
    import os

    d = certificates
    tls = ["--tls-ca-file", str(d / "ca.pem"), "--tls-cert", str(d / "node.pem"), "--tls-key", str(d / "node.key")]
    dask = str(Path(sys.executable).with_name("dask"))
    info = d / "scheduler.json"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    procs = [subprocess.Popen([dask, "scheduler", "--protocol", "tls", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(info), *tls],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text().strip():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                       "--death-timeout", "60", *tls], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, env=env))
        yield address, tls
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_tls_scheduler_runs_the_sweep_with_its_certificates(tls_cluster):
    address, tls = tls_cluster
    assert address.startswith("tls://127.0.0.1:")
    r = cli(PROVEN, "--samples", 3, "--criteria", "contact", "--quiet", "--json", "--scheduler", address,
            "--connect-timeout", 60, *tls, check_rc=0)
    assert '"engine": "dask"' in r.stdout and '"samples": 3' in r.stdout


def test_a_tls_scheduler_with_the_wrong_ca_or_as_tcp_is_one_line(tls_cluster, certificates):
    address, tls = tls_cluster
    d = certificates
    sec = security_for(address, TlsFiles(str(d / "other-ca.pem"), str(d / "node.pem"), str(d / "node.key")))
    msg, took = _timed_probe(address, sec)
    assert f"--scheduler = '{address}'" in msg and took <= TIMEOUT_S + SLACK_S
    msg, took = _timed_probe(address.replace("tls://", "tcp://"))
    assert f"--scheduler = '{address.replace('tls://', 'tcp://')}'" in msg and took <= TIMEOUT_S + SLACK_S
