"""Kane's equations of a kinematic tree, formed body by body in body axes.

For generalized speeds u, each body contributes with its partial velocities
(Jacobians of the mass-centre velocity v and angular velocity w, both in the
body's own axes, with respect to u):

    M  += m Jv^T Jv + Jw^T I Jw
    f  -= m Jv^T (dv/dt|_{u'=0} + w x v) + Jw^T (I dw/dt|_{u'=0} + w x I w)
    f  += sum over loads  Jp^T F  (forces)  and  Jw^T T  (torques)

so that M(q) u' = f(q, u, ...).  This is exactly the ``mass_matrix`` /
``forcing`` pair of ``sympy.physics.mechanics.KanesMethod`` for a system
without constraints (a test checks it), formed without the O(n^2 bodies) vector
dot products and global substitutions that make KanesMethod slow on this
model.  M is symmetric by construction.
"""
from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from .substitution import Substitution


def _components(vector: me.Vector, frame: me.ReferenceFrame) -> sm.Matrix:
    return vector.to_matrix(frame) if vector != 0 else sm.zeros(3, 1)


def _matmul(A: sm.Matrix, B: sm.Matrix, scale=sm.S.One) -> sm.Matrix:
    """scale * A * B, summing only the non-zero products (a factor 1 or -1 costs
    no multiplication): sympy's matrix product builds and simplifies every
    partial sum, which made it most of the time of Kane's equations."""
    rows, inner, cols = A.rows, A.cols, B.cols
    a = [[(k, A[i, k]) for k in range(inner) if A[i, k] != 0] for i in range(rows)]
    b = [[B[k, j] for j in range(cols)] for k in range(inner)]
    out = sm.zeros(rows, cols)
    for i in range(rows):
        for j in range(cols):
            terms = []
            for k, x in a[i]:
                y = b[k][j]
                if y == 0:
                    continue
                terms.append(y if x == 1 else -y if x == -1 else x * y)
            if terms:
                out[i, j] = scale * sm.Add(*terms) if scale != 1 else sm.Add(*terms)
    return out


def _cross(a: sm.Matrix, b: sm.Matrix) -> sm.Matrix:
    return sm.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class _NotLinear(Exception):
    pass


def linear_coefficients(expr: sm.Expr, speeds: frozenset) -> dict:
    """{u_r: coefficient} of an expression that is linear and homogeneous in
    ``speeds``, in one memoised pass over its (shared) subtrees; raises
    _NotLinear for anything else (a product of speeds, a speed inside a
    function or power, a speed-free term in a sum)."""
    memo: dict = {}

    def has(e) -> bool:
        key = ("has", e)
        if key not in memo:
            memo[key] = e in speeds or any(has(a) for a in e.args)
        return memo[key]

    def coeffs(e) -> dict:
        if e in memo:
            return memo[e]
        if e in speeds:
            out = {e: sm.S.One}
        elif e.is_Add:
            out = {}
            for a in e.args:
                if not has(a):
                    raise _NotLinear(e)
                for k, v in coeffs(a).items():
                    out[k] = out[k] + v if k in out else v
        elif e.is_Mul:
            active = [a for a in e.args if has(a)]
            if len(active) != 1:
                raise _NotLinear(e)
            rest = sm.Mul(*[a for a in e.args if a is not active[0]])
            out = {k: rest * v for k, v in coeffs(active[0]).items()}
        else:
            raise _NotLinear(e)
        memo[e] = out
        return out

    if expr == 0:
        return {}
    if not has(expr):
        raise _NotLinear(expr)
    return coeffs(expr)


