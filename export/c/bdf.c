/* Variable-step, variable-order BDF for F(t, y, y') = 0: see bdf.h. */
#include "bdf.h"

#include <math.h>
#include <string.h>

#define MAXNCF 10        /* Newton failures per step */
#define MAXNEF 10        /* error test failures per step */
#define MAXCOR 4         /* Newton iterations per attempt */
#define EPCON 0.33       /* Newton tolerance, in units of the local error weights */
#define RATEMAX 0.9      /* Newton convergence rate beyond which it fails */
#define XRATE 0.25       /* |cj / cj at the last matrix - 1| beyond which the matrix is rebuilt */
#define UROUND 2.220446049250313e-16

enum { STEP_OK = 0, NLS_FAIL = 1, NLS_SINGULAR = 2, NLS_RES = 3, ERR_TEST_FAIL = 4 };

double wrms_norm(int n, const double *v, const double *w) {
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        double x = v[i] * w[i];
        s += x * x;
    }
    return sqrt(s / n);
}

/* y -= a x over m entries (restrict: the compiler vectorises it) */
static void axpy_minus(int m, double a, const double *restrict x, double *restrict y) {
    for (int i = 0; i < m; i++) y[i] -= a * x[i];
}

int dense_lu(double *A, int n, int *piv) {
    for (int k = 0; k < n; k++) {
        double *ck = A + (long)k * n;
        int p = k;
        double big = fabs(ck[k]);
        for (int i = k + 1; i < n; i++)
            if (fabs(ck[i]) > big) { big = fabs(ck[i]); p = i; }
        piv[k] = p;
        if (big == 0.0) return k + 1;       /* as LAPACK: only an exact zero pivot; NaN goes on */
        if (p != k)
            for (int j = 0; j < n; j++) {
                double *cj = A + (long)j * n;
                double t = cj[k]; cj[k] = cj[p]; cj[p] = t;
            }
        double inv = 1.0 / ck[k];
        for (int i = k + 1; i < n; i++) ck[i] *= inv;
        for (int j = k + 1; j < n; j++) {
            double *cj = A + (long)j * n;
            double a = cj[k];
            if (a != 0.0) axpy_minus(n - k - 1, a, ck + k + 1, cj + k + 1);
        }
    }
    return 0;
}

void dense_solve(const double *LU, int n, const int *piv, double *b) {
    for (int k = 0; k < n; k++) {         /* the row interchanges first (L is stored in their final order) */
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int k = 0; k < n; k++) {
        const double *ck = LU + (long)k * n;
        double bk = b[k];
        if (bk != 0.0) axpy_minus(n - k - 1, bk, ck + k + 1, b + k + 1);
    }
    for (int k = n - 1; k >= 0; k--) {
        const double *ck = LU + (long)k * n;
        b[k] /= ck[k];
        double bk = b[k];
        if (bk != 0.0) axpy_minus(k, bk, ck, b);
    }
}

const char *bdf_message(int code) {
    switch (code) {
    case BDF_OK: return "Successful function return.";
    case BDF_TOO_MUCH_WORK: return "Could not reach endpoint after 'max_num_steps'.";
    case BDF_ERR_FAIL: return "Error tests failed too many times, or reached min step size.";
    case BDF_CONV_FAIL: return "Convergence tests failed too many times, or reached min step size.";
    case BDF_SINGULAR: return "Linear solver setup function unrecoverably failed.";
    case BDF_RES_FAIL: return "'resfn' returned recoverable errors, but the solver cannot recover";
    case BDF_STALLED: return "steps too small";
    default: return "An unrecognized error occurred within the solver.";
    }
}

bdf_t *bdf_create(int n, void *(*alloc)(size_t, size_t), void (*release)(void *)) {
    bdf_t *b = (bdf_t *)alloc(1, sizeof(bdf_t));
    if (!b) return 0;
    memset(b, 0, sizeof(*b));
    b->n = n;
    int nvec = BDF_MAXORD + 2 + 9;
    double *block = (double *)alloc((size_t)(nvec * n + (long)n * n), sizeof(double));
    b->piv = (int *)alloc((size_t)n, sizeof(int));
    if (!block || !b->piv) {
        if (block) release(block);
        if (b->piv) release(b->piv);
        release(b);
        return 0;
    }
    for (int j = 0; j < BDF_MAXORD + 2; j++) b->phi[j] = block + (long)j * n;
    double *w = block + (long)(BDF_MAXORD + 2) * n;
    b->ewt = w; w += n;
    b->ee = w; w += n;
    b->delta = w; w += n;
    b->yy = w; w += n;
    b->yp = w; w += n;
    b->ypred = w; w += n;
    b->yppred = w; w += n;
    b->r = w; w += n;
    b->yp_accepted = w; w += n;
    b->J = w;
    return b;
}

