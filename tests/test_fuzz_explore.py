"""Fuzzing ds.explore's arguments: a mutated scenario file, random ``vary``
tables and random values set on every control end in a valid exploration (or an
accepted value) or a one-line InputError (a refusal: a one-line message),
never another exception (tests/fuzzing.py; DUALSTEER_FUZZ_EXAMPLES examples)."""
import functools
import math

from dualsteer.explore import Explorer
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import data_path
from fuzzing import EXAMPLES, fuzz_loader
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fuzz_loaders import SCENARIO, VALVE_CSV

ODD_NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                        st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1.0, 5e-324]))
ODD_VALUES = st.one_of(ODD_NUMBERS, st.booleans(), st.none(), st.text(max_size=6),
                       st.lists(ODD_NUMBERS, max_size=4))
KEYS = st.one_of(st.sampled_from(["bodies.V2.mass", "cylinders.P1.bore", "points.articulation[0]",
                                  "points.articulation[2]", "points.articulation[3]", "points.articulation",
                                  "bodies.V9.mass", "gravity", "bodies.V2.inertia[1]", "[0]", "", "inputs.T_FL"]),
                 st.text(max_size=12))
RANGES = st.one_of(st.none(), st.tuples(ODD_NUMBERS, ODD_NUMBERS), st.tuples(ODD_NUMBERS, ODD_NUMBERS, ODD_NUMBERS),
                   ODD_VALUES)
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))


def _one_line(text: str) -> None:
    assert text and "\n" not in text and len(text) <= 600, text


def test_fuzz_explored_scenario_file():
    files = {"scenario.toml": SCENARIO.replace(b'params = "vega85.toml"', b""), "valve.csv": VALVE_CSV}

    def check(explorer, folder):
        assert explorer.controls["duration"].value > 0
        for c in explorer.controls.values():
            assert math.isfinite(c.low) and math.isfinite(c.high) and c.low <= c.value <= c.high and c.step > 0
    fuzz_loader(lambda folder: Explorer.of(folder / "scenario.toml", data_path("vega85")), files, "scenario.toml",
                check=check, name="explore-scenario")


@SETTINGS
@given(vary=st.dictionaries(KEYS, RANGES, max_size=3))
def test_fuzz_vary(vary):
    try:
        explorer = Explorer.of("headland_turn", vary=vary)
    except InputError as exc:
        _one_line(str(exc))
        assert "vary: " in str(exc)
        return
    for name in vary:
        c = explorer.controls[name]
        assert c.kind == "parameter" and c.low <= c.value <= c.high and 0 < c.step <= c.high - c.low


@functools.cache
def _explorer() -> Explorer:
    return Explorer.of("headland_turn", vary=["bodies.V2.mass", "cylinders.P1.bore", "points.articulation[0]"])


@SETTINGS
@given(changes=st.lists(st.tuples(st.sampled_from(["bodies.V2.mass", "cylinders.P1.bore", "points.articulation[0]",
                                                  "inputs.T_FL", "inputs.valve_front.amplitude", "duration"]),
                                  ODD_VALUES), min_size=1, max_size=4))
def test_fuzz_values_set(changes):
    ex = _explorer()
    for name, value in changes:
        before = dict(ex.values)
        refused = ex.set(name, value)
        if refused is None:
            assert ex.values[name] == float(value) and math.isfinite(ex.values[name])
        else:
            _one_line(refused)
            assert ex.values == before