def kane_tree(N: me.ReferenceFrame, bodies, loads, u: list, qdot_map: dict, plain: dict):
    """Mass matrix and forcing of a tree of rigid bodies with speeds ``u``.

    All velocities of a scleronomic tree are linear and homogeneous in u, so a
    partial velocity is the velocity with u_r = 1 and the other speeds 0 (a
    substitution, much cheaper than differentiation in sympy).  Time
    derivatives are taken frame by frame on the small component expressions
    (chain rule through q' = q'(u)).  ``plain`` maps q(t), u(t) to plain
    symbols; M and f are returned in plain symbols.
    """
    o = len(u)
    us = [plain[ui] for ui in u]
    qdot = {plain[qd.args[0]]: v.xreplace(plain) for qd, v in qdot_map.items()}
    unit_speeds = [{uj: (1 if j == r else 0) for j, uj in enumerate(us)} for r in range(o)]
    to_speeds, to_plain = Substitution(qdot_map), Substitution(plain)   # memoised across bodies

    def components(vec: me.Vector, frame) -> sm.Matrix:
        return to_plain(to_speeds(_components(vec, frame)))

    speed_set = frozenset(us)

    def jacobian(vec: me.Vector, frame) -> sm.Matrix:
        v = components(vec, frame)
        J = sm.zeros(3, o)
        for i in range(3):
            try:
                c = linear_coefficients(v[i], speed_set)
            except _NotLinear:          # not in the expected form: substitute unit speeds
                c = {uj: v[i].xreplace(sub) for uj, sub in zip(us, unit_speeds)}
            for j, uj in enumerate(us):
                J[i, j] = c.get(uj, sm.S.Zero)
        return J

    def rate(vec: me.Vector) -> me.Vector:
        """d/dt in N with u' = 0, as a vector."""
        out = me.Vector(0)
        for comps, F in vec.args:
            c = to_plain(to_speeds(comps))
            d = sm.zeros(3, 1)
            for qj in sorted(c.free_symbols & qdot.keys(), key=sm.default_sort_key):
                d += c.diff(qj) * qdot[qj]
            out += me.Vector([(d, F)]) + F.ang_vel_in(N).cross(me.Vector([(comps, F)]))
        return out

    M = sm.zeros(o, o)
    f = sm.zeros(o, 1)
    for body in bodies:
        if body.mass == 0:
            continue
        F = body.frame
        vel = body.masscenter.vel(N)
        omega = F.ang_vel_in(N)
        Jv = jacobian(vel, F)
        Jw = jacobian(omega, F)
        w = components(omega, F)
        inertia = to_plain(body.central_inertia.to_matrix(F))
        m = body.mass
        M += _matmul(Jv.T, Jv, m) + _matmul(Jw.T, _matmul(inertia, Jw))
        a0 = components(rate(vel), F)
        alpha0 = components(rate(omega), F)
        f -= _matmul(Jv.T, a0, m) + _matmul(Jw.T, _matmul(inertia, alpha0) + _cross(w, _matmul(inertia, w)))

    for load in loads:
        if isinstance(load, me.Force):
            vel = load.point.vel(N)
            frame = _frame_of(vel, load.force, N)
            f += _matmul(jacobian(vel, frame).T, components(load.force, frame))
        else:
            frame = load.frame
            f += _matmul(jacobian(frame.ang_vel_in(N), frame).T, components(load.torque, frame))
    return M, f


def _frame_of(vel: me.Vector, force: me.Vector, N: me.ReferenceFrame) -> me.ReferenceFrame:
    """The frame in which the force is written (most of its terms), else N."""
    frames = [frame for _, frame in force.args] if force != 0 else []
    if not frames:
        return N
    counts = {}
    for fr in frames:
        counts[fr] = counts.get(fr, 0) + 1
    return max(counts, key=lambda fr: (counts[fr], fr.name))


def qdot_map(kdes: list, q: list) -> dict:
    """Solve the kinematic differential equations for q' (linear in q')."""
    t = me.dynamicsymbols._t
    qdots = [qi.diff(t) for qi in q]
    K = sm.Matrix(kdes).jacobian(qdots)
    rest = sm.Matrix(kdes).xreplace({qd: 0 for qd in qdots})
    solution = {}
    # Solve block by block (the kdes of one joint only couple that joint's rates).
    remaining = list(range(len(kdes)))
    while remaining:
        i = remaining[0]
        block_cols = {j for j in range(len(qdots)) if K[i, j] != 0}
        block_rows = {i}
        grew = True
        while grew:
            grew = False
            for r in remaining:
                cols = {j for j in range(len(qdots)) if K[r, j] != 0}
                if r not in block_rows and cols & block_cols:
                    block_rows.add(r)
                    block_cols |= cols
                    grew = True
        rows, cols = sorted(block_rows), sorted(block_cols)
        if len(rows) != len(cols):
            raise ValueError("kinematic equations are not solvable block by block")
        Kb = K.extract(rows, cols)
        sol = Kb.LUsolve(-rest.extract(rows, [0])) if len(rows) > 1 else sm.Matrix([-rest[rows[0]] / Kb[0, 0]])
        for j, value in zip(cols, sol):
            solution[qdots[j]] = sm.trigsimp(value) if len(rows) > 1 else value
        remaining = [r for r in remaining if r not in block_rows]
    return solution
