"""The straight-line lowering that every generated numba module carries
(derive/emit/straight_line.py): the jitted code computes bit for bit what
CPython computes running the same plain-Python body, in one LLVM function or
split into parts, and refuses what it cannot lower with a message that names
the line."""
import importlib.util
import math
import sys

import numpy as np
import pytest
from dualsteer.derive.emit.numba_module import LOWERING

BODY = '''
import math

import numba as nb
import numpy as np

{lowering}


def _ramp(x, w):
    return 0.0 if x <= 0.0 else (x*x*(2.0*w - x)/(w*w) if w > x else x)


def _kernel(t, y, out, m):
    """Every form of the grammar."""
    y_0 = y[0]
    y_1 = y[1]
    a = -y_0*t + (3.0/4.0)*y_1 - 2
    b = a**2.5 if a > 0.0 else math.exp(a) - math.atan2(y_1, y_0)
    c = max(a, b, y_1) + min(a, 0.5) - abs(y_1 - 1.0) + _ramp(y_0, 0.7)
    d = (1.0 if (a < b and y_1 != 0.0) or y_0 >= 2.0 else 0.0) + +c
    out[0] = a
    out[1] = b/c
    out[2] = math.sqrt(c*c + 1.0)*math.sin(d)**3
    out[3] = d - t/(1.0/math.sqrt(abs(b) + 1.0))
    m[1, 2] = a*b - c
    m[0, 0] = y[1] + d


@_intrinsic
def _kernel_lowered(typingctx, t, y, out, m):
    return nb.void(t, y, out, m), _lowered('_kernel')


@nb.njit(error_model='numpy')
def kernel(t, y, out, m):
    _kernel_lowered(t, y, out, m)


def _unsupported(t, y, out, m):
    a = y[0] % 2.0
    out[0] = a


@_intrinsic
def _unsupported_lowered(typingctx, t, y, out, m):
    return nb.void(t, y, out, m), _lowered('_unsupported')


@nb.njit(error_model='numpy')
def unsupported(t, y, out, m):
    _unsupported_lowered(t, y, out, m)
'''


def _module(tmp_path, name, part_size=None):
    text = BODY.format(lowering=LOWERING)
    if part_size is not None:
        text = text.replace("_PART_SIZE = ", f"_PART_SIZE = {part_size}  # ", 1)
    path = tmp_path / f"{name}.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("part_size", [None, 40])
def test_jitted_code_computes_what_python_computes(tmp_path, part_size):
    """One LLVM function, and (part_size 40) one part per statement passing values on."""
    mod = _module(tmp_path, f"lowering_{part_size}", part_size)
    rng = np.random.default_rng(5)
    for _ in range(50):
        t = float(rng.uniform(-2, 2))
        y = rng.normal(0, 1.5, 2)
        got, want = np.full(4, np.nan), np.full(4, np.nan)
        mg, mw = np.zeros((2, 3)), np.zeros((2, 3))
        mod.kernel(t, y, got, mg)
        mod._kernel(t, y, want, mw)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(mg, mw)
    assert math.isfinite(want[0])


def test_unsupported_code_is_refused_with_its_line(tmp_path):
    mod = _module(tmp_path, "lowering_bad")
    with pytest.raises(Exception, match=r"_unsupported, line \d+: .*y\[0\] % 2.0"):
        mod.unsupported(0.0, np.zeros(2), np.zeros(4), np.zeros((2, 3)))
