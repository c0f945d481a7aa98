"""docs/architecture.md shows the rooms and flows that exist: every path it names
(a folder ending in /, a module ending in .py, with or without backticks) is in
the repository, and every room of tests/test_architecture.py is named."""
import re
from pathlib import Path

from test_architecture import ROOMS

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "architecture.md").read_text()
STAGES = ("derive", "generated", "runtime", "calibration", "studies", "export", "dualsteer")


def _paths() -> set[str]:
    stages = "|".join(STAGES)
    pattern = re.compile(rf"\b((?:{stages})/[\w/<>.]*)")
    return {m.rstrip(".,:;)") for m in pattern.findall(DOC)}


def test_every_path_in_the_architecture_page_exists():
    paths = _paths()
    assert len(paths) > 40
    for path in sorted(paths):
        concrete = path.replace("<model>", "tractor")
        assert (ROOT / concrete).exists(), path


def test_every_room_is_in_the_architecture_page():
    for room in ROOMS:
        folder = room.removeprefix("dualsteer.").replace(".", "/") + "/"
        assert f"`{folder}`" in DOC, room
