"""Fuzzing of file loaders with hypothesis: random mutations of valid files.

Every loader of user files (parameter sets, scenarios, input CSVs, run folders,
measured data) must end each call in one of two ways: a valid load, or an
:class:`~dualsteer.runtime.errors.InputError` whose message is one line naming
the file and where in it (a key, a line, a column).  Never another exception,
never a hang.  :func:`fuzz_loader` checks that for any loader::

    from fuzzing import fuzz_loader

    def test_measurement_loader_never_crashes():
        fuzz_loader(lambda folder: load_measurement(folder / "run.csv"),
                    {"run.csv": VALID_CSV_BYTES}, target="run.csv")

The mutations are chosen by the target's suffix (:func:`mutations_for`):
``.toml`` and ``.json`` files are parsed and changed as a tree (values replaced
by other types, NaN/inf, huge, tiny and negative numbers, numbers with units as
strings, keys deleted, added, renamed, values copied from other keys, lists
shortened or lengthened), ``.csv`` files as a table (odd cells, renamed,
duplicated, dropped columns, rows reordered, duplicated, ragged), and any file
(also binary formats such as MDF4, through :func:`byte_mutations`) at the byte
level (truncated, non-UTF-8 bytes, NUL, BOM, CRLF, duplicated and deleted lines
(duplicate keys), flipped bytes, 64-bit integers written over the data).

The options of every command are fuzzed the same way (:func:`fuzz_options`):
random command lines from a vocabulary of its options and odd values are
parsed by the command's own parser and checked by its ``prepare`` function
(everything a command checks before its work starts), which must return or
raise a one-line InputError, and must write nothing.

Examples per call: ``DUALSTEER_FUZZ_EXAMPLES`` (default 40, a second or two per
loader; ``make fuzz`` runs 2000).  Failing examples are kept in
``.pytest_cache/hypothesis/<name>`` (not in the repository) and replayed first.
"""
from __future__ import annotations

import copy
import csv
import datetime as dt
import io
import json
import math
import os
import re
import signal
import struct
import tempfile
import tomllib
from collections.abc import Callable
from pathlib import Path

from dualsteer.runtime.errors import InputError
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parent.parent
DATABASE = ROOT / ".pytest_cache" / "hypothesis"
EXAMPLES = int(os.environ.get("DUALSTEER_FUZZ_EXAMPLES", "40"))
# where in the file an error must point: a key, a line or a column (or the whole file)
LOCATOR = re.compile(r"keys? '|line \d+|column|not found|is a folder|cannot read")


# -- values ------------------------------------------------------------------------------------

_text = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12)
_special_numbers = st.sampled_from([
    math.nan, math.inf, -math.inf, 0, -0.0, -1, 1e308, -1e308, 5e-324, 1e-300, 2**53 + 1,
    2**63 - 1, -2**63, 2**64, 10**30, 10**400])
_unit_strings = st.sampled_from(["0.02 m", "20 mm", "1e7 N m", "650 kg", "0.5", "1,5", "", " ", "nan",
                                 "inf", "true", "-", "1e400"])


def odd_values(datetimes: bool = True) -> st.SearchStrategy:
    """Values of the wrong type or size for a field of a parameter or scenario file."""
    scalars = st.one_of(_special_numbers, st.floats(), st.integers(-2**70, 2**70), st.booleans(),
                        _unit_strings, _text)
    if datetimes:
        scalars = st.one_of(scalars, st.datetimes(), st.dates(), st.times())
    return st.one_of(scalars, st.lists(scalars, max_size=5),
                     st.dictionaries(_text, scalars, max_size=3))


# -- trees (TOML, JSON) ------------------------------------------------------------------------

def _nodes(tree, prefix=()):
    """Paths (tuples of keys and indices) of every node below the root."""
    items = tree.items() if isinstance(tree, dict) else enumerate(tree) if isinstance(tree, list) else ()
    for key, value in items:
        yield prefix + (key,)
        yield from _nodes(value, prefix + (key,))


def _get(tree, path):
    node = tree
    for key in path:
        node = node[key]
    return node


