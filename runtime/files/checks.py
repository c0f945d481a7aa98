"""The checks of a user's file that its schema (:mod:`.schema`) cannot declare
(a sweep's keys of the model family): each rejection one line, ``<file>: key
'<key>': <what is allowed>, got <value>``, raised as the loader's own
:class:`~dualsteer.runtime.errors.InputError`."""
from __future__ import annotations

from ..errors import InputError, quoted, shown


class KeyChecks:
    """Checks of the values of one file (``where``: its name in messages), raising ``error``."""

    def __init__(self, where: str, error: type[InputError] = InputError):
        self.where = where
        self.error = error

    def fail(self, key: str | None, what: str):
        raise self.error(f"{self.where}: key {quoted(key)}: {what}" if key is not None else f"{self.where}: {what}")

    def string_list(self, value, key: str) -> list[str]:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(key, f"must be a list of names, got {shown(value)}")
        if len(set(value)) != len(value):
            self.fail(key, "lists a name twice")
        return value
