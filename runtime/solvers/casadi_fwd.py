"""The forward derivative of the semi-explicit DAE that IDAS's sensitivity
equations evaluate, as C: ``fwd1_daeF`` from daeF's Jacobian.

CasADi integrates k forward sensitivities as k extra copies of the DAE; every
residual evaluation of that augmented system calls ``fwd1_daeF`` once per
direction at the same point (t, x, z, p, u) (``External::get_forward`` maps it
over the directions), and CasADi's own ``fwd1_daeF`` (AD of ``daeF``) repeats
the whole derivative each time: about 12 us per direction for the tractor,
nine tenths of an integration with ten directions.  The one here evaluates the
Jacobian once per point, ``jacF`` (d(ode, alg)/d(x, z)) and the parameter
columns of the parameters being differentiated, ``jac_p_selected``, keeps it
(per thread) and answers each direction with a sparse product; seeds in t, u
or on other parameters go through CasADi's AD (``fwd1_daeF_ad``), so it is the
same function as CasADi's for any seed.

Per step, not per point (the default, :func:`set_per_step`): the Jacobian is
kept for every point at the same (t, p, u), that is for all Newton iterates of
one IDAS step, which share t.  The sensitivity equations of a step are then
linearised at its first point, the step's prediction, instead of at each
iterate: a change of the order of the step's corrector, which is of the order
of its local error, so the sensitivities keep the accuracy of the integration
(headland_turn at rtol 1e-5 against rtol 1e-10, errors as a fraction of each
channel's largest sensitivity: median 1.4e-4 and 99th percentile 5.8e-3 per
step, 9.4e-5 and 5.9e-3 per point; docs/performance.md), at one Jacobian per
step instead of one per Newton iteration (the run 14 % cheaper).  At tight tolerances the
two agree to the tolerance (tests/test_sensitivities.py).  After a failed step
IDAS tries again at another t; a retry at the same t starts again from the
same prediction.

The parameter columns are compiled per set of parameters (a small C file
linked with the model's object file, :func:`dualsteer.runtime.solvers.casadi_c.sensitivity_library`).
"""
from __future__ import annotations

import numpy as np

FORWARD_INPUTS = ("t", "x", "z", "p", "u", "out_ode", "out_alg", "fwd_t", "fwd_x", "fwd_z", "fwd_p", "fwd_u")
FORWARD_OUTPUTS = ("fwd_ode", "fwd_alg")


def selected_jacobian(daeF, selected):
    """jac_p_selected(t, x, z, p, u) -> d[ode; alg]/d p[selected] (sparse, (nx + nz) x len(selected))."""
    import casadi as ca

    names = ["t", "x", "z", "p", "u"]
    args = [ca.SX.sym(n, daeF.sparsity_in(i)) for i, n in enumerate(names)]
    res = ca.vertcat(*daeF(*args))
    return ca.Function("jac_p_selected", args, [ca.jacobian(res, args[3][list(selected)])], names, ["jac"])


def c_array(name: str, values, ctype: str = "casadi_int", suffix: str = "") -> str:
    values = [int(v) for v in values] or [0]
    body = ", ".join(f"{v}{suffix}" for v in values)
    return f"static const {ctype} {name}[{len(values)}] = {{{body}}};\n"


def _ccs(sp) -> tuple[list[int], list[int]]:
    return list(sp.colind()), list(sp.row())


def _forwarders(name: str, raw: str) -> str:
    """C: the external-function API of ``name`` (the wrapper defined with it)
    answered by the generated function ``raw``."""
    return f"""
extern casadi_int {raw}_n_in(void);
extern casadi_int {raw}_n_out(void);
extern casadi_real {raw}_default_in(casadi_int i);
extern const char* {raw}_name_in(casadi_int i);
extern const char* {raw}_name_out(casadi_int i);
extern const casadi_int* {raw}_sparsity_in(casadi_int i);
extern const casadi_int* {raw}_sparsity_out(casadi_int i);
CASADI_SYMBOL_EXPORT casadi_int {name}_n_in(void) {{ return {raw}_n_in(); }}
CASADI_SYMBOL_EXPORT casadi_int {name}_n_out(void) {{ return {raw}_n_out(); }}
CASADI_SYMBOL_EXPORT casadi_real {name}_default_in(casadi_int i) {{ return {raw}_default_in(i); }}
CASADI_SYMBOL_EXPORT const char* {name}_name_in(casadi_int i) {{ return {raw}_name_in(i); }}
CASADI_SYMBOL_EXPORT const char* {name}_name_out(casadi_int i) {{ return {raw}_name_out(i); }}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_in(casadi_int i) {{ return {raw}_sparsity_in(i); }}
CASADI_SYMBOL_EXPORT const casadi_int* {name}_sparsity_out(casadi_int i) {{ return {raw}_sparsity_out(i); }}
CASADI_SYMBOL_EXPORT int {name}_checkout(void) {{ return 0; }}
CASADI_SYMBOL_EXPORT void {name}_release(int mem) {{ }}
CASADI_SYMBOL_EXPORT void {name}_incref(void) {{ }}
CASADI_SYMBOL_EXPORT void {name}_decref(void) {{ }}
"""


