"""Ctrl-C (SIGINT) and SIGTERM stop every long command (issue 20): started as
a subprocess, signalled while it is inside its long work (the integrator, the
fit's line search, the study's Newton solves, a sweep's runs), each exits with
130 (143) within a few seconds, prints one line on stderr, and leaves no
output folder that looks complete (a sweep: one that --resume continues).

The subprocess runs the command through a small wrapper that marks, in a file,
the moment the long work starts (the first call of the integrator, or of the
study's solver); the test sends the signal a moment after that."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SECONDS = 3.0          # from the signal to the exit, on a loaded machine (measured: 0.3 to 2.3 s)

WRAPPER = textwrap.dedent('''
    import os, sys
    marker, where, calls = sys.argv[1], sys.argv[2], int(sys.argv[3])
    seen = [0]

    def mark():
        seen[0] += 1
        if seen[0] == calls:
            open(marker, "w").close()

    def marked(function):
        def wrapper(*args, **kwargs):
            mark()
            return function(*args, **kwargs)
        return wrapper

    if where == "casadi":                   # IDAS: every call of an integrator
        import casadi

        class Marked:
            def __init__(self, f):
                self._f = f
            def __call__(self, *args, **kwargs):
                mark()
                return self._f(*args, **kwargs)
            def __getattr__(self, name):
                return getattr(self._f, name)
        real = casadi.integrator
        casadi.integrator = lambda *a, **k: Marked(real(*a, **k))
    elif where == "ida":                    # scikit-sundae's IDA: its first step
        import sksundae.ida

        class MarkedIDA:
            def __init__(self, *a, **k):
                self._s = real(*a, **k)
            def step(self, *a, **k):
                mark()
                return self._s.step(*a, **k)
            def __getattr__(self, name):
                return getattr(self._s, name)
        real = sksundae.ida.IDA
        sksundae.ida.IDA = MarkedIDA
    elif where != "none":                   # module:function
        import importlib
        module, _, name = where.partition(":")
        owner, _, attr = name.rpartition(".")
        target = importlib.import_module(module)
        if owner:
            target = getattr(target, owner)
        setattr(target, attr, marked(getattr(target, attr)))
    from dualsteer.cli import main
    sys.exit(main(sys.argv[4:]))
''')


def interrupt(tmp_path, args, where, sig=signal.SIGINT, calls=1, after=0.5, wait_for=None, cwd=ROOT):
    """Run ``dualsteer ARGS``, send ``sig`` ``after`` s past the ``calls``-th call of
    ``where`` (or once ``wait_for(process)`` is true); returns (exit code, stderr lines, seconds)."""
    marker = tmp_path / "inside"
    proc = subprocess.Popen([sys.executable, "-c", WRAPPER, str(marker), where, str(calls), *map(str, args)],
                            cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 300
    ready = (lambda: wait_for(proc)) if wait_for else marker.exists
    while not ready() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, f"finished before the signal: {proc.communicate()}"
    time.sleep(after)
    tic = time.monotonic()
    os.killpg(proc.pid, sig) if sig == signal.SIGINT else proc.send_signal(sig)   # Ctrl-C: the whole group
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"{args[0]} did not stop within 60 s of {sig.name}: {proc.communicate()}")
    return proc.returncode, err.strip().splitlines(), time.monotonic() - tic


def assert_stopped(code, lines, seconds, command, sig=signal.SIGINT, outcome="nothing written"):
    assert code == 128 + sig, (code, lines)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"dualsteer: {command} interrupted ({sig.name}); {outcome}"), lines
    assert seconds < SECONDS, f"{command} took {seconds:.2f} s to stop"
    print(f"{command}: stopped {seconds:.2f} s after {sig.name}")


@pytest.fixture(scope="module")
def long_toy(tmp_path_factory):
    """A 600 s toy run (about 10 s of IDA), and a calibration of a 60 s test."""
    from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
    from dualsteer.runtime.simulation import simulate
    folder = tmp_path_factory.mktemp("long")
    base = 'model = "toy"\nparams = "toy"\noutput_rate = 50.0\n[inputs]\nvalve_boom = { kind = "sine", ' \
           'amplitude = 0.6, frequency = 0.5, offset = 0.1 }\n'
    (folder / "long.toml").write_text('name = "long"\nduration = 600.0\n' + base)
    (folder / "minute.toml").write_text('name = "minute"\nduration = 60.0\n' + base)
    run = simulate(folder / "minute.toml", backend="casadi")
    run.write(folder / "run", plots=False)
    sensors = load_sensors(None, run.model)
    write_measurement(measure(run, sensors), sensors, folder / "data", source=str(folder / "run"))
    (folder / "calib.toml").write_text('params = "toy"\n[[tests]]\nscenario = "minute.toml"\n'
                                       'measured = "data/measured.csv"\n[free."bodies.V2.mass"]\nmin = 50.0\n'
                                       'max = 300.0\n[channels.theta]\nnoise = 0.001\n[channels.p_boom_A]\n'
                                       'noise = 5e4\n')
    (folder / "fast.toml").write_text('[sensors.angle]\nchannels = ["theta", "p_boom_A", "p_boom_B"]\n'
                                      'noise = 0.001\nrate = 20000.0\n')
    return folder


@pytest.mark.parametrize("backend, where, sig", [("numba", "ida", signal.SIGINT), ("casadi", "casadi", signal.SIGTERM)])
def test_simulate_stops(long_toy, tmp_path, backend, where, sig):
    out = tmp_path / "out"
    code, lines, seconds = interrupt(tmp_path, ["simulate", long_toy / "long.toml", "--backend", backend, "--out",
                                                out, "--quiet", "--no-plots"], where, sig)
    assert_stopped(code, lines, seconds, "simulate", sig)
    assert not out.exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_sensitivity_stops(long_toy, tmp_path, sig):
    out = tmp_path / "out"
    code, lines, seconds = interrupt(tmp_path, ["sensitivity", long_toy / "long.toml", "--wrt", "bodies.V2.mass",
                                                "--out", out, "--no-plots"], "casadi", sig)
    assert_stopped(code, lines, seconds, "sensitivity", sig)
    assert not out.exists()


def test_identifiability_stops(long_toy, tmp_path):
    out = tmp_path / "report.md"
    code, lines, seconds = interrupt(tmp_path, ["identifiability", long_toy / "long.toml", "--wrt", "bodies.V2.mass",
                                                "--out", out], "casadi")
    assert_stopped(code, lines, seconds, "identifiability")
    assert not out.exists()


@pytest.mark.parametrize("calls", [1, 3])
def test_calibrate_stops_and_does_not_take_the_signal_for_a_rejected_step(long_toy, tmp_path, calls):
    """The issue: CasADi turned the KeyboardInterrupt into a solver failure, the line
    search took it for a rejected step, and the fit went on to "fitted", exit 0."""
    out = tmp_path / "fit"
    code, lines, seconds = interrupt(tmp_path, ["calibrate", long_toy / "calib.toml", "--out", out, "--quiet"],
                                     "casadi", calls=calls, after=0.2)
    assert_stopped(code, lines, seconds, "calibrate")
    assert not out.exists()


def test_measure_stops(long_toy, tmp_path):
    out = tmp_path / "measured"
    code, lines, seconds = interrupt(tmp_path, ["measure", long_toy / "run", "--sensors", long_toy / "fast.toml",
                                                "--out", out], "dualsteer.calibration.data:Measurement.write_csv")
    assert_stopped(code, lines, seconds, "measure")
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".dualsteer-")]


def test_stability_stops(tmp_path):
    out = tmp_path / "stability"
    code, lines, seconds = interrupt(tmp_path, ["stability", "vega85", "--speeds", "0.5:10:0.02", "--out", out],
                                     "dualsteer.studies.stability.locus:steady_state", calls=3)
    assert_stopped(code, lines, seconds, "stability")
    assert not out.exists()


def test_tipover_stops(tmp_path):
    out = tmp_path / "tipover"
    code, lines, seconds = interrupt(tmp_path, ["tipover", "--out", out], "dualsteer.studies.tipover:_scan",
                                     sig=signal.SIGTERM, after=1.0)
    assert_stopped(code, lines, seconds, "tipover", signal.SIGTERM)
    assert not out.exists()


def test_headland_stops(tmp_path):
    """dualsteer headland (driving/headland_cli.py), interrupted in its second closed-loop turn."""
    study = tmp_path / "h.toml"
    study.write_text('spacing = 2.5\nspeed = 1.0\nmodes = ["both"]\npatterns = ["U"]\n')
    out = tmp_path / "headland"
    code, lines, seconds = interrupt(tmp_path, ["headland", study, "--out", out],
                                     "dualsteer.driving.headland:turn_run", calls=2, after=0.3)
    assert_stopped(code, lines, seconds, "headland")
    assert not out.exists()


SWEEP = """
name = "signals"
params = "toy"
scenarios = [{ file = "toy_lift", duration = 2.0 }]
[vary]
method = "grid"
[vary.parameters]
"cylinders.P1.bore" = { min = 0.035, max = 0.045, count = 10 }
"circuit.boom.pump_flow" = { min = 0.6e-4, max = 1.4e-4, count = 10 }
[results]
metrics = ["peak_pressure"]
keep = ["theta"]
[execution]
workers = 2
"""


@pytest.mark.parametrize("moment", ["cluster starting", "runs written"])
def test_sweep_stops_at_a_ctrl_c_without_worker_tracebacks_and_resumes(tmp_path, moment):
    """The issue: after an early Ctrl-C the sweep hung (3 of 6 tries), once left a
    folder that --resume refused, and its workers printed about 30 lines of
    tracebacks.  The Ctrl-C goes to the whole process group, workers included."""
    import psutil
    spec = tmp_path / "signals.toml"
    spec.write_text(SWEEP)
    out = tmp_path / "out"

    def cluster_up_or_rows(proc):
        if moment == "runs written":
            return (out / "runs").is_dir() and any((out / "runs").glob("part-*.parquet"))
        spawned = 0                         # the local cluster's process and its workers
        for p in psutil.Process(proc.pid).children(recursive=True):
            try:
                spawned += "spawn_main" in " ".join(p.cmdline())
            except psutil.Error:
                pass
        return spawned >= 2

    code, lines, seconds = interrupt(tmp_path, ["sweep", spec, "--out", out, "--quiet", "--no-plots"], "none",
                                     wait_for=cluster_up_or_rows, after=0.0)
    assert code == 130 and len(lines) == 1, lines
    assert seconds < 2 * SECONDS, f"the sweep took {seconds:.2f} s to stop"
    if out.exists():
        assert "--resume" in lines[0] and not (out / "runs.parquet").exists()
        r = subprocess.run([sys.executable, "-m", "dualsteer", "sweep", str(spec), "--out", str(out), "--quiet",
                            "--no-plots", "--resume"], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        assert "signals: 100 runs: 100 complete" in r.stdout
    else:
        assert lines[0].endswith("nothing written"), lines
    print(f"sweep ({moment}): stopped {seconds:.2f} s after SIGINT")