void bdf_free(bdf_t *b, void (*release)(void *)) {
    if (!b) return;
    release(b->phi[0]);
    release(b->piv);
    release(b);
}

static void set_weights(bdf_t *b, const double *y) {
    for (int i = 0; i < b->n; i++) b->ewt[i] = 1.0 / (b->rtol * fabs(y[i]) + b->atol[i]);
}

void bdf_start(bdf_t *b, double t, const double *y, const double *yp, double h_hint) {
    int n = b->n;
    b->tn = t;
    memcpy(b->phi[0], y, sizeof(double) * n);
    set_weights(b, y);
    /* first step as IDA chooses it: 0.001 of the distance to the first stop,
       at most 0.5 / |y'|_wrms, at most hmax */
    double h = 0.001 * (h_hint > 0 ? h_hint : 1.0);
    double ypnorm = wrms_norm(n, yp, b->ewt);
    if (ypnorm > 0.5 / h) h = 0.5 / ypnorm;
    if (h > b->hmax) h = b->hmax;
    for (int i = 0; i < n; i++) b->phi[1][i] = h * yp[i];
    b->hh = h;
    b->hused = 0.0;
    b->kk = 1;
    b->kused = 0;
    b->knew = 1;
    b->ns = 0;
    b->phase = 0;
    b->psi[0] = h;
    b->cj = 1.0 / h;
    b->cjlast = b->cj;
    b->cjold = b->cj;
    b->cjratio = 1.0;
    b->ss = 20.0;
    b->started = 0;
    b->setup_needed = 1;
    b->jac_current = 0;
    memcpy(b->yy, y, sizeof(double) * n);
    memcpy(b->yp, yp, sizeof(double) * n);
    b->ring_count = 0;
}

static void set_coefficients(bdf_t *b) {
    int kk = b->kk;
    if (b->hh != b->hused || kk != b->kused) b->ns = 0;
    b->ns = b->ns + 1 < b->kused + 2 ? b->ns + 1 : b->kused + 2;
    if (kk + 1 >= b->ns) {
        double temp1 = b->hh;
        b->beta[0] = 1.0;
        b->alpha[0] = 1.0;
        b->gamma[0] = 0.0;
        b->sigma[0] = 1.0;
        for (int i = 1; i <= kk; i++) {
            double temp2 = b->psi[i - 1];
            b->psi[i - 1] = temp1;
            b->beta[i] = b->beta[i - 1] * b->psi[i - 1] / temp2;
            temp1 = temp2 + b->hh;
            b->alpha[i] = b->hh / temp1;
            b->sigma[i] = i * b->sigma[i - 1] * b->alpha[i];
            b->gamma[i] = b->gamma[i - 1] + b->alpha[i - 1] / b->hh;
        }
        b->psi[kk] = temp1;
    }
    double alphas = 0.0, alpha0 = 0.0;
    for (int i = 0; i < kk; i++) {
        alphas -= 1.0 / (i + 1);
        alpha0 -= b->alpha[i];
    }
    b->cjlast = b->cj;
    b->cj = -alphas / b->hh;
    double ck = fabs(b->alpha[kk] + alphas - alpha0);
    b->ck = ck > b->alpha[kk] ? ck : b->alpha[kk];
    for (int i = b->ns; i <= kk; i++) {
        double *p = b->phi[i];
        double be = b->beta[i];
        for (int j = 0; j < b->n; j++) p[j] *= be;
    }
}

