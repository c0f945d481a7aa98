"""``python -m dualsteer.runtime.numba_compile MODULE NAME ...``: compile the named
jitted functions of a generated numba module into numba's cache, and nothing else
(a child process of :func:`dualsteer.runtime.model.compile_numba`)."""
from __future__ import annotations

import importlib
import sys


def main(argv: list[str]) -> int:
    from .model import Model
    Model.available()           # models outside the package ($DUALSTEER_MODELS) become importable
    module = importlib.import_module(argv[0])
    module.compile_functions(argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
