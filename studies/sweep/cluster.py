"""Where a sweep runs: a LocalCluster of this machine, or an existing Dask
scheduler reached by address, plain (``tcp://``) or encrypted (``tls://``).

* **Local cluster**: the scheduler, the nannies and the worker processes run
  in a process of their own, started with SIGINT ignored (a process that
  ignores SIGINT passes that on to the processes it starts; Python keeps an
  ignored SIGINT ignored).  A Ctrl-C in the terminal, which reaches every
  process of its process group, then stops the sweep (the client) alone: no
  worker prints a traceback (dask/distributed issue 1925; the workaround of
  issue 1375), and the client closes the cluster.  Closing is bounded in time
  (:data:`CLOSE_SECONDS`); the cluster's process is terminated (and its
  workers, whose parent is gone, exit) when it takes longer.
* **A scheduler by address**: before Dask connects, :func:`probe_scheduler`
  checks within :data:`PROBE_SECONDS` that what answers there is a Dask
  scheduler (it greets a new connection with a framed handshake at once):
  a closed port, a silent socket, an HTTP server or another service, a TLS
  endpoint reached with ``tcp://`` (and a plain one with ``tls://``), an
  untrusted certificate: each is one line (:class:`SweepError`), not a hang
  or an allocation of the first 8 bytes an HTTP server sends read as a
  frame length.
* **TLS**: ``tls://host:port`` with a :class:`distributed.security.Security`:
  from ``--tls-ca-file``, ``--tls-cert``, ``--tls-key`` (:func:`security`),
  or else from Dask's own configuration (``distributed.comm.tls.ca-file``,
  ``distributed.comm.tls.client.cert``, ``...client.key``).
"""
from __future__ import annotations

import contextlib
import logging
import os
import signal
import socket
import ssl
import struct
import sys
import threading
import time

from dualsteer.runtime.errors import shown

from .spec import SweepError, max_local_workers

PROBE_SECONDS = 5.0          # [s] for what --scheduler answers (connection, TLS handshake, greeting)
CLOSE_SECONDS = 10.0         # [s] for closing a local cluster; its processes are killed after that
GREETING_LIMIT = 1 << 16     # [bytes] a Dask handshake is some 60 bytes

# Dask settings of the LocalCluster.  A sweep is CPU-bound work in few, long tasks: the
# defaults' frequent housekeeping (an event-loop tick every 20 ms in every process,
# memory and system monitors 2-10 times a second) costs an idle cluster about 5 % of a
# core in this process (scheduler and nannies) and 2.5 % in each worker, taken from
# the runs (bench/sweep.py); these settings cut that to about 1 % and 0.4 %.
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,            # a run that kills its worker
    "distributed.worker.profile.enabled": False,            # no stack sampling: CPU for the runs
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.tick.interval": "1s",                # event-loop health check (default 20 ms)
    "distributed.worker.memory.monitor-interval": "1s",     # nanny / worker memory checks (default 100 ms)
    "distributed.admin.system-monitor.interval": "2s",      # CPU / memory / network sampling (default 0.5 s)
    "distributed.scheduler.active-memory-manager.start": False,   # nothing to replicate: results go to the client
    "distributed.deploy.cluster-repr-interval": "10s",
}


# ---------------------------------------------------------------- a scheduler by address

def parse_address(address: str) -> tuple[str, str, int]:
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if scheme not in ("tcp", "tls") or not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise SweepError(f"--scheduler {shown(address)}: expected tcp://HOST:PORT or tls://HOST:PORT")
    return scheme, host, int(port)


