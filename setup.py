"""The package list of dualsteer, found rather than written down: every folder
with an ``__init__.py`` under the stage folders that pyproject.toml's
``[tool.setuptools.package-dir]`` maps into ``dualsteer``, and the data-only
folders its ``package-data`` names.  A model that ``dualsteer derive`` adds to
generated/ (its folder has an ``__init__.py``) is packaged without editing
pyproject.toml.  Everything else is in pyproject.toml."""
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent


def packages(root: Path = HERE) -> list[str]:
    config = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = []
    for name, folder in config["package-dir"].items():
        for init in sorted((root / folder).rglob("__init__.py")):
            rel = init.parent.relative_to(root / folder)
            found.append(".".join([name, *rel.parts]))
    return found + sorted(set(config.get("package-data", {})) - set(found))


if __name__ == "__main__":
    from setuptools import setup
    setup(packages=packages())
