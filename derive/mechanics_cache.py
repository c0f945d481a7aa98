"""The cache of mechanics parts (derive/mechanics_part.py), keyed by their own
source hash, so that a circuit change re-derives only the circuit.

Key: SHA-256 of the derive/ sources the mechanics are made from (the modules
reachable by imports from derive/mechanics_part.py, this module and the
builder's mechanics stage, except derive/hydraulics/ and derive/circuits/; by
their syntax trees without docstrings, derive/sources.py), the model's builder
(``module.function`` of its mechanics stage), its options without ``circuit``,
the sympy and Python versions and the cache format.  A change of any of them is
another key: a stale entry is never found; a docstring or comment edit is not
a change.

Entries are files ``<folder>/<key>.mechanics``: a header line (format, key,
SHA-256 of the payload) and the pickled :class:`MechanicsPart`.  An entry that
does not read back (truncated, edited, another format, another key inside) is
reported and derived again, never used.  Writes are atomic (a temporary file
renamed), so derivations in parallel processes at worst derive the same entry
twice.  The folder is ``.derive-cache/`` in the repository (git-ignored), or
``$DUALSTEER_DERIVE_CACHE``; ``DUALSTEER_DERIVE_CACHE=off`` (or ``dualsteer
derive --no-cache``) turns the cache off.  The least recently used entries
beyond ``KEEP`` are deleted.  The cache never changes what is generated: a
derivation with a cold cache writes the same bytes as one with a warm cache.
"""
from __future__ import annotations

import hashlib
import json
import os
import pickle
import sys
from pathlib import Path

import sympy as sm

from . import sources
from .builder import StagedBuilder
from .mechanics_part import MechanicsPart
from .sources import DERIVE_DIR, function_file, used

DEFAULT_FOLDER = DERIVE_DIR.parent / ".derive-cache"
ENV = "DUALSTEER_DERIVE_CACHE"
FORMAT = 3                                  # 2: the vehicle's record; 3: the description
MAGIC = b"dualsteer-mechanics"
KEEP = 24                                   # entries kept (least recently used deleted)
EXCLUDED = ("hydraulics", "circuits")       # folders of derive/ that are the circuits'


def mechanics_sources(builder: StagedBuilder, root: Path = DERIVE_DIR) -> list[Path]:
    """The files the mechanics of ``builder`` are made from (see the module docstring)."""
    roots = [root / "mechanics_part.py", root / "mechanics_cache.py", function_file(builder.mechanics, root)]
    return used(roots, root, EXCLUDED)


def mechanics_key(builder: StagedBuilder, options: dict, root: Path = DERIVE_DIR) -> str:
    h = hashlib.sha256()
    sources.digest(h, mechanics_sources(builder, root), root)
    key = {"builder": builder.name, "options": {k: v for k, v in options.items() if k != "circuit"},
           "circuit_given": "circuit" in options, "sympy": sm.__version__,
           "python": list(sys.version_info[:2]), "format": FORMAT}
    h.update(json.dumps(key, sort_keys=True).encode())
    return h.hexdigest()[:32]


class MechanicsCache:
    """``load(key)`` -> (part or None, status); ``store(part)`` -> the bytes stored.

    ``folder=None``: the default (``$DUALSTEER_DERIVE_CACHE`` or .derive-cache/);
    ``enabled=False``: nothing is read or written (``store`` still returns the bytes)."""

    def __init__(self, folder: Path | str | None = None, enabled: bool = True):
        env = os.environ.get(ENV)
        if folder is None and env is not None and env.strip().lower() in ("off", "0", "no", ""):
            enabled = False
        self.folder = Path(folder if folder is not None else env or DEFAULT_FOLDER)
        self.enabled = enabled

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.mechanics"

    def load(self, key: str) -> tuple[MechanicsPart | None, str]:
        """The entry of ``key``; status "hit", "miss", "off" or "corrupt (<why>)"."""
        if not self.enabled:
            return None, "off"
        path = self.path(key)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return None, "miss"
        except OSError as e:
            return None, f"corrupt (cannot read {path}: {e.strerror})"
        try:
            part = decode(data, key)
        except CorruptEntry as e:
            return None, f"corrupt ({path.name}: {e})"
        try:
            os.utime(path)                    # recently used
        except OSError:
            pass
        return part, "hit"

    def store(self, part: MechanicsPart) -> bytes:
        data = encode(part)
        if not self.enabled:
            return data
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            tmp = self.folder / f".{part.key}.{os.getpid()}.tmp"
            tmp.write_bytes(data)
            os.replace(tmp, self.path(part.key))
            self._prune()
        except OSError:
            pass                              # a read-only checkout: derive without a cache
        return data

    def _prune(self) -> None:
        entries = sorted(self.folder.glob("*.mechanics"), key=lambda p: p.stat().st_mtime, reverse=True)
        for old in entries[KEEP:]:
            try:
                old.unlink()
            except OSError:
                pass


class CorruptEntry(Exception):
    pass


def encode(part: MechanicsPart) -> bytes:
    payload = pickle.dumps(part, protocol=pickle.HIGHEST_PROTOCOL)
    head = b" ".join([MAGIC, str(FORMAT).encode(), part.key.encode(), hashlib.sha256(payload).hexdigest().encode()])
    return head + b"\n" + payload


def decode(data: bytes, key: str) -> MechanicsPart:
    head, sep, payload = data.partition(b"\n")
    fields = head.split(b" ")
    if not sep or len(fields) != 4 or fields[0] != MAGIC:
        raise CorruptEntry("not a mechanics cache entry")
    if fields[1] != str(FORMAT).encode():
        raise CorruptEntry(f"format {fields[1].decode(errors='replace')}, expected {FORMAT}")
    if fields[2] != key.encode():
        raise CorruptEntry("made for another key")
    if hashlib.sha256(payload).hexdigest().encode() != fields[3]:
        raise CorruptEntry("checksum does not match (truncated or changed)")
    try:
        part = pickle.loads(payload)
    except Exception as e:                    # anything unpickling can raise
        raise CorruptEntry(f"does not unpickle: {type(e).__name__}") from None
    if not isinstance(part, MechanicsPart) or part.key != key:
        raise CorruptEntry("holds something else")
    return part