def _parent(tree, path):
    return _get(tree, path[:-1])


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@st.composite
def _mutated_tree(draw, tree, datetimes: bool):
    tree = copy.deepcopy(tree)
    rnd = draw(st.randoms(use_true_random=False))      # nodes picked uniformly, not the first ones
    for _ in range(draw(st.integers(1, 3))):
        nodes = list(_nodes(tree))
        op = draw(st.sampled_from(["replace", "delete", "add", "copy", "scale", "rename", "list"]))
        if not nodes:
            op = "add"
        path = rnd.choice(nodes) if nodes else ()
        if op == "add":                       # an extra key in an existing table
            tables = [()] + [p for p in nodes if isinstance(_get(tree, p), dict)]
            table = _get(tree, rnd.choice(tables))
            names = sorted({str(p[-1]) for p in nodes if isinstance(p[-1], str)}) or ["x"]
            name = draw(st.one_of(st.just(rnd.choice(names)), _text.filter(bool)))
            table[name] = draw(odd_values(datetimes))
            continue
        parent, key = _parent(tree, path), path[-1]
        value = parent[key]
        if op == "replace":
            parent[key] = draw(odd_values(datetimes))
        elif op == "delete":
            del parent[key]
        elif op == "copy":                    # a value of the right kind from another key
            other = rnd.choice(nodes)
            parent[key] = copy.deepcopy(_parent(tree, other)[other[-1]])
        elif op == "scale" and _number(value):
            factor = draw(st.sampled_from([-1, 0, 1e-12, 1e-3, 1.0000001, 1e3, 1e12, 1e300]))
            try:
                parent[key] = value * factor
            except OverflowError:
                parent[key] = math.inf
        elif op == "rename" and isinstance(parent, dict):
            new = draw(st.one_of(st.just(str(key) + "s"), st.just(str(key).upper()), _text.filter(bool)))
            parent[new] = parent.pop(key)
        elif op == "list" and isinstance(value, list):
            choice = draw(st.sampled_from(["drop", "append", "double", "empty"]))
            if choice == "drop" and value:
                del value[draw(st.integers(0, len(value) - 1))]
            elif choice == "append":
                value.append(draw(odd_values(datetimes)))
            elif choice == "double":
                value.extend(copy.deepcopy(value))
            else:
                parent[key] = []
        else:
            parent[key] = draw(odd_values(datetimes))
    return tree


def _toml_string(s: str) -> str:
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (dt.datetime, dt.date, dt.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_string(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(table: dict) -> bytes:
    """A table as TOML (every value under its full dotted key)."""
    lines = []

    def emit(node, prefix):
        for key, value in node.items():
            path = prefix + [key]
            if isinstance(value, dict) and value:
                emit(value, path)
            else:
                lines.append(".".join(_toml_string(str(k)) for k in path) + " = " + _toml_value(value))
    emit(table, [])
    return ("\n".join(lines) + "\n").encode("utf-8")


# -- tables (CSV) ------------------------------------------------------------------------------

_odd_cells = st.one_of(st.sampled_from(["nan", "NaN", "inf", "-inf", "", "abc", "1e400", "-1e308", "0x10",
                                        "1,5", " 1 ", "1_000", "\u0663", "1e-400", "+5", "--1", "None",
                                        "true", '"', "t"]), _text)


@st.composite
def _mutated_rows(draw, rows):
    rows = copy.deepcopy(rows)
    rnd = draw(st.randoms(use_true_random=False))      # rows and cells picked uniformly
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["cell", "header", "dup_header", "drop_row", "dup_row", "swap_rows",
                                   "short_row", "long_row", "blank_row", "drop_col", "scale"]))
        if not rows:
            rows = [[draw(_odd_cells)]]
            continue
        r = rnd.randrange(1, len(rows)) if len(rows) > 1 else 0   # a data row (the header: ops
        c = rnd.randrange(max(len(rows[r]), 1))                   # "header" and "dup_header")
        if op == "cell" and rows[r]:
            rows[r][c] = draw(_odd_cells)
        elif op == "header" and rows[0]:
            rows[0][min(c, len(rows[0]) - 1)] = draw(_odd_cells)
        elif op == "dup_header" and len(rows[0]) > 1:
            rows[0][rnd.randrange(len(rows[0]))] = rows[0][min(c, len(rows[0]) - 1)]
        elif op == "drop_row":
            del rows[r]
        elif op == "dup_row":
            rows.insert(r, list(rows[r]))
        elif op == "swap_rows" and len(rows) > 2:
            s = rnd.randrange(1, len(rows))
            rows[r], rows[s] = rows[s], rows[r]
        elif op == "short_row" and rows[r]:
            rows[r] = rows[r][:c]
        elif op == "long_row":
            rows[r] = rows[r] + [draw(_odd_cells)]
        elif op == "blank_row":
            rows.insert(r, [])
        elif op == "drop_col":
            rows = [row[:c] + row[c + 1:] for row in rows]
        elif op == "scale" and rows[r]:
            try:
                value = float(rows[r][c])
                rows[r][c] = repr(value * draw(st.sampled_from([-1.0, 0.0, 1e-12, 1e12, 1e300])))
            except (ValueError, OverflowError):
                pass
    return rows