static void restore(bdf_t *b, double saved_t) {
    b->tn = saved_t;
    for (int j = 1; j <= b->kk; j++) b->psi[j - 1] = b->psi[j] - b->hh;
    for (int i = b->ns; i <= b->kk; i++) {
        double *p = b->phi[i];
        double inv = 1.0 / b->beta[i];
        for (int j = 0; j < b->n; j++) p[j] *= inv;
    }
}

static int all_finite(int n, const double *v) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* the Newton corrector: y = ypred + ee, y' = y'pred + cj ee */
static int corrector(bdf_t *b) {
    int n = b->n, kk = b->kk;
    if (!b->started) {
        b->cjold = b->cj;
        b->ss = 20.0;
        b->setup_needed = 1;
    }
    b->cjratio = b->cj / b->cjold;
    double lo = (1.0 - XRATE) / (1.0 + XRATE);
    if (b->cjratio < lo || b->cjratio > 1.0 / lo) b->setup_needed = 1;
    if (b->cj != b->cjlast) b->ss = 100.0;
    /* predictor */
    for (int j = 0; j < n; j++) {
        double s = 0.0, d = 0.0;
        for (int i = 0; i <= kk; i++) s += b->phi[i][j];
        for (int i = 1; i <= kk; i++) d += b->gamma[i] * b->phi[i][j];
        b->ypred[j] = s;
        b->yppred[j] = d;
    }
    int setup = b->setup_needed;
    for (int attempt = 0; attempt < 2; attempt++) {
        memset(b->ee, 0, sizeof(double) * n);
        b->jac_current = 0;
        int result = NLS_FAIL;
        for (int m = 0; m < MAXCOR; m++) {
            for (int j = 0; j < n; j++) {
                b->yy[j] = b->ypred[j] + b->ee[j];
                b->yp[j] = b->yppred[j] + b->cj * b->ee[j];
            }
            b->nre++;
            if (b->res(b->ctx, b->tn, b->yy, b->yp, b->r) != 0 || !all_finite(n, b->r)) {
                result = NLS_RES;
                break;
            }
            if (setup && m == 0) {
                b->nje++;
                if (b->jac(b->ctx, b->tn, b->yy, b->yp, b->cj, b->J) != 0 || dense_lu(b->J, n, b->piv) != 0) {
                    b->setup_needed = 1;
                    return NLS_SINGULAR;
                }
                b->cjold = b->cj;
                b->cjratio = 1.0;
                b->ss = 20.0;
                b->setup_needed = 0;
                b->jac_current = 1;
                setup = 0;
            }
            for (int j = 0; j < n; j++) b->delta[j] = -b->r[j];
            dense_solve(b->J, n, b->piv, b->delta);
            if (b->cjratio != 1.0) {
                double s = 2.0 / (1.0 + b->cjratio);
                for (int j = 0; j < n; j++) b->delta[j] *= s;
            }
            for (int j = 0; j < n; j++) b->ee[j] += b->delta[j];
            double delnrm = wrms_norm(n, b->delta, b->ewt);
            if (!isfinite(delnrm)) { result = NLS_FAIL; break; }
            if (m == 0) {
                b->oldnrm = delnrm;
                if (delnrm <= 1e-4 * 1e-4 * EPCON) { result = STEP_OK; break; }
            } else {
                double rate = pow(delnrm / b->oldnrm, 1.0 / m);
                if (rate > RATEMAX) { result = NLS_FAIL; break; }
                b->ss = rate / (1.0 - rate);
            }
            if (b->ss * delnrm <= EPCON) { result = STEP_OK; break; }
        }
        if (result == STEP_OK) {
            for (int j = 0; j < n; j++) {
                b->yy[j] = b->ypred[j] + b->ee[j];
                b->yp[j] = b->yppred[j] + b->cj * b->ee[j];
            }
            return STEP_OK;
        }
        if (b->jac_current) return result;       /* with a fresh matrix: a real failure */
        setup = 1;                                /* retry once with a fresh matrix */
    }
    return NLS_FAIL;
}