def object_functions(functions: dict) -> list:
    """The functions of a model's sensitivity object file: ``daeF`` and ``jacF``
    as ``daeF_raw`` and ``jacF_raw`` (the set's library wraps them, see
    :func:`forward_source`), ``daeF_jacF`` (both at once), and ``dae``,
    ``fwd1_daeF_ad``, ``outputs``, ``fwd1_outputs``, ``states``."""
    daeF = functions["daeF"]
    names = [daeF.name_in(i) for i in range(daeF.n_in())]
    blocks = ["jac:ode:x", "jac:alg:x", "jac:ode:z", "jac:alg:z"]
    return [functions["dae"], daeF.factory("daeF_raw", names, ["ode", "alg"]),
            daeF.factory("jacF_raw", names, blocks), daeF.factory("daeF_jacF", names, ["ode", "alg"] + blocks),
            functions["fwd1_daeF_ad"], functions["outputs"], functions["fwd1_outputs"], functions["states"]]


def forward_source(daeF, jacF, fwd_ad, jac_sel, selected) -> str:
    """C of ``fwd1_daeF`` (CasADi's external-function API) for a set of parameters
    ``selected`` (indices into p); it calls ``jacF`` and ``fwd1_daeF_ad`` (the
    model's object file) and ``jac_p_selected`` (the same C file): the
    declarations and tables, then the cache of the Jacobian, ``daeF`` and
    ``jacF`` around it, ``fwd1_daeF``, and the external-function API."""
    tables, n_jac, n_ps = _tables(daeF, jacF, fwd_ad, jac_sel, selected)
    return "".join([tables, _cache_c(n_jac, n_ps), _dae_c(), _forward_c(), _api_c()])


def _tables(daeF, jacF, fwd_ad, jac_sel, selected) -> tuple[str, int, int]:
    """The C declarations and constant tables of :func:`forward_source`, and the
    numbers of nonzeros of jacF and of the set's parameter columns."""
    nx, nz, n_p, nu = (daeF.size1_in(i) for i in (1, 2, 3, 4))
    for i, n in enumerate((1, nx, nz, n_p, nu)):
        assert daeF.sparsity_in(i).is_dense() and daeF.size1_in(i) == n and daeF.size2_in(i) == 1
    assert [fwd_ad.name_in(i) for i in range(fwd_ad.n_in())] == list(FORWARD_INPUTS)
    slot = np.full(n_p, -1, dtype=int)
    slot[list(selected)] = np.arange(len(selected))
    c = ["/* fwd1_daeF from daeF's Jacobian, for the parameters listed in ds_selected;\n"
         "   generated by dualsteer.runtime.solvers.casadi_fwd (see there); not edited by hand. */\n",
         "#include <stdlib.h>\n#include <string.h>\n",
         f"#define DS_NX {nx}\n#define DS_NZ {nz}\n#define DS_NP {n_p}\n#define DS_NU {nu}\n",
         f"#define DS_NS {len(selected)}\n",
         "#define DS_NKEY (1 + DS_NX + DS_NZ + DS_NP + DS_NU)\n",
         "".join(f"extern int {f}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, "
                 f"int mem);\nextern int {f}_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, "
                 f"casadi_int* sz_w);\n" for f in ("jacF_raw", "daeF_raw", "daeF_jacF")),
         "extern int fwd1_daeF_ad(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, "
         "int mem);\n",
         "extern int fwd1_daeF_ad_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, "
         "casadi_int* sz_w);\n",
         c_array("ds_selected", selected), c_array("ds_slot", slot),
         c_array("ds_off_set", [0 if i >= 0 else 0xFFFFFFFFFFFFFFFF for i in slot], "unsigned long long", "ULL")]
    n_jac = _jacobian_tables(c, jacF, nx, nz)
    n_ps = _parameter_tables(c, jac_sel)
    _layout_tables(c, daeF, fwd_ad)
    return "".join(c), n_jac, n_ps