def to_csv(rows, delimiter=",") -> bytes:
    out = io.StringIO()
    csv.writer(out, delimiter=delimiter, lineterminator="\n").writerows(rows)
    return out.getvalue().encode("utf-8")


# -- bytes -------------------------------------------------------------------------------------

_BAD_BYTES = [b"\xff", b"\xfe\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\x80", b"\x00", b"\xef\xbb\xbf"]


@st.composite
def _byte_mutation(draw, data: bytes):
    op = draw(st.sampled_from(["truncate", "bad_bytes", "flip", "delete", "dup_line", "drop_line",
                               "swap_lines", "bom", "crlf", "empty", "twice", "int64"]))
    i = draw(st.integers(0, len(data)))
    lines = data.split(b"\n")
    k = draw(st.integers(0, len(lines) - 1))
    if op == "truncate":
        return data[:i]
    if op == "bad_bytes":
        return data[:i] + draw(st.sampled_from(_BAD_BYTES)) + data[i:]
    if op == "flip" and i < len(data):
        return data[:i] + bytes([data[i] ^ draw(st.integers(1, 255))]) + data[i + 1:]
    if op == "delete":
        return data[:i] + data[i + draw(st.integers(1, 64)):]
    if op == "dup_line":                      # a duplicate key, a repeated row
        return b"\n".join(lines[:k + 1] + lines[k:])
    if op == "drop_line":
        return b"\n".join(lines[:k] + lines[k + 1:])
    if op == "swap_lines" and len(lines) > 1:
        j = draw(st.integers(0, len(lines) - 1))
        lines[k], lines[j] = lines[j], lines[k]
        return b"\n".join(lines)
    if op == "bom":
        return b"\xef\xbb\xbf" + data
    if op == "crlf":
        return data.replace(b"\n", b"\r\n")
    if op == "empty":
        return b""
    if op == "twice":
        return data + data
    if op == "int64":                         # e.g. over a length field of a binary format
        word = struct.pack("<q", draw(st.sampled_from([-1, 0, 2**31, 2**32, 2**62, 2**63 - 1])))
        return data[:i] + word + data[i + 8:]
    return data[:i]


def byte_mutations(valid: bytes) -> st.SearchStrategy[bytes]:
    """1 to 4 byte-level changes of ``valid`` (any format, also binary)."""
    def more(data, left):
        if left == 0:
            return st.just(data)
        return _byte_mutation(data).flatmap(lambda d: more(d, left - 1))
    return st.integers(1, 4).flatmap(lambda n: more(valid, n))


def _then_maybe_bytes(structured: st.SearchStrategy[bytes], valid: bytes) -> st.SearchStrategy[bytes]:
    """Mostly structural changes; sometimes also a byte-level one; sometimes only that."""
    return st.integers(0, 9).flatmap(
        lambda k: structured if k < 7 else
        structured.flatmap(lambda d: _byte_mutation(d)) if k < 9 else byte_mutations(valid))


def toml_mutations(valid: bytes) -> st.SearchStrategy[bytes]:
    """Mutations of a valid TOML file (parsed, changed as a tree, written back)."""
    tree = tomllib.loads(valid.decode("utf-8"))
    return _then_maybe_bytes(_mutated_tree(tree, datetimes=True).map(to_toml), valid)


def json_mutations(valid: bytes) -> st.SearchStrategy[bytes]:
    """Mutations of a valid JSON file (parsed, changed as a tree, written back)."""
    tree = json.loads(valid.decode("utf-8"))
    return _then_maybe_bytes(_mutated_tree(tree, datetimes=False).map(
        lambda t: json.dumps(t, indent=1).encode("utf-8")), valid)


def csv_mutations(valid: bytes) -> st.SearchStrategy[bytes]:
    """Mutations of a valid CSV file (cells, columns and rows; another delimiter)."""
    rows = list(csv.reader(valid.decode("utf-8").splitlines()))
    delimiter = st.sampled_from([","] * 8 + [";", "\t"])
    table = st.tuples(_mutated_rows(rows), delimiter).map(lambda rd: to_csv(*rd))
    return _then_maybe_bytes(table, valid)


