"""``make check``'s type check: mypy on the public API as the package is
installed: ``dualsteer/__init__.py`` (whose names type checkers see through its
``TYPE_CHECKING`` imports), the rooms' ``__init__``, and tests/typed_api_use.py,
the API used as the README uses it, checked against the signatures of the
modules that define the public names (read for their types, their own errors not
reported: ``follow_imports = "silent"``).  The repository's stage folders become subpackages of
``dualsteer`` only through pyproject.toml's package-dir (an editable install maps
them with an import hook mypy cannot follow), so this script lays the package out
as installed, in symbolic links under build/typecheck/, and runs mypy there with
the ``[tool.mypy]`` settings of pyproject.toml.  Exit code: mypy's."""
from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VIEW = ROOT / "build" / "typecheck"
ROOMS = ("runtime", "runtime.files", "runtime.solvers", "runtime.viewing", "studies", "studies.sweep",
         "studies.stability", "studies.equilibrium", "calibration", "export")
USE = "typed_api_use"          # tests/typed_api_use.py: the public API used as the README uses it


def layout() -> Path:
    """build/typecheck/dualsteer/...: a link per folder of package-dir."""
    dirs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    package = VIEW / "dualsteer"
    package.mkdir(parents=True, exist_ok=True)
    for name, folder in sorted(dirs.items()):
        if name == "dualsteer":
            for path in (ROOT / folder).glob("*.py"):
                _link(package / path.name, path)
        else:
            _link(package / name.split(".", 1)[1], ROOT / folder)
    _link(VIEW / f"{USE}.py", ROOT / "tests" / f"{USE}.py")
    return VIEW


def _link(link: Path, target: Path) -> None:
    if link.is_symlink() or link.exists():
        if link.is_symlink() and link.resolve() == target.resolve():
            return
        link.unlink()
    link.symlink_to(target)


def targets() -> list[str]:
    """The modules whose errors are reported: dualsteer's own, and the rooms' ``__init__``."""
    rooms = [f"dualsteer.{room}" for room in ROOMS if (ROOT / room.replace(".", "/") / "__init__.py").exists()]
    return ["dualsteer", "dualsteer.cli", "dualsteer._exports", *rooms, USE]


def main(argv: list[str] | None = None) -> int:
    view = layout()
    args = [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
            *[a for m in targets() for a in ("-m", m)], *(argv or [])]
    env = {**os.environ, "MYPYPATH": str(view)}
    return subprocess.run(args, cwd=view, env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