def _jacobian_tables(c: list, jacF, nx: int, nz: int) -> int:
    """jacF's four blocks (ode, x), (alg, x), (ode, z), (alg, z), written one
    after the other into a buffer, as one matrix d(ode, alg)/d(x, z) by rows
    (CSR): column indices and, per nonzero, its place in the buffer."""
    triplets, block_off = [], [0]
    for k, (row_off, col_off) in enumerate(((0, 0), (nx, 0), (0, nx), (nx, nx))):
        colind, row = _ccs(jacF.sparsity_out(k))
        for col in range(len(colind) - 1):
            for q in range(colind[col], colind[col + 1]):
                triplets.append((row[q] + row_off, col + col_off, block_off[-1] + q))
        block_off.append(block_off[-1] + len(row))
    n_jac = block_off[-1]
    c.append(c_array("ds_block_off", block_off))    # where the four blocks start in the buffer
    triplets.sort()
    rowptr = np.searchsorted([t[0] for t in triplets], np.arange(nx + nz + 1))
    c.append(c_array("ds_rowptr", rowptr, "int"))
    c.append(c_array("ds_col", [t[1] for t in triplets], "int"))
    c.append(c_array("ds_src", [t[2] for t in triplets], "int"))
    return n_jac


def _parameter_tables(c: list, jac_sel) -> int:
    """The set's parameter columns (CCS)."""
    colind, row = _ccs(jac_sel.sparsity_out(0))
    c.append(c_array("ds_ps_colind", colind, "int"))
    c.append(c_array("ds_ps_row", row, "int"))
    return len(row)


def _layout_tables(c: list, daeF, fwd_ad) -> None:
    """The output layouts of daeF (the forward outputs have the same sparsity), and
    the sparsity of fwd1_daeF's 12 inputs and 2 outputs."""
    ode_rows = list(daeF.sparsity_out(0).row())
    alg_rows = list(daeF.sparsity_out(1).row())
    assert list(fwd_ad.sparsity_out(0).row()) == ode_rows and list(fwd_ad.sparsity_out(1).row()) == alg_rows
    c.append(c_array("ds_ode_rows", ode_rows, "int"))
    c.append(c_array("ds_alg_rows", alg_rows, "int"))
    c.append(f"#define DS_NNZ_ODE {len(ode_rows)}\n#define DS_NNZ_ALG {len(alg_rows)}\n")
    # sparsity of the 12 inputs and 2 outputs, CasADi's compact form for dense vectors
    for i in range(fwd_ad.n_in()):
        sp = fwd_ad.sparsity_in(i)
        c.append(c_array(f"ds_sp_in{i}", [sp.size1(), sp.size2(), 1] if sp.is_dense()
                        else [sp.size1(), sp.size2(), *sp.colind(), *sp.row()]))
    for i in range(2):
        sp = fwd_ad.sparsity_out(i)
        c.append(c_array(f"ds_sp_out{i}", [sp.size1(), sp.size2(), 1] if sp.is_dense()
                        else [sp.size1(), sp.size2(), *sp.colind(), *sp.row()]))


