"""The fuzzing harness itself (tests/fuzzing.py): it catches a loader that lets
another exception escape, one that hangs, and a rejection that is not one line."""
import json
import time

import pytest
from dualsteer.runtime.errors import InputError
from fuzzing import FuzzTimeout, check_input_error, fuzz_loader, to_toml

VALID = json.dumps({"a": 1.0, "b": [1, 2]}).encode()


def fragile(folder):
    return float(json.loads((folder / "x.json").read_text())["a"])     # KeyError, TypeError, ...


def test_an_escaping_exception_fails_the_fuzz():
    with pytest.raises(Exception) as info:       # KeyError, TypeError, JSONDecodeError, or a group
        fuzz_loader(fragile, {"x.json": VALID}, "x.json", examples=200, name="selftest-fragile")
    assert not isinstance(info.value, InputError)


def test_a_hang_fails_the_fuzz():
    def slow(folder):
        if (folder / "x.json").exists() and (folder / "x.json").read_bytes() != VALID:
            time.sleep(30)
    with pytest.raises(FuzzTimeout):
        fuzz_loader(slow, {"x.json": VALID}, "x.json", examples=20, time_limit=0.2, name="selftest-hang")


def test_the_message_check(tmp_path):
    check_input_error(InputError(f"{tmp_path}/x.toml: key 'a': must be > 0, got -1"), tmp_path, ["x.toml"])
    for bad in ("x.toml: key 'a':\nmust be > 0", "key 'a': must be > 0", "x.toml: must be > 0", ""):
        with pytest.raises(AssertionError):
            check_input_error(ValueError(bad), tmp_path, ["x.toml"])
    # InputError itself keeps a message on one line
    check_input_error(InputError("x.toml: key 'a\nb': must be > 0"), tmp_path, ["x.toml"])


def test_toml_writer_round_trips():
    import datetime as dt
    import math
    import tomllib
    table = {"a": {"b": 1, "c": [1.5, math.inf, "s\n\"'"], "d": {}}, "k.e y": True,
             "t": dt.datetime(2020, 1, 2, 3, 4, 5), "l": [{"x": -0.0}]}
    back = tomllib.loads(to_toml(table).decode())
    assert back["a"]["c"][1] == math.inf and back["k.e y"] is True and back["a"]["c"][2] == "s\n\"'"
    assert back["t"] == table["t"] and back["l"] == [{"x": 0.0}] and back["a"]["d"] == {}
