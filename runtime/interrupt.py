"""Stopping a long command by a signal (Ctrl-C, SIGTERM).

Inside :func:`stop_on_signals`, SIGINT and SIGTERM raise :class:`Interrupted`
in the main thread, except inside :func:`deferred` blocks (writing a file that
must not be left half-written), where the signal waits until the block ends.

The ``dualsteer`` command runs every command inside :func:`stop_on_signals`
and turns :class:`Interrupted` into one line and exit code 130 (SIGINT) or 143
(SIGTERM) (docs/errors.md).

Compiled code that calls back into Python can swallow the exception: CasADi
checks for signals while IDAS integrates and turns the handler's exception
into a failed call (a ``RuntimeError``).  The signal is therefore also
recorded, and code that catches a failure of such a call asks
:func:`raise_if_pending` first, so that an interruption is never mistaken for
a solver failure (or, in a fit, for a rejected step).
"""
from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """The command was stopped by a signal; ``exit_code`` is 128 + the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.outcome = "nothing written"      # what the command leaves (its last line says it)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name


class _State:
    pending: int | None = None      # the signal received and not yet raised to the command
    depth = 0                       # nesting of deferred() blocks
    installed = 0                   # nesting of stop_on_signals()


_STATE = _State()


def _handler(signum, frame):
    _STATE.pending = signum
    if not _STATE.depth:
        raise Interrupted(signum)


def pending() -> int | None:
    """The signal received inside :func:`stop_on_signals`, if any."""
    return _STATE.pending


def raise_if_pending() -> None:
    """Raise :class:`Interrupted` if a signal has arrived (call it where a
    failure of compiled code is caught: the failure may be the interruption)."""
    if _STATE.pending is not None:
        raise Interrupted(_STATE.pending)


@contextlib.contextmanager
def stop_on_signals():
    """SIGINT and SIGTERM raise :class:`Interrupted` while the block runs (main
    thread only; elsewhere the block runs unchanged)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, _handler) for s in SIGNALS}
    _STATE.installed += 1
    try:
        yield
    finally:
        _STATE.installed -= 1
        for s, h in old.items():
            signal.signal(s, h)
        if not _STATE.installed:
            _STATE.pending = None


class _QuietAfterSignal:
    """A text stream that passes writes on until a signal has arrived, and drops
    them after it (what compiled code and libraries print while the command
    stops: CasADi's "res failed: KeyboardInterrupt", SUNDIALS' "the residual
    function failed")."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        if _STATE.pending is not None:
            return len(text)
        return self._stream.write(text)

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextlib.contextmanager
def quiet_after_signal():
    """``sys.stderr`` silent from the moment a signal arrives until the block ends
    (the command then says in one line that it was interrupted)."""
    import sys

    stream = sys.stderr
    sys.stderr = _QuietAfterSignal(stream)
    try:
        yield
    finally:
        sys.stderr = stream


@contextlib.contextmanager
def ignored():
    """SIGINT and SIGTERM ignored while the block runs (main thread only): for the
    last words of a command that is stopping already (a second Ctrl-C while the
    message is printed changes nothing)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, signal.SIG_IGN) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred():
    """A block that a signal does not interrupt: it raises when the block ends."""
    _STATE.depth += 1
    try:
        yield
    finally:
        _STATE.depth -= 1
        if not _STATE.depth:
            raise_if_pending()
