"""The small checks of a user's table (a calibration file, a sweep file): each
rejection one line, ``<file>: key '<key>': <what is allowed>, got <value>``,
raised as the loader's own :class:`~dualsteer.runtime.errors.InputError`."""
from __future__ import annotations

from ..errors import InputError, finite_number, quoted, shown


class KeyChecks:
    """Checks of the values of one file (``where``: its name in messages), raising ``error``."""

    def __init__(self, where: str, error: type[InputError] = InputError):
        self.where = where
        self.error = error

    def fail(self, key: str | None, what: str):
        raise self.error(f"{self.where}: key {quoted(key)}: {what}" if key is not None else f"{self.where}: {what}")

    def table(self, value, key: str, allowed: set | None = None, what: str = "") -> dict:
        if not isinstance(value, dict):
            self.fail(key, f"must be a table{f' ({what})' if what else ''}, got {shown(value)}")
        if allowed is not None:
            bad = sorted(set(value) - allowed)
            if bad:
                self.fail(f"{key}.{bad[0]}" if key else bad[0], f"unknown (allowed: {', '.join(sorted(allowed))})")
        return value

    def number(self, value, key: str, positive: bool = False) -> float:
        if not finite_number(value):
            self.fail(key, f"must be a finite number, got {shown(value)}")
        if positive and value <= 0:
            self.fail(key, f"must be > 0, got {shown(value)}")
        return float(value)

    def integer(self, value, key: str, minimum: int = 1) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            self.fail(key, f"must be an integer >= {minimum}, got {shown(value)}")
        return value

    def string(self, value, key: str, what: str) -> str:
        if not isinstance(value, str) or not value.strip() or "\0" in value:
            self.fail(key, f"{what} (a string), got {shown(value)}")
        return value

    def flag(self, value, key: str) -> bool:
        if not isinstance(value, bool):
            self.fail(key, f"must be true or false, got {shown(value)}")
        return value

    def string_list(self, value, key: str) -> list[str]:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(key, f"must be a list of names, got {shown(value)}")
        if len(set(value)) != len(value):
            self.fail(key, "lists a name twice")
        return value