def mutations_for(name: str) -> Callable[[bytes], st.SearchStrategy[bytes]]:
    """The mutation strategy for a file, by its suffix (bytes for unknown ones)."""
    return {".toml": toml_mutations, ".json": json_mutations,
            ".csv": csv_mutations}.get(Path(name).suffix.lower(), byte_mutations)


# -- the check ---------------------------------------------------------------------------------

class FuzzTimeout(BaseException):
    """A loader call that took longer than its time limit (a hang)."""


def _call_with_time_limit(load, folder: Path, seconds: float):
    def expired(signum, frame):
        raise FuzzTimeout(f"the loader took more than {seconds} s")
    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return load(folder)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def check_input_error(exc: InputError, folder: Path, names, locator=LOCATOR) -> None:
    """The message of a rejection: one line (at most 600 characters) naming a
    file of ``folder`` (or the folder) and matching ``locator``."""
    msg = str(exc)
    assert msg.strip(), f"empty message from {type(exc).__name__}"
    assert len(msg.splitlines()) == 1, f"not one line: {msg!r}"
    assert len(msg) <= 600, f"too long ({len(msg)} characters): {msg[:200]}..."
    assert str(folder) in msg or any(n in msg for n in names), f"names no file: {msg}"
    assert locator.search(msg), f"says not where (key, line, column): {msg}"