static int error_test(bdf_t *b) {
    int n = b->n, kk = b->kk;
    double enorm_k = wrms_norm(n, b->ee, b->ewt);
    b->err_k = b->sigma[kk] * enorm_k;
    double terr_k = (kk + 1) * b->err_k;
    b->knew = kk;
    b->err_km1 = 0.0;
    if (kk > 1) {
        for (int j = 0; j < n; j++) b->delta[j] = b->phi[kk][j] + b->ee[j];
        b->err_km1 = b->sigma[kk - 1] * wrms_norm(n, b->delta, b->ewt);
        double terr_km1 = kk * b->err_km1;
        if (kk > 2) {
            for (int j = 0; j < n; j++) b->delta[j] += b->phi[kk - 1][j];
            double err_km2 = b->sigma[kk - 2] * wrms_norm(n, b->delta, b->ewt);
            double terr_km2 = (kk - 1) * err_km2;
            if ((terr_km1 > terr_km2 ? terr_km1 : terr_km2) <= terr_k) b->knew = kk - 1;
        } else if (terr_km1 <= 0.5 * terr_k) {
            b->knew = kk - 1;
        }
    }
    return b->ck * enorm_k > 1.0 ? ERR_TEST_FAIL : STEP_OK;
}

static void complete_step(bdf_t *b) {
    int n = b->n;
    b->nst++;
    int kdiff = b->kk - b->kused;
    b->kused = b->kk;
    b->hused = b->hh;
    if (b->knew == b->kk - 1 || b->kk == BDF_MAXORD) b->phase = 1;
    if (b->phase == 0) {
        if (b->nst > 1) {
            b->kk++;
            double hnew = 2.0 * b->hh;
            if (hnew > b->hmax) hnew = b->hmax;
            b->hh = hnew;
        }
    } else {
        enum { UNSET, LOWER, MAINTAIN, RAISE } action = UNSET;
        double err_kp1 = 0.0;
        if (b->knew == b->kk - 1) action = LOWER;
        else if (b->kk == BDF_MAXORD) action = MAINTAIN;
        else if (b->kk + 1 >= b->ns || kdiff == 1) action = MAINTAIN;
        if (action == UNSET) {
            for (int j = 0; j < n; j++) b->delta[j] = b->ee[j] - b->phi[b->kk + 1][j];
            err_kp1 = wrms_norm(n, b->delta, b->ewt) / (b->kk + 2);
            /* choose among orders k-1, k, k+1 by the local truncation error norms */
            double terr_k = (b->kk + 1) * b->err_k, terr_kp1 = (b->kk + 2) * err_kp1;
            if (b->kk == 1) {
                action = terr_kp1 >= 0.5 * terr_k ? MAINTAIN : RAISE;
            } else {
                double terr_km1 = b->kk * b->err_km1;
                double lo = terr_k < terr_kp1 ? terr_k : terr_kp1;
                if (terr_km1 <= lo) action = LOWER;
                else if (terr_kp1 >= terr_k) action = MAINTAIN;
                else action = RAISE;
            }
        }
        double err_knew = b->err_k;
        if (action == RAISE) { b->kk++; err_knew = err_kp1; }
        else if (action == LOWER) { b->kk--; err_knew = b->err_km1; }
        double hnew = b->hh;
        double rr = pow(2.0 * err_knew + 1e-4, -1.0 / (b->kk + 1));
        if (rr >= 2.0) {
            hnew = 2.0 * b->hh;
            if (hnew > b->hmax) hnew = b->hmax;
        } else if (rr <= 1.0) {
            rr = rr < 0.5 ? 0.5 : (rr > 0.9 ? 0.9 : rr);
            hnew = b->hh * rr;
        }
        b->hh = hnew;
    }
    if (b->kused < BDF_MAXORD) memcpy(b->phi[b->kused + 1], b->ee, sizeof(double) * n);
    for (int j = 0; j < n; j++) b->phi[b->kused][j] += b->ee[j];
    for (int i = b->kused - 1; i >= 0; i--)
        for (int j = 0; j < n; j++) b->phi[i][j] += b->phi[i + 1][j];
}