def _cache_c(n_jac: int, n_ps: int) -> str:
    """The per-thread cache of daeF's Jacobian and the point it holds; ``ds_fill``."""
    return f"""
typedef struct {{
  int valid;
  casadi_real key[DS_NKEY];
  casadi_real buf[{max(n_jac, 1)}];    /* jacF's output */
  casadi_real j[{max(n_jac, 1)}];      /* the same by rows */
  casadi_real ps[{max(n_ps, 1)}];      /* jac_p_selected */
}} ds_cache_t;
/* the Jacobian at the last point, one per thread (allocated on first use; a pointer in thread-local
   storage: every access to a thread-local variable of a shared library is a call) */
static _Thread_local ds_cache_t* ds_cache_of_thread = 0;

static const casadi_int ds_key_size[5] = {{1, DS_NX, DS_NZ, DS_NP, DS_NU}};

/* 1: the Jacobian is kept for every point at the same (t, p, u), i.e. for the Newton iterates of an
   IDAS step (linearised at the step's first point, its prediction); 0: at every point (x, z) */
static int ds_per_step = 1;

/* called before every integration: it also forgets this thread's Jacobian, so that a run never starts
   on the Jacobian of another run's point at the same (t, p, u) (the end of the segment before, on the
   same worker; the same segment in an earlier fit), which made results depend on that history */
CASADI_SYMBOL_EXPORT void ds_set_per_step(int per_step) {{
  ds_per_step = per_step;
  if (ds_cache_of_thread) ds_cache_of_thread->valid = 0;
}}

/* the point (t, x, z, p, u) is the one in the cache, bit for bit (a null argument is zero); unless
   ``full``, per step (t, p, u) only */
static int ds_same_point(const casadi_real** arg, const casadi_real* key, int full) {{
  casadi_int i, j, off = 0;
  for (i = 0; i < 5; ++i) {{
    if (!full && ds_per_step && (i == 1 || i == 2)) {{
      off += ds_key_size[i];
      continue;
    }}
    if (arg[i]) {{
      if (memcmp(key + off, arg[i], ds_key_size[i] * sizeof(casadi_real)) != 0) return 0;
    }} else {{
      for (j = 0; j < ds_key_size[i]; ++j) if (key[off + j] != 0) return 0;
    }}
    off += ds_key_size[i];
  }}
  return 1;
}}

static void ds_keep_point(const casadi_real** arg, casadi_real* key) {{
  casadi_int i, off = 0;
  for (i = 0; i < 5; ++i) {{
    if (arg[i]) memcpy(key + off, arg[i], ds_key_size[i] * sizeof(casadi_real));
    else memset(key + off, 0, ds_key_size[i] * sizeof(casadi_real));
    off += ds_key_size[i];
  }}
}}

static casadi_int ds_max(casadi_int a, casadi_int b) {{ return a > b ? a : b; }}

static ds_cache_t* ds_cache(void) {{
  if (!ds_cache_of_thread) ds_cache_of_thread = (ds_cache_t*) calloc(1, sizeof(ds_cache_t));
  return ds_cache_of_thread;
}}

/* daeF's Jacobian at the point arg (and, where ode and alg are not null, daeF itself: one call of
   daeF_jacF, the two with their common subexpressions) and the set's parameter columns, into the cache;
   sarg, sres: scratch of 5 and 6 pointers */
static int ds_fill(ds_cache_t* c, const casadi_real** arg, casadi_real* ode, casadi_real* alg,
                   const casadi_real** sarg, casadi_real** sres, casadi_int* iw, casadi_real* w) {{
  casadi_int i, k;
  c->valid = 0;
  for (i = 0; i < 5; ++i) sarg[i] = arg[i];
  sres[0] = ode;
  sres[1] = alg;
  for (i = 0; i < 4; ++i) sres[2 + i] = c->buf + ds_block_off[i];
  if (daeF_jacF(sarg, sres, iw, w, 0)) return 1;
  for (k = 0; k < {n_jac}; ++k) c->j[k] = c->buf[ds_src[k]];
  sres[0] = c->ps;
  if (jac_p_selected(sarg, sres, iw, w, 0)) return 1;
  ds_keep_point(arg, c->key);
  c->valid = 1;
  return 0;
}}

"""


def _dae_c() -> str:
    """``daeF`` and ``jacF`` as IDAS calls them, around the cache."""
    return """/* daeF as IDAS calls it: at the first point of a step (per step) or at every new point (per point)
   together with the Jacobian, kept for fwd1_daeF and jacF; at the other iterates of a step alone */
CASADI_SYMBOL_EXPORT int daeF(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w,
                              int mem) {
  ds_cache_t* c = ds_cache();
  if (!c) return 1;
  if (c->valid && ds_same_point(arg, c->key, 0)) return daeF_raw(arg, res, iw, w, 0);
  return ds_fill(c, arg, res[0], res[1], arg + 5, res + 2, iw, w);
}

CASADI_SYMBOL_EXPORT int daeF_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w) {
  /* its 5 inputs and 2 outputs, then the scratch of ds_fill (5 and 6 pointers) or of daeF_raw */
  casadi_int a[3], r[3], iw[3], w[3], i, A = 5, R = 6, I = 0, W = 0;
  daeF_raw_work(&a[0], &r[0], &iw[0], &w[0]);
  daeF_jacF_work(&a[1], &r[1], &iw[1], &w[1]);
  jac_p_selected_work(&a[2], &r[2], &iw[2], &w[2]);
  for (i = 0; i < 3; ++i) {
    A = ds_max(A, a[i]); R = ds_max(R, r[i]); I = ds_max(I, iw[i]); W = ds_max(W, w[i]);
  }
  if (sz_arg) *sz_arg = 5 + A;
  if (sz_res) *sz_res = 2 + R;
  if (sz_iw) *sz_iw = I;
  if (sz_w) *sz_w = W;
  return 0;
}

/* jacF (IDAS's iteration matrix): the kept Jacobian if it is this point's, bit for bit */
CASADI_SYMBOL_EXPORT int jacF(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w,
                              int mem) {
  ds_cache_t* c = ds_cache_of_thread;
  casadi_int b;
  if (c && c->valid && ds_same_point(arg, c->key, 1)) {
    for (b = 0; b < 4; ++b) {
      if (res[b]) memcpy(res[b], c->buf + ds_block_off[b], (ds_block_off[b + 1] - ds_block_off[b]) * sizeof(casadi_real));
    }
    return 0;
  }
  return jacF_raw(arg, res, iw, w, 0);
}

CASADI_SYMBOL_EXPORT int jacF_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w) {
  return jacF_raw_work(sz_arg, sz_res, sz_iw, sz_w);
}

"""


