"""One window of moving-horizon estimation as a nonlinear least-squares problem
on the generated CasADi residual F(t, y, y', p, u) = 0, solved by IPOPT.

Transcription: implicit Euler (BDF1) at the window's nodes, the filter's grid
(every multiple of 1/rate and every sample time, each interval cut into
``substeps``): at node k >= 1 the whole state y_k is a decision variable and
the DAE holds there, F(t_k, y_k, y'_k, p, u_k + du_k) = 0, with

    x'_k = (x_k - x_{k-1} - q_k) / h_k        (x: the differential states)

and y'_k of the algebraic states 0 (the residual does not depend on them:
the solver layer's consistency system has the columns F_y'[:, x] only).
Why implicit Euler: the hydraulics are stiff (pressure time constants far
below a millisecond across an open valve); an L-stable one-step rule at the
filter rate damps them as the DAE does, the nodes are where the samples are,
and the NLP's Jacobian is block-banded (each node couples to the one before
only), which IPOPT's sparse solver (MUMPS) factorises in time linear in the
window.  Collocation of higher order would multiply the variables per
interval, multiple shooting with IDAS would need 38 forward sensitivities
per interval (docs/estimation.md, "The filter").  The transcription error of
the first-order rule is part of the state noise q_k.

Decision variables, node by node (so that the nodes up to any k are a leading
block of the variables, of the residuals and of the constraints): x_0 / atol
(the arrival state), then per node y_k / atol (every state, scaled by the
manifest's absolute tolerance as the filter's P), q_k / sd(q_k), du_k /
sd(du_k).  The cost is 0.5 |r|^2 with the whitened residuals

    r = [ L^T (x_0 - x_bar) / atol ;  per node: q_k / sd, du_k / sd, (z_k - h(y_k)) / noise ]

(L L^T = P_0^-1 the arrival cost's information; a channel not sampled at a
node, or rejected, has the weight 0).  The Hessian given to IPOPT is the
Gauss-Newton matrix J_r^T J_r (``hess_lag``): the residuals are whitened and
small at the solution, the constraints' curvature is left out (the exact
Hessian needs second derivatives of F, some 100 times the cost of its
Jacobian here, and gives no better steps from a warm start), and it is the
information matrix the covariance is read from.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


@dataclass(frozen=True)
class Layout:
    """The sizes of a window: ``n`` states, ``nd`` differential, ``nn`` noisy inputs,
    ``ns`` measured channel slots, ``N`` nodes after node 0."""

    n: int
    nd: int
    nn: int
    ns: int
    N: int

    @property
    def per_node(self) -> int:
        return self.n + self.nd + self.nn

    @property
    def variables(self) -> int:
        return self.nd + self.N * self.per_node

    def state_columns(self, k: int) -> slice:
        """Columns of y_k / atol (k >= 1)."""
        start = self.nd + (k - 1) * self.per_node
        return slice(start, start + self.n)

    def rows_to(self, k: int) -> int:
        """Residual rows of the arrival cost and nodes 1..k."""
        return self.nd + k * (self.nd + self.nn + self.ns)


def _rotation_row(yaw, pitch, roll, axis: int):
    """Row ``axis`` of R(yaw, pitch, roll) body -> world (z-y-x), as runtime.viewing.rotation."""
    cy, sy, cp, sp_, cr, sr = ca.cos(yaw), ca.sin(yaw), ca.cos(pitch), ca.sin(pitch), ca.cos(roll), ca.sin(roll)
    if axis == 0:
        return [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr]
    if axis == 1:
        return [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr]
    return [-sp_, cp * sr, cp * cr]


class WindowProblem:
    """The NLP of a window of ``N`` intervals for ``model`` (its CasADi functions
    ``functions``: residual and outputs), parameter vector ``p``, the noisy inputs
    ``noisy`` (indices), the measured channel slots ``slots`` (per slot: ("output"
    or "state", index, arm or None, bias); arm: (lever arm, axis, pose output
    indices)); ``max_iter``: IPOPT's iterations per solve."""

    def __init__(self, model, functions: dict, p: np.ndarray, noisy: np.ndarray, slots: list, N: int,
                 max_iter: int):
        self.model = model
        diff = np.flatnonzero(~model.algebraic)
        n, nd, nn, ns = model.n, len(diff), len(noisy), len(slots)
        self.layout = lay = Layout(n, nd, nn, ns, N)
        self.scale = np.asarray(model.atol, dtype=float)
        nu = len(model.input_names)
        w = ca.MX.sym("w", lay.variables)
        T = ca.MX.sym("t", 1, N)
        H = ca.MX.sym("h", 1, N)
        xbar = ca.MX.sym("xbar", nd)
        L = ca.MX.sym("L", nd, nd)
        Um = ca.MX.sym("u", nu, N)
        Z = ca.MX.sym("z", ns, N)
        Wt = ca.MX.sym("wt", ns, N)
        SDQ = ca.MX.sym("sdq", nd, N)         # [state unit] sd of q_k
        SDU = ca.MX.sym("sdu", nn, N)         # [input unit] sd of du_k
        C = ca.MX.sym("c", 3, N)              # the BDF's coefficients of x_k, x_{k-1}, x_{k-2}
        D = ca.MX.sym("d", n, N)              # [state unit] the defect: IDA's step less the BDF's (module doc)
        xm1 = ca.MX.sym("xm1", nd)            # [state unit] x of the node before node 0 (held)
        self.parameter_shapes = [(1, N), (1, N), (nd, 1), (nd, nd), (nu, N), (ns, N), (ns, N), (nd, N), (nn, N),
                                 (3, N), (n, N), (nd, 1)]
        pp = ca.vertcat(*[ca.vec(a) for a in (T, H, xbar, L, Um, Z, Wt, SDQ, SDU, C, D, xm1)])
        x0 = w[:nd]
        nodes = ca.reshape(w[nd:], lay.per_node, N)
        Ys, Qs, Us = nodes[:n, :], nodes[n:n + nd, :], nodes[n + nd:, :]
        Sd = ca.DM(sp.csc_matrix((np.ones(nd), (diff, np.arange(nd))), shape=(n, nd)))    # x -> y rows
        Sn = ca.DM(sp.csc_matrix((np.ones(nn), (np.asarray(noisy, int), np.arange(nn))), shape=(nu, nn)))
        sc = ca.DM(self.scale)
        Y = Ys * ca.repmat(sc, 1, N)
        X = Y[diff.tolist(), :]
        x0p = x0 * ca.DM(self.scale[diff])
        Xprev = ca.horzcat(x0p, X[:, :N - 1])
        Xprev2 = ca.horzcat(xm1, x0p, X[:, :N - 2]) if N > 1 else xm1
        XP = (ca.repmat(C[0, :], nd, 1) * (X - SDQ * Qs - D[diff.tolist(), :]) + ca.repmat(C[1, :], nd, 1) * Xprev
              + ca.repmat(C[2, :], nd, 1) * Xprev2) / ca.repmat(H, nd, 1)
        YP = ca.mtimes(Sd, XP)
        U = Um + ca.mtimes(Sn, SDU * Us) if nn else Um
        P = ca.DM(np.asarray(p, dtype=float))
        G = functions["residual"].map(N)(T, Y - D, YP, P, U)
        Out = functions["outputs"].map(N)(T, Y, YP, P, U)
        rows = []
        for kind, i, arm, bias in slots:
            row = (Out if kind == "output" else Y)[i, :] + bias
            if arm is not None:
                lever, axis, pose = arm
                R = _rotation_row(Out[pose[0], :], Out[pose[1], :], Out[pose[2], :], axis)
                row = row + R[0] * float(lever[0]) + R[1] * float(lever[1]) + R[2] * float(lever[2])
            rows.append(row)
        Hm = ca.vertcat(*rows) if rows else ca.MX(0, N)
        per_node = ca.vertcat(Qs, Us, Wt * (Z - Hm))
        r = ca.vertcat(ca.mtimes(L.T, x0 - xbar), ca.vec(per_node))
        g = ca.vec(G)
        self._r, self._g = r, g
        J = ca.jacobian(r, w)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
        hess = ca.Function("hess_gn", [w, pp, lam_f, lam_g], [ca.triu(lam_f * ca.mtimes(J.T, J))],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
        opts = {"hess_lag": hess, "print_time": False,
                "ipopt": {"print_level": 0, "max_iter": int(max_iter), "tol": 1e-8, "acceptable_tol": 1e-6,
                          "sb": "yes", "mu_strategy": "adaptive", "linear_solver": "mumps"}}
        self.solver = ca.nlpsol("mhe", "ipopt", {"x": w, "p": pp, "f": 0.5 * ca.dot(r, r), "g": g}, opts)
        self.jacobians = ca.Function("mhe_jacobians", [w, pp], [J, ca.jacobian(g, w)])
        self.residuals = ca.Function("mhe_residuals", [w, pp], [r, g])
        self.ng = int(g.numel())

    def parameters(self, t, h, xbar, L, u, z, weight, sdq, sdu, coefficients, defect, x_before) -> np.ndarray:
        parts = [t, h, xbar, L, u, z, weight, sdq, sdu, coefficients, defect, x_before]
        return np.concatenate([np.asarray(a, dtype=float).reshape(s, order="F").ravel(order="F")
                               for a, s in zip(parts, self.parameter_shapes)])

    def solve(self, w0: np.ndarray, pp: np.ndarray, lam_g0=None) -> tuple[np.ndarray, np.ndarray, dict]:
        """(w, lam_g, IPOPT's statistics) from the start ``w0``."""
        args = {"x0": w0, "p": pp, "lbg": 0.0, "ubg": 0.0}
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        out = self.solver(**args)
        return np.asarray(out["x"]).ravel(), np.asarray(out["lam_g"]).ravel(), dict(self.solver.stats())

    def covariance_blocks(self, w: np.ndarray, pp: np.ndarray, nodes: list[int], upto: int | None = None) \
            -> list[np.ndarray]:
        """The covariance of x_k / atol (nd x nd, the filter's scaled P) at each of ``nodes``,
        from the inverse of the Gauss-Newton KKT matrix [[J_r^T J_r, G^T], [G, 0]] at ``w``;
        ``upto``: only the arrival cost and nodes 1..upto (the filtered covariance at ``upto``:
        the arrival cost of a window that starts there)."""
        lay = self.layout
        Jr, Jg = (_scipy(a) for a in self.jacobians(w, pp))
        k = lay.N if upto is None else int(upto)
        nv = lay.nd + k * lay.per_node
        Jr = Jr[:lay.rows_to(k), :nv]
        Jg = Jg[:k * lay.n, :nv]
        rows = np.asarray(abs(Jg).max(axis=1).todense()).ravel()       # each constraint row scaled to 1:
        Jg = sp.diags(1.0 / np.where(rows > 0, rows, 1.0)) @ Jg       # the same block of the inverse, a better LU
        K = sp.bmat([[Jr.T @ Jr, Jg.T], [Jg, None]], format="csc")
        lu = spla.splu(K)
        diff = np.flatnonzero(~self.model.algebraic)
        found = []
        for node in nodes:
            cols = np.arange(lay.state_columns(node).start, lay.state_columns(node).stop)[diff]
            E = np.zeros((K.shape[0], len(cols)))
            E[cols, np.arange(len(cols))] = 1.0
            C = lu.solve(E)[cols]
            found.append(0.5 * (C + C.T))
        return found


def bdf_coefficients(h: np.ndarray, h_before: np.ndarray) -> np.ndarray:
    """(3, N): x'_k = (c0 x_k + c1 x_{k-1} + c2 x_{k-2}) / h_k, the variable-step BDF2 for
    steps ``h`` (h_k = t_k - t_{k-1}) after steps ``h_before`` (t_{k-1} - t_{k-2}); implicit
    Euler where ``h_before`` is 0 (the span's first node)."""
    h, hb = np.asarray(h, dtype=float), np.asarray(h_before, dtype=float)
    c = np.zeros((3, len(h)))
    c[0], c[1] = 1.0, -1.0
    two = hb > 0
    w = h[two] / hb[two]
    c[0, two] = (1 + 2 * w) / (1 + w)
    c[1, two] = -(1 + w)
    c[2, two] = w ** 2 / (1 + w)
    return c


def _scipy(m) -> sp.csc_matrix:
    """A CasADi DM as a scipy CSC matrix."""
    m = ca.DM(m)
    cols, rows = m.sparsity().get_ccs()
    return sp.csc_matrix((np.asarray(m.nonzeros(), dtype=float), rows, cols), shape=m.shape)
