"""The error convention of every loader and command: bad input (a parameter
file, scenario, measured-data file, run folder or option) raises an
:class:`InputError` whose message is one line naming the file, the key and what
is allowed.  Commands print it as ``dualsteer: error: <message>`` and exit 2
(see docs/errors.md)."""
from __future__ import annotations

import math
import reprlib

_SHORT = reprlib.Repr()
_SHORT.maxstring = 60
_SHORT.maxother = 60
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxdict = 6
_SHORT.maxlevel = 2
_SHORT.maxlong = 24


class InputError(ValueError):
    """Bad input; ``str(error)`` is one line: file, key, what is allowed.
    (Control characters in the message, e.g. from a file name or a value, are
    escaped, so that it stays one line whatever the input.)"""

    def __init__(self, message: object = "", *args):
        super().__init__(_one_line(str(message)), *args)


def finite_number(value) -> bool:
    """A finite int or float read from a file (bools, strings, dates, NaN, inf and
    ints beyond float range are not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:          # an int too large for a float
        return False


def _one_line(text: str) -> str:
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == " " else repr(c)[1:-1] for c in text)


def _plain(value):
    """numpy scalars and arrays as Python numbers and lists (so that messages say
    ``1.5``, not ``np.float64(1.5)``)."""
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)) and any(type(v).__module__ == "numpy" for v in value):
        return type(value)(_plain(v) for v in value)
    return value


def shown(value) -> str:
    """A short, one-line ``repr`` of a value from a file, for error messages
    (long strings and lists are abbreviated with ``...``; at most 120 characters;
    numpy numbers as plain ones)."""
    text = _SHORT.repr(_plain(value))
    return text if len(text) <= 120 else text[:110] + "..." + text[-7:]


def reason(exc: Exception) -> str:
    """Another loader's one-line message without its file, ``"<key>: <what is
    allowed>"``, to be said under the key of the file that caused it."""
    text = str(exc)
    marker = text.find(": key ")
    if marker >= 0:
        rest = text[marker + 6:]
        colon = rest.find(": ")
        if colon >= 0:
            return f"{rest[:colon].strip(chr(39))}: {rest[colon + 2:]}"
    return text


def quoted(key) -> str:
    """A key from a file as it appears in messages: ``'cylinders.P1.bore'``
    (in single quotes and escaped, so that a key holding a newline stays on one
    line; abbreviated when long)."""
    text = _SHORT.repr(str(key))
    if text.startswith('"'):                   # repr chose double quotes: the key holds a '
        text = "'" + text[1:-1].replace("'", "\\'") + "'"
    return text