def _forward_c() -> str:
    """``fwd1_daeF``: the kept Jacobian times the seeds (CasADi's AD for the rest)."""
    return """CASADI_SYMBOL_EXPORT int fwd1_daeF_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw,
                                        casadi_int* sz_w) {
  casadi_int a[3], r[3], iw[3], w[3];
  daeF_jacF_work(&a[0], &r[0], &iw[0], &w[0]);
  jac_p_selected_work(&a[1], &r[1], &iw[1], &w[1]);
  fwd1_daeF_ad_work(&a[2], &r[2], &iw[2], &w[2]);
  if (sz_arg) *sz_arg = 12 + ds_max(ds_max(ds_max(a[0], a[1]), a[2]), 5);
  if (sz_res) *sz_res = 2 + ds_max(ds_max(ds_max(r[0], r[1]), r[2]), 6);
  if (sz_iw) *sz_iw = ds_max(ds_max(iw[0], iw[1]), iw[2]);
  if (sz_w) *sz_w = ds_max(ds_max(w[0], w[1]), DS_NP + DS_NNZ_ODE + DS_NNZ_ALG + w[2]);
  return 0;
}

CASADI_SYMBOL_EXPORT int fwd1_daeF(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w,
                                   int mem) {
  ds_cache_t* c = ds_cache();
  casadi_real d[DS_NX + DS_NZ], sd[DS_NX + DS_NZ];
  const casadi_real** sarg = arg + 12;
  casadi_real** sres = res + 2;
  const casadi_real *ft = arg[7], *fx = arg[8], *fz = arg[9], *fp = arg[10], *fu = arg[11];
  casadi_int i, k, s, other = 0;
  if (!c) return 1;
  if (!c->valid || !ds_same_point(arg, c->key, 0)) {
    if (ds_fill(c, arg, 0, 0, sarg, sres, iw, w)) return 1;
  }
  for (i = 0; i < DS_NX; ++i) sd[i] = fx ? fx[i] : 0;
  for (i = 0; i < DS_NZ; ++i) sd[DS_NX + i] = fz ? fz[i] : 0;
  {
    /* four partial sums per row: a single one is bound by the latency of its additions */
    const casadi_real* jv = c->j;
    for (i = 0; i < DS_NX + DS_NZ; ++i) {
      casadi_real a0 = 0, a1 = 0, a2 = 0, a3 = 0;
      const int end = ds_rowptr[i + 1];
      for (k = ds_rowptr[i]; k + 3 < end; k += 4) {
        a0 += jv[k] * sd[ds_col[k]];
        a1 += jv[k + 1] * sd[ds_col[k + 1]];
        a2 += jv[k + 2] * sd[ds_col[k + 2]];
        a3 += jv[k + 3] * sd[ds_col[k + 3]];
      }
      for (; k < end; ++k) a0 += jv[k] * sd[ds_col[k]];
      d[i] = (a0 + a1) + (a2 + a3);
    }
  }
  if (fp) {
    for (s = 0; s < DS_NS; ++s) {
      casadi_real v = fp[ds_selected[s]];
      if (v == 0) continue;
      for (k = ds_ps_colind[s]; k < ds_ps_colind[s + 1]; ++k) d[ds_ps_row[k]] += c->ps[k] * v;
    }
    {
      /* a seed on a parameter outside the set? (a scan without branches; -0.0 is zero) */
      unsigned long long bits = 0, b;
      for (i = 0; i < DS_NP; ++i) {
        memcpy(&b, fp + i, sizeof b);
        bits |= (b << 1) & ds_off_set[i];
      }
      if (bits) other = 1;
    }
  }
  if (ft && ft[0] != 0) other = 1;
  if (fu) for (i = 0; i < DS_NU; ++i) if (fu[i] != 0) other = 1;
  if (res[0]) for (i = 0; i < DS_NNZ_ODE; ++i) res[0][i] = d[ds_ode_rows[i]];
  if (res[1]) for (i = 0; i < DS_NNZ_ALG; ++i) res[1][i] = d[DS_NX + ds_alg_rows[i]];
  if (other) {
    /* seeds in t, u or on parameters outside the set: CasADi's forward derivative */
    casadi_real *prest = w, *ode = w + DS_NP, *alg = ode + DS_NNZ_ODE;
    for (i = 0; i < DS_NP; ++i) prest[i] = (fp && ds_slot[i] < 0) ? fp[i] : 0;
    for (i = 0; i < 7; ++i) sarg[i] = arg[i];
    sarg[7] = ft; sarg[8] = 0; sarg[9] = 0; sarg[10] = prest; sarg[11] = fu;
    sres[0] = ode; sres[1] = alg;
    if (fwd1_daeF_ad(sarg, sres, iw, alg + DS_NNZ_ALG, 0)) return 1;
    if (res[0]) for (i = 0; i < DS_NNZ_ODE; ++i) res[0][i] += ode[i];
    if (res[1]) for (i = 0; i < DS_NNZ_ALG; ++i) res[1][i] += alg[i];
  }
  return 0;
}

"""


