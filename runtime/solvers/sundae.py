"""scikit-sundae's IDA class, imported without scipy.optimize and scipy.sparse.

scikit-sundae's compiled solver modules (``sksundae._cy_ida``, ``_cy_cvode``)
run ``from scipy import sparse as sp`` and ``from scipy.optimize._numdiff import
group_columns`` when they are imported.  Importing any submodule of
scipy.optimize runs that package's ``__init__``, which imports all of it
(linprog, shgo, scipy.fft, scipy.special, scipy.linalg, ...), and scipy.sparse
brings scipy's array-API layer: together 0.5-0.7 s of a warm ``dualsteer
simulate``.  scikit-sundae uses both only when a solver is given a
``sparsity`` option (``sp.issparse``, ``sp.csc_matrix``, and
``group_columns`` for the column groups of a finite-difference Jacobian),
which dualsteer never gives (it passes the exact iteration matrix as
``jacfn``).

:func:`ida_class` imports ``sksundae.ida`` with lazy stand-ins for
``scipy.sparse`` and ``scipy.optimize._numdiff`` in ``sys.modules`` for the
duration of that import only.  A stand-in is a module object whose attributes
are those of the real module, imported on first access (``group_columns``,
which the import itself reads, is a function that imports the real one when
called); so a ``sparsity`` option still works, at the price of those imports
then.  The stand-ins are
removed from ``sys.modules`` right after the import, so a later ``import
scipy.sparse`` or ``import scipy.optimize`` anywhere (calibration, studies)
imports the real modules as usual.  Where scikit-sundae or either module is
imported already, nothing is stood in.  tests/test_solver_imports.py checks
all of it, so a scikit-sundae that changes its imports is noticed.
"""
from __future__ import annotations

import importlib
import sys
import types

STOOD_IN = ("scipy.sparse", "scipy.optimize._numdiff")


class _Lazy(types.ModuleType):
    """A module whose attributes are those of the real module of its name,
    imported when the first one is read."""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        return getattr(importlib.import_module(self.__name__), name)


def _group_columns(*args, **kwargs):
    """scipy.optimize._numdiff.group_columns, imported when called."""
    from scipy.optimize._numdiff import group_columns

    return group_columns(*args, **kwargs)


def ida_class():
    """``sksundae.ida.IDA`` (looked up at each call: a test may replace it)."""
    if "sksundae.ida" not in sys.modules and not any(name in sys.modules for name in STOOD_IN):
        stand_ins = {name: _Lazy(name, "stand-in while sksundae imports (dualsteer.runtime.solvers.sundae)")
                     for name in STOOD_IN}
        stand_ins["scipy.optimize._numdiff"].group_columns = _group_columns   # read by the import itself
        sys.modules.update(stand_ins)
        try:
            import sksundae.ida  # noqa: F401
        finally:
            for name, stand_in in stand_ins.items():
                if sys.modules.get(name) is stand_in:
                    del sys.modules[name]
    import sksundae.ida

    return sksundae.ida.IDA
