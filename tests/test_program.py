"""Straight-line programs (derive/emit/program.py) and the substitution the
derivation uses (derive/substitution.py): partial derivatives equal sympy's,
the sparse Jacobian equals sympy's Jacobian of the same expressions, statements
come after what they need, and the memoised substitution equals xreplace."""
import numpy as np
import pytest
import sympy as sm
from dualsteer.derive import smooth
from dualsteer.derive.emit.program import cse_program, depth_first, local_partials, sparse_jacobian, tangent_program
from dualsteer.derive.substitution import Substitution

x, y, z, w = sm.symbols("x y z w", real=True)
EXPRESSIONS = [
    x * y * sm.sin(z) + z ** 3 / (1 + x ** 2),
    sm.sqrt(x ** 2 + y ** 2) * sm.atan2(y, x) - sm.exp(-z * x),
    smooth.Ramp(x - y, w) * z + smooth.RampIntegral(z, w),
    smooth.FloorMax(x * z, w) ** (-1.5) + sm.asin(y / 3) * sm.cos(x) ** 2,
    (x + y) ** z + sm.tan(w) * sm.log(x ** 2 + 1),
]


def _value(e, point):
    return float(smooth.expand_smooth(e).subs(point).evalf())


@pytest.mark.parametrize("expr", EXPRESSIONS)
def test_partials_equal_sympys(expr):
    active = {x, y, z}
    partials = local_partials(expr, active)
    point = {x: 0.7, y: -0.4, z: 1.3, w: 0.9}
    for s in active:
        reference = sm.diff(expr, s)
        if reference == 0:
            assert s not in partials
        else:
            assert _value(partials[s], point) == pytest.approx(_value(reference, point), rel=1e-12, abs=1e-12)


def test_sparse_jacobian_equals_sympys_jacobian():
    """d/dy + c d/dyp of a small residual, entry by entry (zeros where structurally zero)."""
    y0, y1, y2, p0, p1, p2 = sm.symbols("y0 y1 y2 yp0 yp1 yp2", real=True)
    c = sm.Symbol("c", real=True)
    ys, yps = [y0, y1, y2], [p0, p1, p2]
    residual = [p0 - y1 * sm.cos(y0), p1 + y0 * y2 ** 2 - sm.sin(y1) * p2, y2 * p2 - smooth.Ramp(y0, w)]
    prog = cse_program(residual)
    tangent = tangent_program(prog, ys + yps, {s: f"seed_{i}" for i, s in enumerate(ys + yps)})
    jac = sparse_jacobian(tangent, ys, yps)
    reference = sm.Matrix(residual).jacobian(ys) + c * sm.Matrix(residual).jacobian(yps)
    point = {y0: 0.3, y1: -0.8, y2: 1.7, p0: 0.2, p1: 0.5, p2: -1.1, w: 0.4, c: 7.0}
    env = dict(point)                              # symbol -> value, coefficients included
    for s, e in jac.coefficients:
        env[s] = _value(e, env)
    values = {}                                    # accumulated derivative -> value

    def combination(combo):
        total = 0.0
        for coef, value in combo:
            factor = 1.0 if value is None else point[c] if value == "c" else values[value]
            total += _value(sm.sympify(coef), env) * factor
        return total

    for name, combo in jac.steps:
        values[name] = combination(combo)
    got = np.zeros((3, 3))
    for i, j, combo in jac.entries:
        got[i, j] = combination(combo)
    want = np.array([[_value(reference[i, j], point) for j in range(3)] for i in range(3)])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    assert {(i, j) for i, j, _ in jac.entries} == {(i, j) for i in range(3) for j in range(3)
                                                   if reference[i, j] != 0}


def test_statements_follow_what_they_need():
    deps = [[], [0], [0, 1], [], [2, 3], [1]]          # 5 is needed by no root
    order = depth_first(deps, [4, 2])
    assert sorted(order) == [0, 1, 2, 3, 4]
    for i in order:
        assert all(order.index(d) < order.index(i) for d in deps[i])
    with pytest.raises(ValueError, match="cyclic"):
        depth_first([[1], [0]], [0])


def test_substitution_equals_xreplace():
    f = sm.Function("f")
    t = sm.Symbol("t")
    q = f(t)
    mapping = {q.diff(t): x * y, q: z, y: sm.cos(w)}
    shared = sm.sin(q) * q.diff(t) + q ** 2
    exprs = [shared * shared.diff(t) + sm.exp(shared), sm.Matrix([[shared, q], [q.diff(t), 1]])]
    sub = Substitution(mapping)
    for e in exprs:
        assert sub(e) == e.xreplace(mapping)
    assert sub(exprs[0]) is sub(exprs[0])            # memoised across calls
