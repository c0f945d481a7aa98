"""The stop-on-signal primitive of every command (runtime/interrupt.py): a
signal raises Interrupted (exit code 128 + its number) at once, waits in a
deferred block, stays pending for code that catches a failure of compiled code
(raise_if_pending), and silences stderr from its arrival."""
import io
import os
import signal
import sys

import pytest
from dualsteer.runtime.interrupt import (
    Interrupted,
    deferred,
    ignored,
    pending,
    quiet_after_signal,
    raise_if_pending,
    stop_on_signals,
)


def _send(sig):
    os.kill(os.getpid(), sig)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_raises_interrupted_with_its_exit_code(sig, code):
    with pytest.raises(Interrupted) as info:
        with stop_on_signals():
            _send(sig)
            for _ in range(10**7):     # the handler runs at the next bytecode
                pass
    assert info.value.exit_code == code and info.value.name == signal.Signals(sig).name
    assert isinstance(info.value, KeyboardInterrupt) and pending() is None
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_deferred_block_finishes_before_the_signal_raises():
    done = []
    with pytest.raises(Interrupted):
        with stop_on_signals():
            with deferred():
                _send(signal.SIGTERM)
                sum(range(10**6))
                done.append("whole")
    assert done == ["whole"]


def test_a_swallowed_signal_is_raised_where_a_failure_is_caught():
    """What CasADi does: the handler's exception becomes a RuntimeError of the call."""
    with pytest.raises(Interrupted) as info:
        with stop_on_signals():
            try:
                try:
                    _send(signal.SIGINT)
                    sum(range(10**6))
                except Interrupted:
                    raise RuntimeError("res failed: KeyboardInterrupt") from None
            except RuntimeError:
                raise_if_pending()
                pytest.fail("the failure was taken for a solver failure")
    assert info.value.exit_code == 130


def test_stderr_is_quiet_from_the_signal_on(monkeypatch):
    buffer = io.StringIO()
    monkeypatch.setattr(sys, "stderr", buffer)
    with pytest.raises(Interrupted):
        with stop_on_signals(), quiet_after_signal():
            print("before", file=sys.stderr)
            try:
                _send(signal.SIGINT)
                sum(range(10**6))
            finally:
                print("res failed: KeyboardInterrupt", file=sys.stderr)
    assert buffer.getvalue() == "before\n" and sys.stderr is buffer


def test_ignored_signals_change_nothing():
    with stop_on_signals():
        with ignored():
            _send(signal.SIGINT)
            sum(range(10**6))
        assert pending() is None


def test_the_dispatcher_turns_an_interruption_into_one_line(monkeypatch, capsys):
    import dualsteer.runtime.cli as runtime_cli

    from dualsteer.cli import main

    def interrupted(command, args):
        print("CasADi: res failed: KeyboardInterrupt", file=sys.stderr)     # before the signal: kept
        _send(signal.SIGTERM)
        sum(range(10**7))
        pytest.fail("not interrupted")
    monkeypatch.setattr(runtime_cli, "run", interrupted)
    assert main(["simulate", "toy_lift"]) == 143
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "dualsteer: simulate interrupted (SIGTERM); nothing written" and len(err) == 2
    monkeypatch.setattr(runtime_cli, "run", lambda command, args: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert main(["simulate", "toy_lift"]) == 130
    assert capsys.readouterr().err.strip() == "dualsteer: simulate interrupted (SIGINT); nothing written"