def _recv_exactly(sock, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            break
        data += chunk
    return data


def _greeting(sock) -> str | None:
    """None if ``sock`` receives Dask's handshake (a framed msgpack dict), else
    what it received instead (for the message)."""
    head = _recv_exactly(sock, 8)
    if len(head) < 8:
        return "closed the connection" if not head else f"sent {shown(head)} and closed the connection"
    (n,) = struct.unpack("<Q", head)
    if not 0 < n <= GREETING_LIMIT:
        text = head + sock.recv(64)
        return f"sent {shown(text.decode('latin-1'))}"
    body = _recv_exactly(sock, n)
    try:
        import msgpack
        from distributed.protocol.utils import unpack_frames
        frames = unpack_frames(body)
        message = msgpack.loads(frames[0], raw=False) if frames else None
    except Exception:               # noqa: BLE001 - anything that is not Dask's framing
        message = None
    if isinstance(message, dict) and "pickle-protocol" in message:
        return None
    return f"sent {n} bytes that are not Dask's handshake"


def _answers_tls(host: str, port: int, seconds: float) -> str:
    """What a server that greets nobody answers a TLS ClientHello with:
    ``"tls"``, ``"http"``, ``"other: ..."`` or ``"silent"``."""
    ctx = ssl.create_default_context()
    ctx.check_hostname = False
    ctx.verify_mode = ssl.CERT_NONE
    incoming, outgoing = ssl.MemoryBIO(), ssl.MemoryBIO()
    tls = ctx.wrap_bio(incoming, outgoing)
    with contextlib.suppress(ssl.SSLWantReadError):
        tls.do_handshake()
    try:
        with socket.create_connection((host, port), timeout=seconds) as sock:
            sock.sendall(outgoing.read())
            reply = sock.recv(256)
    except OSError:
        return "silent"
    if reply[:1] in (b"\x15", b"\x16"):          # a TLS alert or handshake record
        return "tls"
    if reply.startswith(b"HTTP/") or reply.lstrip().lower().startswith((b"<!doctype html", b"<html")):
        return "http: " + reply.split(b"\r\n")[0].split(b"\n")[0].decode("latin-1")
    return f"other: {shown(reply[:40].decode('latin-1'))}" if reply else "silent"


def probe_scheduler(address: str, security=None, seconds: float = PROBE_SECONDS) -> None:
    """Raise :class:`SweepError` (one line) unless a Dask scheduler answers at
    ``address`` (``tcp://`` or ``tls://`` with ``security``) within ``seconds``."""
    scheme, host, port = parse_address(address)
    where = f"--scheduler {address}"
    context = None
    if scheme == "tls":
        context = _client_context(security, where)
    try:
        sock = socket.create_connection((host, port), timeout=seconds)
    except OSError as exc:
        raise SweepError(f"{where}: no Dask scheduler answers there ({exc.strerror or type(exc).__name__})") from None
    deadline = time.monotonic() + seconds
    with contextlib.closing(sock):
        if context is not None:
            try:
                sock = context.wrap_socket(sock, server_hostname=host)
            except ssl.SSLCertVerificationError as exc:
                raise SweepError(f"{where}: the scheduler's TLS certificate is not trusted by the CA given "
                                 f"({exc.verify_message or exc.reason})") from None
            except (ssl.SSLError, OSError) as exc:
                plain = _plain_dask(host, port, seconds)
                if plain:
                    raise SweepError(f"{where}: answers without TLS (a plain Dask scheduler): use "
                                     f"tcp://{host}:{port}") from None
                why = exc.reason if isinstance(exc, ssl.SSLError) and exc.reason else (
                    "no answer" if isinstance(exc, TimeoutError) else str(exc))
                raise SweepError(f"{where}: TLS handshake failed ({why})") from None
        sock.settimeout(max(deadline - time.monotonic(), 0.1))
        try:
            instead = _greeting(sock)
        except TimeoutError:
            instead = "silent"
        except OSError as exc:
            instead = f"failed ({exc.strerror or type(exc).__name__})"
    if instead is None:
        return
    if instead == "silent" and scheme == "tcp":
        answer = _answers_tls(host, port, min(seconds, 2.0))
        if answer == "tls":
            raise SweepError(f"{where}: answers with TLS: use tls://{host}:{port} with --tls-ca-file, "
                             f"--tls-cert and --tls-key (or Dask's distributed.comm.tls configuration)")
        if answer.startswith("http"):
            raise SweepError(f"{where}: an HTTP server answers there ({shown(answer[6:])}), not a Dask "
                             f"scheduler (Dask's port is usually 8786, its dashboard's 8787)")
        if answer.startswith("other"):
            raise SweepError(f"{where}: not a Dask scheduler: it greets nobody and answers a TLS greeting "
                             f"with {answer[7:]}")
    if instead == "silent":
        raise SweepError(f"{where}: not a Dask scheduler: it sent nothing within {seconds:g} s (a Dask "
                         f"scheduler greets a new connection at once)")
    raise SweepError(f"{where}: not a Dask scheduler: it {instead}")


def _plain_dask(host: str, port: int, seconds: float) -> bool:
    try:
        with socket.create_connection((host, port), timeout=seconds) as sock:
            return _greeting(sock) is None
    except OSError:
        return False


def security(ca_file: str | None = None, cert: str | None = None, key: str | None = None):
    """A :class:`distributed.security.Security` for a client of a TLS scheduler:
    from the files given, or (none given) from Dask's configuration."""
    from distributed.security import Security

    given = {"--tls-ca-file": ca_file, "--tls-cert": cert, "--tls-key": key}
    if not any(given.values()):
        return Security()
    for option, path in given.items():
        if path is not None and not os.path.isfile(path):
            raise SweepError(f"{option} {shown(path)}: file not found")
    if ca_file is None or cert is None:
        raise SweepError("--tls-ca-file and --tls-cert: both needed for TLS (the CA that signed the "
                         "scheduler's certificate, this client's certificate; --tls-key if the key is "
                         "in a file of its own)")
    return Security(tls_ca_file=ca_file, tls_client_cert=cert, tls_client_key=key, require_encryption=True)


def _client_context(sec, where: str) -> ssl.SSLContext:
    """The SSL context of ``sec`` (a Security; None: Dask's configuration) for a client."""
    from distributed.security import Security

    sec = Security() if sec is None else sec
    if not isinstance(sec, Security):
        raise SweepError(f"{where}: security must be a distributed.security.Security, got {shown(sec)}")
    try:
        context = sec.get_connection_args("client")["ssl_context"]
    except (OSError, ssl.SSLError, ValueError) as exc:
        raise SweepError(f"{where}: the TLS files cannot be used ({getattr(exc, 'strerror', None) or exc})") from None
    if context is None:
        raise SweepError(f"{where}: TLS needs the CA file and this client's certificate: --tls-ca-file, "
                         f"--tls-cert (and --tls-key), or Dask's configuration distributed.comm.tls.ca-file, "
                         f"distributed.comm.tls.client.cert")
    return context


# ---------------------------------------------------------------- the client

def _serve_local_cluster(workers: int, config: dict, conn) -> None:
    """The local cluster's process: start a LocalCluster of ``workers`` worker
    processes with ``config``, send its address through ``conn``, and close it
    when the client says so or is gone."""
    try:
        import dask
        from distributed import LocalCluster

        dask.config.set(config)
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL)
    except Exception as exc:       # noqa: BLE001 - the client says it in one line
        conn.send(("error", f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}"))
        return
    conn.send(("address", cluster.scheduler_address))
    order = "stop"
    with contextlib.suppress(EOFError, OSError):
        order = conn.recv()        # "stop", "kill", or the client closed its end
    if order == "kill":            # after an interruption: the workers at once, reaped, and out
        import multiprocessing
        workers = multiprocessing.active_children()
        for w in workers:
            w.kill()
        for w in workers:
            w.join(2.0)
        os._exit(0)
    with contextlib.suppress(Exception):
        cluster.close(timeout=CLOSE_SECONDS / 2)


class LocalClusterProcess:
    """A LocalCluster in a process of its own, deaf to SIGINT (see the module's docstring)."""

    def __init__(self, workers: int, config: dict):
        import multiprocessing
        from multiprocessing import resource_tracker

        # the resource tracker (started here for the spawned process) would warn, at the end of a
        # cluster stopped at once after an interruption, of the semaphores it left: not the user's news
        sys.warnoptions.append("ignore:resource_tracker:UserWarning")
        try:
            resource_tracker.ensure_running()
        finally:
            sys.warnoptions.remove("ignore:resource_tracker:UserWarning")
        ctx = multiprocessing.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve_local_cluster, args=(workers, config, child),
                                   name="dualsteer-local-cluster")
        with _sigint_ignored():     # only while the process starts: it inherits the ignored SIGINT
            self.process.start()
        child.close()
        self.up = False

    def address(self) -> str:
        """The scheduler's address, when the cluster is up (the wait can be interrupted)."""
        while not self.conn.poll(0.1):
            if not self.process.is_alive():
                raise SweepError(f"the local Dask cluster did not start (its process exited with code "
                                 f"{self.process.exitcode})")
        try:
            kind, value = self.conn.recv()
        except (EOFError, OSError):
            raise SweepError("the local Dask cluster did not start (its process closed the connection)") from None
        if kind != "address":
            raise SweepError(f"the local Dask cluster did not start ({value})")
        self.up = True
        return value

    def close(self, at_once: bool = False) -> None:
        """Stop the cluster within CLOSE_SECONDS, else (or ``at_once``: after an
        interruption, nothing left to finish) terminate, then kill its process;
        its workers exit when their parent is gone."""
        if self.up:                 # (a cluster still starting listens to nobody)
            with contextlib.suppress(OSError, ValueError):
                self.conn.send("kill" if at_once else "stop")
            self.process.join(3.0 if at_once else CLOSE_SECONDS)
        for stop in (self.process.terminate, self.process.kill):
            if not self.process.is_alive():
                break
            stop()
            self.process.join(2.0)
        with contextlib.suppress(OSError):
            self.conn.close()