/* one step from tn towards tstop (never beyond it) */
static int one_step(bdf_t *b, double tstop) {
    int ncf = 0, nef = 0;
    double saved_t = b->tn;
    set_weights(b, b->phi[0]);
    for (;;) {
        /* the last few steps to tstop: equal ones, no longer than hh (up to 1 % longer), so
           that no short step is left before tstop and a step size that divides the distance
           between stops stays constant across them */
        int at_stop = 0;
        double remaining = tstop - b->tn;
        if (b->hh >= remaining - 4.0 * UROUND * fabs(tstop)) {
            b->hh = remaining;
            at_stop = 1;
        } else if (remaining < 4.0 * b->hh) {
            double pieces = ceil(remaining / (1.01 * b->hh));
            if (pieces <= 1.0) {
                b->hh = remaining;
                at_stop = 1;
            } else {
                double even = remaining / pieces;
                if (fabs(even - b->hh) > 1e-9 * b->hh) b->hh = even;   /* not for round-off: h stays constant */
            }
        }
        set_coefficients(b);
        b->tn = at_stop ? tstop : saved_t + b->hh;
        int flag = corrector(b);
        if (flag == STEP_OK) flag = error_test(b);
        if (flag == STEP_OK) break;
        restore(b, saved_t);
        b->phase = 1;
        if (flag == ERR_TEST_FAIL) {
            nef++;
            b->netf++;
            if (nef >= MAXNEF || b->hh <= 4.0 * UROUND * fabs(b->tn)) return BDF_ERR_FAIL;
            double rr;
            if (nef == 1) {
                double err_knew = b->kk == b->knew ? b->err_k : b->err_km1;
                b->kk = b->knew;
                rr = 0.9 * pow(2.0 * err_knew + 1e-4, -1.0 / (b->kk + 1));
                rr = rr < 0.25 ? 0.25 : (rr > 0.9 ? 0.9 : rr);
            } else {
                b->kk = nef == 2 ? b->knew : 1;
                rr = 0.25;
            }
            b->hh *= rr;
        } else {
            ncf++;
            b->ncfn++;
            b->setup_needed = 1;
            if (ncf >= MAXNCF || b->hh <= 4.0 * UROUND * fabs(b->tn))
                return flag == NLS_SINGULAR ? BDF_SINGULAR : (flag == NLS_RES ? BDF_RES_FAIL : BDF_CONV_FAIL);
            b->hh *= 0.25;
        }
        if (!b->started) {          /* a failed first step: the history is y0 and h y0' */
            double ratio = b->hh / b->psi[0];
            b->psi[0] = b->hh;
            for (int j = 0; j < b->n; j++) b->phi[1][j] *= ratio;
        }
    }
    b->started = 1;
    memcpy(b->yp_accepted, b->yp, sizeof(double) * b->n);      /* y' of the last accepted step */
    complete_step(b);
    return BDF_OK;
}

int bdf_advance(bdf_t *b, double tstop, double *y, double *yp) {
    int n = b->n;
    long steps = 0;
    while (b->tn < tstop) {
        double before = b->tn;
        int flag = one_step(b, tstop);
        if (flag != BDF_OK) {           /* the last accepted point: y there, and its y' */
            b->fail_t = before;
            b->fail_h = b->hh;
            memcpy(y, b->phi[0], sizeof(double) * n);
            if (b->started) memcpy(yp, b->yp_accepted, sizeof(double) * n);
            return flag;
        }
        steps++;
        /* the solver-effort budget: the mean of the last BDF_STALL_WINDOW steps */
        b->ring[b->ring_count % (BDF_STALL_WINDOW + 1)] = b->tn;
        b->ring_count++;
        if (b->ring_count > BDF_STALL_WINDOW && b->hmin_mean > 0) {
            double oldest = b->ring[b->ring_count % (BDF_STALL_WINDOW + 1)];
            if (b->tn - oldest < BDF_STALL_WINDOW * b->hmin_mean) {
                b->fail_t = b->tn;
                b->fail_h = (b->tn - oldest) / BDF_STALL_WINDOW;
                memcpy(y, b->yy, sizeof(double) * n);
                memcpy(yp, b->yp, sizeof(double) * n);
                return BDF_STALLED;
            }
        }
        if (steps > b->max_steps && b->tn < tstop) {
            b->fail_t = b->tn;
            b->fail_h = b->hused;
            memcpy(y, b->yy, sizeof(double) * n);
            memcpy(yp, b->yp, sizeof(double) * n);
            return BDF_TOO_MUCH_WORK;
        }
    }
    memcpy(y, b->yy, sizeof(double) * n);
    memcpy(yp, b->yp, sizeof(double) * n);
    return BDF_OK;
}
