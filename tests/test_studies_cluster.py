"""A sweep on an existing Dask cluster: a separate `dask scheduler` and two
`dask worker` processes on loopback, reached with --scheduler; each worker
loads the model once and runs several of the sweep's runs."""
import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
DASK = Path(sys.executable).parent / "dask"

SWEEP = """
name = "on_a_cluster"
params = "toy"
scenarios = [{ file = "toy_lift", duration = 1.0 }]
[vary]
method = "grid"
[vary.parameters]
"cylinders.P1.bore" = { values = [0.035, 0.040, 0.045] }
"circuit.boom.pump_flow" = { min = 0.6e-4, max = 1.4e-4, count = 4 }
[results]
metrics = ["peak_pressure"]
keep = ["theta"]
[execution]
runs_per_task = 1
"""


def _stop(procs):
    """Terminate the scheduler and worker processes (killed if they take a minute)."""
    for p in reversed(procs):
        p.terminate()
    for p in reversed(procs):
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@pytest.fixture
def dask_cluster(tmp_path):
    """`dask scheduler` + 2 x `dask worker` (one thread each), stopped afterwards."""
    from distributed import Client
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(info)], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 120
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert info.exists(), "the dask scheduler did not start"
        for _ in range(2):
            procs.append(subprocess.Popen([str(DASK), "worker", "--scheduler-file", str(info), "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard", "--death-timeout", "60"],
                                          cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(scheduler_file=str(info), timeout="30s") as client:
            client.wait_for_workers(2, timeout=180)
            address = client.scheduler.address
        yield address
    finally:
        _stop(procs)


def test_a_sweep_through_a_separate_scheduler_and_two_workers(dask_cluster, tmp_path):
    from distributed import Client
    from dualsteer.studies.sweep import runner
    assert dask_cluster.startswith("tcp://127.0.0.1:")
    path = tmp_path / "cluster.toml"
    path.write_text(SWEEP)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "dualsteer", "sweep", str(path), "--out", str(out), "--quiet",
                        "--no-plots", "--scheduler", dask_cluster], cwd=ROOT, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    runs = pd.read_parquet(out / "runs.parquet")
    assert list(runs["run"]) == list(range(12)) and (runs["status"] == "complete").all()
    assert runs["worker"].nunique() == 2            # both of the cluster's workers ran some
    with Client(dask_cluster, timeout="30s") as client:
        states = client.run(runner.worker_state)
    assert len(states) == 2
    digest = json.loads((out / "sweep.json").read_text())["digest"]
    for state in states.values():
        assert state["loads"] == {"toy/numba": 1}, state            # loaded once per worker ...
    assert sum(s["runs"][digest] for s in states.values()) == 12    # ... and reused for every run
    assert all(s["runs"][digest] >= 2 for s in states.values())


# -- issue 20: what --scheduler answers, checked; TLS ------------------------------------------

def _sweep_cli(tmp_path, *args):
    path = tmp_path / "cluster.toml"
    path.write_text(SWEEP)
    tic = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "dualsteer", "sweep", str(path), "--out", str(tmp_path / "out"),
                        "--quiet", "--no-plots", *args], cwd=ROOT, capture_output=True, text=True, timeout=600)
    return r, time.monotonic() - tic


def _refused(r, seconds, tmp_path, *words):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr[-2000:]
    assert all(w in lines[0] for w in words), lines[0]
    assert not (tmp_path / "out").exists()
    print(f"refused in {seconds:.1f} s: {lines[0]}")


def test_an_http_server_and_a_silent_socket_are_refused_in_one_line(tmp_path):
    """The issue: an HTTP server's "HTTP/1.1" was read as a frame length (a 3.07 EiB
    allocation), and a silent socket hung the sweep past 120 s."""
    import http.server
    import socket
    import threading

    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass
    http_server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=http_server.serve_forever, daemon=True).start()
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(8)
    try:
        r, seconds = _sweep_cli(tmp_path, "--scheduler", f"tcp://127.0.0.1:{http_server.server_address[1]}")
        _refused(r, seconds, tmp_path, "an HTTP server answers there", "not a Dask scheduler")
        r, seconds = _sweep_cli(tmp_path, "--scheduler", f"tcp://127.0.0.1:{silent.getsockname()[1]}")
        _refused(r, seconds, tmp_path, "not a Dask scheduler: it sent nothing within 5 s")
        assert seconds < 60
        r, seconds = _sweep_cli(tmp_path, "--scheduler", "tcp://127.0.0.1")
        _refused(r, seconds, tmp_path, "expected tcp://HOST:PORT or tls://HOST:PORT")
        r, seconds = _sweep_cli(tmp_path, "--tls-ca-file", "ca.pem")
        _refused(r, seconds, tmp_path, "only with --scheduler tls://")
    finally:
        http_server.shutdown()
        silent.close()


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    """A self-signed CA, a server and a client certificate signed by it (for 127.0.0.1),
    and another CA (made with the openssl command)."""
    import shutil
    if shutil.which("openssl") is None:
        pytest.skip("needs the openssl command")
    folder = tmp_path_factory.mktemp("tls")

    def openssl(*args):
        subprocess.run(["openssl", *args], cwd=folder, check=True, capture_output=True)
    for ca in ("ca", "other"):
        openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{ca}.key", "-out", f"{ca}.pem",
                "-days", "2", "-subj", f"/CN=dualsteer test {ca}")
    (folder / "ext.cnf").write_text("subjectAltName=IP:127.0.0.1,DNS:localhost\n")
    for who in ("server", "client"):
        openssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{who}.key", "-out", f"{who}.csr",
                "-subj", f"/CN={who}")
        openssl("x509", "-req", "-in", f"{who}.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial",
                "-out", f"{who}.pem", "-days", "2", "-extfile", "ext.cnf")
    return folder


