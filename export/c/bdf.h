/* Variable-step, variable-order BDF (orders 1-5) for the fully implicit DAE
 * F(t, y, y') = 0, in the fixed-leading-coefficient form of SUNDIALS IDA
 * (Brenan, Campbell, Petzold; Hindmarsh et al., ACM TOMS 31 (2005)): the same
 * predictor, Newton corrector on the iteration matrix dF/dy + cj dF/dy', local
 * error test, order and step selection and failure handling as IDA's
 * IDAStep, written anew for the FMU (no SUNDIALS code is copied).
 * Part of dualsteer's FMU export (export/c); no allocation after bdf_create. */
#ifndef DUALSTEER_BDF_H
#define DUALSTEER_BDF_H

#include <stddef.h>

#define BDF_MAXORD 5

/* residual F(t, y, yp) -> r; returns 0, or nonzero when it cannot be evaluated */
typedef int (*bdf_residual_fn)(void *ctx, double t, const double *y, const double *yp, double *r);
/* dense column-major iteration matrix J = dF/dy + cj dF/dyp (n x n) */
typedef int (*bdf_matrix_fn)(void *ctx, double t, const double *y, const double *yp, double cj, double *J);

enum {
    BDF_OK = 0,
    BDF_TOO_MUCH_WORK = -1,      /* more steps than max_steps before tstop */
    BDF_ERR_FAIL = -3,           /* error test failed repeatedly */
    BDF_CONV_FAIL = -4,          /* Newton failed repeatedly */
    BDF_SINGULAR = -6,           /* iteration matrix singular */
    BDF_RES_FAIL = -9,           /* residual not finite, repeatedly */
    BDF_STALLED = -30            /* steps too small: the solver-effort budget */
};

#define BDF_STALL_WINDOW 1000

typedef struct {
    int n;
    bdf_residual_fn res;
    bdf_matrix_fn jac;
    void *ctx;
    double rtol, hmax, hmin_mean;   /* hmin_mean: smallest mean step over BDF_STALL_WINDOW steps */
    const double *atol;
    long max_steps;                 /* per call of bdf_advance */
    /* history (modified divided differences) */
    double *phi[BDF_MAXORD + 2];
    double psi[BDF_MAXORD + 1], alpha[BDF_MAXORD + 1], beta[BDF_MAXORD + 1];
    double sigma[BDF_MAXORD + 1], gamma[BDF_MAXORD + 1];
    double tn, hh, hused, cj, cjold, cjlast, cjratio, ss, oldnrm, ck;
    double err_k, err_km1;
    int kk, kused, knew, phase, ns, started, setup_needed, jac_current;
    /* work */
    double *ewt, *ee, *delta, *yy, *yp, *ypred, *yppred, *r, *J;
    double *yp_accepted;            /* y' of the last accepted step */
    int *piv;
    double ring[BDF_STALL_WINDOW + 1];
    long ring_count;
    /* statistics */
    long nst, nre, nje, netf, ncfn;
    /* after a failure: what happened */
    double fail_t, fail_h;
} bdf_t;

/* memory for n states; NULL when out of memory */
bdf_t *bdf_create(int n, void *(*alloc)(size_t, size_t), void (*release)(void *));
void bdf_free(bdf_t *b, void (*release)(void *));
/* start (or restart: history dropped, order 1) from a consistent (y, yp) at t;
 * h_hint > 0: the distance to the first stop (sets the first step) */
void bdf_start(bdf_t *b, double t, const double *y, const double *yp, double h_hint);
/* step until tstop exactly; y, yp: the solution there. Returns BDF_OK or a failure code
 * (then y, yp hold the last successful point, b->tn its time). */
int bdf_advance(bdf_t *b, double tstop, double *y, double *yp);
const char *bdf_message(int code);

/* dense LU with partial pivoting of a column-major n x n matrix; 0, or k+1 for a zero pivot */
int dense_lu(double *A, int n, int *piv);
void dense_solve(const double *LU, int n, const int *piv, double *b);
double wrms_norm(int n, const double *v, const double *w);

#endif