@contextlib.contextmanager
def _sigint_ignored():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _close_client(client) -> None:
    """Close a client within CLOSE_SECONDS (in a helper thread: a broken connection cannot hang it)."""
    if client is None:
        return

    def close():
        with contextlib.suppress(Exception):
            client.close(timeout=CLOSE_SECONDS / 2)
    closer = threading.Thread(target=close, daemon=True, name="dualsteer-close-client")
    closer.start()
    closer.join(CLOSE_SECONDS)


@contextlib.contextmanager
def connect(scheduler: str | None, workers: int | None, security=None):
    """A Dask client: on an existing scheduler (by address, checked first by
    :func:`probe_scheduler`; ``security`` for ``tls://``), or on a new local
    cluster of ``workers`` single-threaded worker processes (default: one per
    core) in a process of its own (:class:`LocalClusterProcess`), closed again
    at the end (bounded in time)."""
    from distributed import Client

    if scheduler:
        if not isinstance(scheduler, str):
            raise SweepError(f"--scheduler: an address tcp://HOST:PORT or tls://HOST:PORT, got {shown(scheduler)}")
        if security is not None and not scheduler.startswith("tls://"):
            raise SweepError(f"--scheduler {scheduler}: the TLS options need a tls:// address")
        probe_scheduler(scheduler, security)
        try:
            client = Client(scheduler, timeout=f"{PROBE_SECONDS * 2:g}s",
                            **({"security": security} if security is not None else {}))
        except Exception as exc:       # noqa: BLE001 - OSError, TimeoutError, ssl and Dask's own errors
            text = " ".join(str(exc).split())[:200]
            raise SweepError(f"--scheduler {scheduler}: Dask could not connect ({type(exc).__name__}: "
                             f"{text})") from None
        try:
            yield client
        finally:
            _close_client(client)
        return
    n = workers or os.cpu_count() or 1
    if n > max_local_workers():
        raise SweepError(f"--workers: at most {max_local_workers()} worker processes on this machine "
                         f"(4 per core), got {n}")
    cluster = LocalClusterProcess(n, LOCAL_CLUSTER_CONFIG)
    client, interrupted = None, True
    try:
        client = Client(cluster.address(), timeout=f"{CLOSE_SECONDS:g}s")
        yield client
        interrupted = False
    except Exception:
        interrupted = False         # an error of the sweep: close in order
        raise
    finally:
        if interrupted:             # a signal (KeyboardInterrupt): the cluster first, at once
            cluster.close(at_once=True)
            _close_client(client)
        else:
            _close_client(client)
            cluster.close()