def _api_c() -> str:
    """The external-function API of the wrappers and of ``fwd1_daeF``."""
    return f"""{_forwarders("daeF", "daeF_raw")}{_forwarders("jacF", "jacF_raw")}
CASADI_SYMBOL_EXPORT casadi_int fwd1_daeF_n_in(void) {{ return 12; }}
CASADI_SYMBOL_EXPORT casadi_int fwd1_daeF_n_out(void) {{ return 2; }}
CASADI_SYMBOL_EXPORT casadi_real fwd1_daeF_default_in(casadi_int i) {{ return 0; }}
CASADI_SYMBOL_EXPORT int fwd1_daeF_checkout(void) {{ return 0; }}
CASADI_SYMBOL_EXPORT void fwd1_daeF_release(int mem) {{ }}
CASADI_SYMBOL_EXPORT void fwd1_daeF_incref(void) {{ }}
CASADI_SYMBOL_EXPORT void fwd1_daeF_decref(void) {{ }}
CASADI_SYMBOL_EXPORT const char* fwd1_daeF_name_in(casadi_int i) {{
  static const char* names[12] = {{{", ".join(f'"{n}"' for n in FORWARD_INPUTS)}}};
  return i >= 0 && i < 12 ? names[i] : 0;
}}
CASADI_SYMBOL_EXPORT const char* fwd1_daeF_name_out(casadi_int i) {{
  static const char* names[2] = {{{", ".join(f'"{n}"' for n in FORWARD_OUTPUTS)}}};
  return i >= 0 && i < 2 ? names[i] : 0;
}}
CASADI_SYMBOL_EXPORT const casadi_int* fwd1_daeF_sparsity_in(casadi_int i) {{
  switch (i) {{
{"".join(f"    case {i}: return ds_sp_in{i};" + chr(10) for i in range(12))}    default: return 0;
  }}
}}
CASADI_SYMBOL_EXPORT const casadi_int* fwd1_daeF_sparsity_out(casadi_int i) {{
  switch (i) {{
    case 0: return ds_sp_out0;
    case 1: return ds_sp_out1;
    default: return 0;
  }}
}}
"""


def set_per_step(path, per_step: bool) -> None:
    """Where the ``fwd1_daeF`` of the library at ``path`` linearises the
    sensitivity equations: once per IDAS step (``True``, the default; the
    Jacobian of the step's first point, its prediction, for all its Newton
    iterates) or at every point (``False``: the exact forward derivative).
    Called before every integration: it also forgets the calling thread's
    Jacobian, so that a run's result does not depend on the runs before it.
    The library is the one CasADi has loaded (the same path, the same copy)."""
    import ctypes

    ctypes.CDLL(str(path)).ds_set_per_step(ctypes.c_int(1 if per_step else 0))
