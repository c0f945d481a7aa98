"""Lazy public APIs: a package's ``__init__`` names what it offers and from
which of its modules, and each name is imported on first use, so that
importing one small module of a package (or ``import dualsteer``) does not
load the heavy libraries the package's other modules need."""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from importlib import import_module


def lazy_exports(package: str, api: Mapping[str, str | Sequence[str | None]]):
    """``__getattr__`` and ``__dir__`` for a package whose public names are
    ``api``: name -> module (relative to ``package`` when it starts with a
    dot), or name -> (module, attribute; None for the module itself)."""
    def where(name: str) -> tuple[str, str | None]:
        spec = api[name]
        module, attr = (spec, name) if isinstance(spec, str) else spec
        assert module is not None
        return (package + module if module.startswith(".") else module), attr

    def __getattr__(name: str):
        if name not in api:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, attr = where(name)
        value = import_module(module)
        # not cached on the package: a test that patches the module's name sees the patch here too
        return value if attr is None else getattr(value, attr)

    def __dir__():
        return sorted(api)

    return __getattr__, __dir__