@pytest.fixture(scope="module")
def tls_cluster(certificates, tmp_path_factory):
    """`dask scheduler --protocol tls` + one `dask worker`, with the test CA's certificates."""
    from distributed import Client
    from distributed.security import Security
    c = certificates
    folder = tmp_path_factory.mktemp("tls-cluster")
    info = folder / "scheduler.json"
    tls = ["--tls-ca-file", str(c / "ca.pem"), "--tls-cert", str(c / "server.pem"), "--tls-key", str(c / "server.key")]
    procs = [subprocess.Popen([str(DASK), "scheduler", "--protocol", "tls", *tls, "--host", "127.0.0.1", "--port",
                               "0", "--no-dashboard", "--scheduler-file", str(info)], cwd=folder,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 120
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen([str(DASK), "worker", address, *tls, "--nthreads", "1", "--nworkers", "1",
                                       "--no-dashboard", "--death-timeout", "60"], cwd=folder,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        sec = Security(tls_ca_file=str(c / "ca.pem"), tls_client_cert=str(c / "client.pem"),
                       tls_client_key=str(c / "client.key"), require_encryption=True)
        with Client(address, security=sec, timeout="30s") as client:
            client.wait_for_workers(1, timeout=180)
        yield address
    finally:
        _stop(procs)


def test_a_sweep_on_a_tls_cluster_with_a_self_signed_ca(tls_cluster, certificates, tmp_path):
    c = certificates
    assert tls_cluster.startswith("tls://127.0.0.1:")
    tls = ["--tls-ca-file", c / "ca.pem", "--tls-cert", c / "client.pem", "--tls-key", c / "client.key"]
    r, _ = _sweep_cli(tmp_path, "--scheduler", tls_cluster, *map(str, tls))
    assert r.returncode == 0, r.stderr[-3000:]
    runs = pd.read_parquet(tmp_path / "out" / "runs.parquet")
    assert len(runs) == 12 and (runs["status"] == "complete").all()


def test_tcp_at_a_tls_scheduler_and_an_untrusted_certificate_are_refused(tls_cluster, certificates, tmp_path):
    c = certificates
    port = tls_cluster.rsplit(":", 1)[1]
    r, seconds = _sweep_cli(tmp_path, "--scheduler", f"tcp://127.0.0.1:{port}")
    _refused(r, seconds, tmp_path, "answers with TLS: use tls://127.0.0.1:" + port, "--tls-ca-file")
    r, seconds = _sweep_cli(tmp_path, "--scheduler", tls_cluster)
    _refused(r, seconds, tmp_path, "TLS needs the CA file")
    r, seconds = _sweep_cli(tmp_path, "--scheduler", tls_cluster, "--tls-ca-file", str(c / "other.pem"),
                            "--tls-cert", str(c / "client.pem"), "--tls-key", str(c / "client.key"))
    _refused(r, seconds, tmp_path, "TLS certificate is not trusted by the CA given")
    r, seconds = _sweep_cli(tmp_path, "--scheduler", tls_cluster, "--tls-ca-file", str(c / "missing.pem"),
                            "--tls-cert", str(c / "client.pem"))
    _refused(r, seconds, tmp_path, "--tls-ca-file", "file not found")


def test_tls_at_a_plain_scheduler_is_refused(dask_cluster, certificates, tmp_path):
    c = certificates
    host_port = dask_cluster.split("://", 1)[1]
    r, seconds = _sweep_cli(tmp_path, "--scheduler", f"tls://{host_port}", "--tls-ca-file", str(c / "ca.pem"),
                            "--tls-cert", str(c / "client.pem"), "--tls-key", str(c / "client.key"))
    _refused(r, seconds, tmp_path, "answers without TLS (a plain Dask scheduler): use tcp://" + host_port)
