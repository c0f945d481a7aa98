"""Write docs/files.md, the keys of every file a user writes, from the declared
schemas (``dualsteer.runtime.files.schema``): ``python tools/file_keys.py``.
tests/test_file_schemas.py fails when docs/files.md is not what this writes."""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "files.md"

HEADER = """# The files a user writes: every key

Generated from the declared schemas by `python tools/file_keys.py` (do not edit
by hand; tests/test_file_schemas.py checks that this page is current).  How the
files are validated: docs/errors.md, "How files are validated".  `<name>` is a
key the user chooses (an input, a parameter key, a sensor, a channel), `[]` an
item of a list; `(kind = "sine")` marks the keys of one kind of input profile.
A parameter file's keys are those of its model family, each with its unit and
meaning in the model's manifest (`generated/<model>/manifest.json`) and in the
comments of `params/vega85.toml` and `params/toy.toml`.
"""


def schemas() -> list[tuple[str, str, type]]:
    """(title, what it is, schema) of every file kind."""
    from dualsteer.calibration.config import CalibrationTable
    from dualsteer.calibration.data import MappingTable
    from dualsteer.calibration.sensors import SensorSetTable
    from dualsteer.calibration.static import weighings_schema
    from dualsteer.driving.scenario import DrivenTable
    from dualsteer.estimation.config import EstimateTable
    from dualsteer.runtime.files import ScenarioTable
    from dualsteer.studies.sweep import FitJsonTable, SweepTable
    return [
        ("Scenario", "a scenario file (`scenarios/*.toml`; `dualsteer simulate`)", ScenarioTable),
        ("Scenario by path", "the keys a scenario by path adds to a scenario (`dualsteer simulate`; "
                             "docs/driving.md)", DrivenTable),
        ("Calibration", "calib.toml (`dualsteer calibrate`)", CalibrationTable),
        ("Sensor set", "a sensor set (`dualsteer measure --sensors`)", SensorSetTable),
        ("Weighings", "a static test's wheel-scale weighings (calib.toml's `weighings`; the wheels and axles "
                      "of the bundled tractor, other models' by their names)",
         weighings_schema(("FL", "FR", "BL", "BR"), ("front", "rear"))),
        ("MDF4 mapping", "the mapping of an MDF4 file's channels (calib.toml's `mapping`)", MappingTable),
        ("Sweep", "a sweep file (`dualsteer sweep`)", SweepTable),
        ("Estimation", "an estimation file (`dualsteer estimate`; docs/estimation.md)", EstimateTable),
        ("fit.json", "a calibration's estimates and covariance (a sweep's `vary.fit`)", FitJsonTable),
    ]


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render() -> str:
    from dualsteer.runtime.files import schema_keys
    out = [HEADER]
    for title, what, schema in schemas():
        out += [f"## {title}", "", f"{what[0].upper()}{what[1:]}.", "",
                "| key | meaning | takes | unit | default |", "|---|---|---|---|---|"]
        for key, doc, takes, unit, default in schema_keys(schema):
            out.append(f"| `{_cell(key)}` | {_cell(doc)} | {_cell(takes)} | {unit} | {_cell(default)} |")
        out.append("")
    return "\n".join(out)


def main() -> int:
    DOC.write_text(render())
    print(f"wrote {DOC.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
