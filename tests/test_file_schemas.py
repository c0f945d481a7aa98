"""The declared schemas of the user's files (runtime/files/schema.py): what a
fault says is taken from the declaration of the key (bounds, unit, allowed
keys) and names the key, also inside tables of keys the user chooses; checks
get the model as context; docs/files.md is the schemas' own reference."""
import math
from pathlib import Path
from typing import Annotated

import msgspec
import pytest
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import Fault, Table, number, schema_keys, validate

ROOT = Path(__file__).resolve().parent.parent


class Pump(Table):
    """A pump."""
    flow: Annotated[float, number(gt=0, unit="m^3/s", doc="delivery")]
    speed: Annotated[float, number(ge=0, le=500, unit="rad/s")] = 100.0
    on: bool = True

    def check(self, context):
        if context is not None and self.speed > context["max_speed"]:
            raise Fault("speed", f"above the machine's {context['max_speed']:g} rad/s")


class Plant(Table):
    pumps: dict[str, Pump] = {}
    times: Annotated[list[Annotated[float, number()]], msgspec.Meta(description="sample times")] = []
    name: str = ""


def fault(table, context=None) -> str:
    with pytest.raises(InputError) as info:
        validate(table, Plant, "plant.toml", InputError, context)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("plant.toml: ")
    return msg


def test_an_unknown_key_names_every_allowed_key():
    assert fault({"pumps": {"P1": {"flow": 1e-4, "colour": "red"}}}) == \
        "plant.toml: key 'pumps.P1.colour': unknown (allowed: flow, on, speed)"


@pytest.mark.parametrize("value", [True, "1e-4", float("nan"), float("inf"), -math.inf, 10**400, None, [1e-4]])
def test_only_a_finite_number_is_a_number(value):
    assert fault({"pumps": {"P1": {"flow": value}}}).startswith(
        "plant.toml: key 'pumps.P1.flow': must be a finite number [m^3/s], got ")


@pytest.mark.parametrize("flow, speed, said", [
    (0.0, 1.0, "key 'pumps.P1.flow': must be > 0 [m^3/s], got 0.0"),
    (1.0, -1, "key 'pumps.P1.speed': must be >= 0 [rad/s], got -1"),
    (1.0, 501, "key 'pumps.P1.speed': must be <= 500 [rad/s], got 501"),
])
def test_a_bound_is_said_with_the_unit_and_the_value_from_the_file(flow, speed, said):
    assert fault({"pumps": {"P1": {"flow": flow, "speed": speed}}}).endswith(said)


def test_the_entry_of_a_table_of_user_chosen_keys_is_named():
    """msgspec's own path says `$.pumps[...]`: the entry is found again."""
    msg = fault({"pumps": {"P1": {"flow": 1.0}, "P2": {"flow": 1.0}, "P3": {"flow": 1.0, "on": 1}}})
    assert msg == "plant.toml: key 'pumps.P3.on': must be true or false, got 1"


def test_a_missing_key_says_its_unit_and_meaning():
    assert fault({"pumps": {"P1": {}}}) == "plant.toml: key 'pumps.P1.flow': required [m^3/s] (delivery)"


def test_an_item_of_a_list_is_said_with_its_place():
    assert fault({"times": [0.0, 1.0, "two"]}) == \
        "plant.toml: key 'times': must be a finite number (item 2), got 'two'"


def test_a_check_gets_the_context_and_names_its_key():
    table = {"pumps": {"P1": {"flow": 1.0, "speed": 300}}}
    assert validate(table, Plant, "plant.toml", InputError).pumps["P1"].speed == 300
    assert fault(table, {"max_speed": 250}) == \
        "plant.toml: key 'pumps.P1.speed': above the machine's 250 rad/s"


def test_the_schema_gives_defaults_and_types():
    plant = validate({"pumps": {"P1": {"flow": 2}}}, Plant, "plant.toml", InputError)
    assert plant.pumps["P1"] == Pump(flow=2.0) and isinstance(plant.pumps["P1"].flow, float)
    assert plant.pumps["P1"].speed == 100.0 and plant.pumps["P1"].on is True


def test_the_reference_lists_keys_meaning_bounds_unit_and_default():
    rows = {r[0]: r[1:] for r in schema_keys(Plant)}
    assert rows["pumps.<name>.flow"] == ("delivery", "finite number > 0", "m^3/s", "required")
    assert rows["pumps.<name>.speed"] == ("", "finite number >= 0 and <= 500", "rad/s", "100.0")
    assert rows["pumps.<name>.on"][1:] == ("true or false", "", "true")


def test_docs_files_md_is_what_the_schemas_say():
    import sys
    sys.path.insert(0, str(ROOT))
    from tools.file_keys import render
    assert (ROOT / "docs" / "files.md").read_text() == render(), \
        "docs/files.md is stale: run `python tools/file_keys.py`"


def test_every_profile_kind_has_a_schema():
    from dualsteer.runtime.files import ScenarioTable
    from dualsteer.runtime.files.profiles import KINDS
    documented = {row[1].split('"')[1] for row in schema_keys(ScenarioTable) if row[1].startswith("(kind = ")}
    assert documented == set(KINDS)


def test_a_numpy_float_from_the_python_api_is_a_number():
    """validation/turning.py builds scenario tables with np.deg2rad(...) values."""
    import numpy as np
    plant = validate({"pumps": {"P1": {"flow": np.float64(2e-4)}}, "times": [np.float64(0.5)]}, Plant,
                     "plant.toml", InputError)
    assert type(plant.pumps["P1"].flow) is float and plant.times == [0.5]