def fuzz_loader(load: Callable[[Path], object], files: dict[str, bytes], target: str | list[str],
                mutations: Callable[[bytes], st.SearchStrategy[bytes]] | None = None, *,
                check: Callable[[object, Path], None] | None = None, locator=LOCATOR,
                examples: int | None = None, time_limit: float = 10.0, name: str | None = None,
                error: type[Exception] = InputError) -> None:
    """Fuzz a loader.  For each example, ``files`` (name -> valid content) are
    written to a fresh folder with one of ``target`` (a name or several) mutated
    (by ``mutations``, default :func:`mutations_for` its suffix; one example in
    twenty deletes it instead), and ``load(folder)`` is called.  It must return
    (then ``check(result, folder)`` may assert more about a valid load) or raise
    ``error`` with a message passing :func:`check_input_error`; anything else
    (another exception, more than ``time_limit`` seconds) fails, and hypothesis
    reports the smallest mutation it finds.  ``name`` (default: the targets)
    names the examples database."""
    targets = [target] if isinstance(target, str) else list(target)
    strategies = {t: (mutations or mutations_for(t))(files[t]) for t in targets}
    example = st.sampled_from(targets).flatmap(
        lambda t: st.tuples(st.just(t), st.integers(0, 19).flatmap(
            lambda k: st.just(None) if k == 0 else strategies[t])))
    label = re.sub(r"[^A-Za-z0-9_.-]+", "_", name or "-".join(targets))
    tally = {"valid": 0, "rejected": 0}

    @settings(max_examples=examples or EXAMPLES, deadline=None, print_blob=True,
              database=DirectoryBasedExampleDatabase(str(DATABASE / label)),
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
    @given(example)
    def run(mutated):
        which, content = mutated
        with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp:
            folder = Path(tmp)
            for file_name, data in files.items():
                data = content if file_name == which else data
                if data is not None:
                    (folder / file_name).write_bytes(data)
            note(f"{which}: {'deleted' if content is None else content[:3000]!r}")
            try:
                result = _call_with_time_limit(load, folder, time_limit)
            except error as exc:
                note(f"rejected: {exc}")
                check_input_error(exc, folder, list(files), locator)
                tally["rejected"] += 1
                return
            if check is not None:
                check(result, folder)
            tally["valid"] += 1

    run()
    print(f"fuzz {label}: {tally['valid'] + tally['rejected']} examples passed "
          f"({tally['rejected']} rejected in one line, {tally['valid']} valid loads)")


# -- command lines ---------------------------------------------------------------------------

ODD_ARGUMENTS = ["", " ", "-", "--", "nan", "inf", "-inf", "-1", "0", "1", "1e-320", "1e400", "1e9", "0.5",
                 "3.5", "90", "-40", "0:1:1e-320", "1:inf:1", "0:30:-5", "-30:30:10", "0.5:10:0.5", "1:2:3:4",
                 "a\nb", "\x00", "caf\xe9", "\u0663", "x" * 300, "tcp://127.0.0.1", "tcp://127.0.0.1:1",
                 "tls://127.0.0.1:1", "http://example.org:80", "numba", "casadi", "fortran", "theta",
                 "p_boom_A", "nosuch", "bodies.V2.mass", "bodies.V2.mas", "bodies.V2.mass+cylinders.P1.bore",
                 "bodies.P1A.mass+bodies.P1B.mass", "bodies.V1.cm[0]", "toy_lift", "toy", "vega85",
                 "no_such.toml", "{tmp}/out", "{tmp}/afile/sub", "{tmp}/afile", "{tmp}"]


def command_lines(positionals: list[list[str]], options: dict[str, list[str] | None],
                  required: tuple[str, ...] = ()) -> st.SearchStrategy:
    """Command lines: each positional from its candidates (or an odd value, or left
    out), the ``required`` options, then up to five options, each with a value
    from its candidates (three times in four) or an odd one (a flag: ``None``),
    and sometimes an odd word anywhere."""
    odd = st.sampled_from(ODD_ARGUMENTS)

    def value(candidates):
        if not candidates:
            return odd
        good = st.sampled_from(candidates)
        return st.one_of(good, good, good, odd)

    needed = st.tuples(*[value(options[o]).map(lambda v, o=o: [o, v]) for o in required])

    pos = st.tuples(*[st.one_of(value(c), st.just(None)) if k else value(c)
                      for k, c in enumerate(positionals)]) if positionals else st.just(())
    pair = st.sampled_from(sorted(options)).flatmap(
        lambda o: st.just([o]) if options[o] is None else value(options[o]).map(lambda v: [o, v]))
    extra = st.one_of(st.just([]), odd.map(lambda w: [w]), st.sampled_from(sorted(options)).map(lambda o: [o]))

    def build(parts):
        p, must, pairs, more, where = parts
        words = [w for w in p if w is not None] + [w for pr in (*must, *pairs) for w in pr]
        return words[:where] + more + words[where:]
    return st.tuples(pos, needed, st.lists(pair, max_size=5), st.one_of(st.just([]), st.just([]), extra),
                     st.integers(0, 12)).map(build)


def fuzz_options(name: str, prepare: Callable, positionals: list[list[str]], options: dict[str, list[str] | None],
                 required: tuple[str, ...] = (), *, examples: int | None = None, time_limit: float = 20.0) -> None:
    """Fuzz command ``name``'s options: each example is a command line of
    :func:`command_lines` (``{tmp}`` in a word is a fresh folder holding a file
    ``afile``).  The command's parser may refuse it (exit 2, its usage message);
    else ``prepare(name, args)`` (the command's checks before its work) must return
    or raise an InputError of one line, and write nothing."""
    import contextlib

    from dualsteer.cli import command

    tally = {"parsed and valid": 0, "rejected in one line": 0, "usage errors": 0}
    module, parser = command(name)

    @settings(max_examples=examples or EXAMPLES, deadline=None, print_blob=True,
              database=DirectoryBasedExampleDatabase(str(DATABASE / f"options-{name}")),
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(command_lines(positionals, options, required))
    def run(words):
        with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp:
            folder = Path(tmp)
            (folder / "afile").write_text("a file\n")
            argv = [w.replace("{tmp}", tmp) for w in words]
            note(f"dualsteer {name} {argv!r}")
            try:
                with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
                    args = parser.parse_args(argv)
            except SystemExit as exc:
                assert exc.code in (0, 2), f"argparse exit code {exc.code}"
                tally["usage errors"] += 1
                return
            before = sorted(p.name for p in folder.rglob("*"))
            try:
                _call_with_time_limit(lambda _: prepare(name, args), folder, time_limit)
            except InputError as exc:
                msg = str(exc)
                note(f"rejected: {msg}")
                assert msg.strip() and len(msg.splitlines()) == 1 and len(msg) <= 600, msg
                assert "np.float64" not in msg and "Traceback" not in msg, msg
                tally["rejected in one line"] += 1
            else:
                tally["parsed and valid"] += 1
            assert sorted(p.name for p in folder.rglob("*")) == before, "prepare wrote something"

    run()
    print(f"fuzz options of {name}: {sum(tally.values())} examples passed ("
          + ", ".join(f"{v} {k}" for k, v in tally.items()) + ")")
