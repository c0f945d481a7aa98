"""Reading a user's text file (TOML, JSON) with every failure turned into one
line naming the file: missing, a folder, unreadable, not UTF-8, not valid
syntax, nested too deeply."""
from __future__ import annotations

import csv
import json
import tomllib
from pathlib import Path

from ..errors import InputError


def path_kind(path) -> str:
    """What a user's path names: ``"file"``, ``"folder"``, ``"missing"`` or
    ``"unusable"`` (a name too long, a NUL byte, a folder that may not be
    looked into): for checks before a file is read, which must not raise."""
    try:
        p = Path(path)
        return "file" if p.is_file() else "folder" if p.is_dir() else "missing"
    except (OSError, ValueError, TypeError):
        return "unusable"


def read_text(path: Path, error: type[InputError] = InputError, what: str = "file") -> str:
    """The file's text (UTF-8), or ``error`` with one line naming the file."""
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not a {what}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or type(exc).__name__})") from None
    except ValueError as exc:                    # e.g. an embedded NUL byte in the name
        raise error(f"{path!r}: not a usable file name ({exc})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(f"{path}: line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at "
                    f"offset {exc.start})") from None


def read_toml(path: Path, error: type[InputError] = InputError) -> dict:
    """A TOML file as a table, or ``error`` with one line naming the file."""
    text = read_text(path, error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = f"at line {text.count(chr(10)) + 1}, the end of the file"
        raise error(f"{path}: not valid TOML ({str(exc).replace('at end of document', where)})") from None
    except RecursionError:
        raise error(f"{path}: not valid TOML (nested too deeply)") from None


def read_json(path: Path, error: type[InputError] = InputError):
    """A JSON file's value, or ``error`` with one line naming the file."""
    text = read_text(path, error)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise error(f"{path}: not valid JSON (nested too deeply)") from None


def read_csv(path: Path, error: type[InputError] = InputError, what: str = "file") -> list[list[str]]:
    """A CSV file's rows (cells as text), or ``error`` with one line naming the file."""
    text = read_text(path, error, what)
    try:
        return list(csv.reader(text.splitlines()))
    except csv.Error as exc:
        raise error(f"{path}: not valid CSV ({exc})") from None
