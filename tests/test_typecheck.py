"""The type check of `make check` (tools/typecheck.py) sees the public API: the
``TYPE_CHECKING`` imports of dualsteer/__init__.py name exactly what ``_API``
names, from the same places, and every room of tests/test_architecture.py is
among the packages it checks."""
import ast
from pathlib import Path

from test_architecture import ROOMS

import dualsteer
from tools import typecheck

ROOT = Path(__file__).resolve().parent.parent


def _type_checking_imports() -> dict[str, tuple[str, str | None]]:
    tree = ast.parse((ROOT / "dualsteer" / "__init__.py").read_text())
    block = next(node for node in tree.body if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING")
    seen = {}
    for node in block.body:
        if isinstance(node, ast.ImportFrom):
            seen.update({a.asname or a.name: (node.module, a.name) for a in node.names})
        elif isinstance(node, ast.Import):
            seen.update({a.asname: (a.name, None) for a in node.names})
    return seen


def test_type_checkers_see_every_public_name_where_it_is_defined():
    assert _type_checking_imports() == dualsteer._API


def test_every_room_is_type_checked():
    assert {f"dualsteer.{room}" for room in typecheck.ROOMS} >= set(ROOMS)
    assert set(typecheck.targets()) >= {"dualsteer", *ROOMS}


def test_the_checked_layout_is_the_installed_one():
    view = typecheck.layout()
    assert (view / "dualsteer" / "runtime" / "solvers" / "__init__.py").resolve() == \
        (ROOT / "runtime" / "solvers" / "__init__.py")
    assert (view / "dualsteer" / "__init__.py").resolve() == ROOT / "dualsteer" / "__init__.py"
