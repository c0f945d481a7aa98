/* Consistent initial conditions: see initial.h (a port of
 * dualsteer/runtime/solvers/initial.py: initial_guess, consistent, _newton). */
#include "initial.h"
#include "instance.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define NEWTON_TOL 1e-13
#define NEWTON_MAX_ITER 60
#define STALLED_ITERATIONS 5
#define ROUND_OFF_RESIDUAL 1e-9
#define LOOP_CLOSURE_LIMIT 1e-10    /* [m] */

void ds_initial_guess(ds_instance *c, double *y) {
    const double *p = c->p;
    memset(y, 0, sizeof(double) * DS_N);
#if DS_VEHICLE
    y[DS_IX_X] = c->start[DS_START_X];
    y[DS_IX_Y] = c->start[DS_START_Y];
    y[DS_IX_YAW] = c->start[DS_START_HEADING];
    y[DS_IX_VX] = c->start[DS_START_SPEED];
    for (int k = 0; k < DS_NSPIN; k++) y[ds_spin_dot[k]] = c->start[DS_START_SPEED] / p[DS_P_RADIUS];
    {   /* start slightly pressed into the ground so that every tyre carries load */
        double mass = 0.0;
        for (int k = 0; k < DS_NMASS; k++) mass += p[ds_mass_p[k]];
        double drop = 0.0;   /* a tyre radius other than the design wheel-centre height */
        for (int k = 0; k < DS_NWHEEL_CM; k++) drop += (p[ds_wheel_cm_z[k]] - p[DS_P_RADIUS]) / DS_NWHEEL_CM;
        y[DS_IX_Z] = -drop - mass * p[DS_P_GRAVITY] / (4.0 * p[DS_P_KZ]) - p[DS_P_CONTACT_WIDTH];
    }
#if DS_TERRAIN
    {   /* on the sloped plane: V1's z axis along its normal, its reference point at its height */
        double slope = p[DS_P_SLOPE], rise = p[DS_P_SLOPE_HEADING];
        double tn = tan(slope), s = sqrt(1.0 + tn * tn);
        double normal[3] = {-tn * cos(rise) / s, -tn * sin(rise) / s, 1.0 / s};
        double heading = c->start[DS_START_HEADING], ch = cos(heading), sh = sin(heading);
        double nb[3] = {ch * normal[0] + sh * normal[1], -sh * normal[0] + ch * normal[1], normal[2]};
        y[DS_IX_ROLL] = -asin(nb[1]);
        y[DS_IX_PITCH] = atan2(nb[0], nb[2]);
        double x0 = c->start[DS_START_X], y0 = c->start[DS_START_Y];
        double ground = tn * (x0 * cos(rise) + y0 * sin(rise));
        y[DS_IX_Z] = ground + y[DS_IX_Z] / normal[2];
    }
#endif
#endif
    for (int k = 0; k < DS_NPRESSURE; k++) {
#if DS_START_PRESSURE >= 0
        double tank = DS_P_TANK >= 0 ? p[DS_P_TANK] : 0.0;
        y[ds_pressure_states[k]] = c->flags[DS_FLAG_TANK] ? tank : c->start[DS_START_PRESSURE];
#endif
    }
    for (int k = 0; k < DS_NSTART_STATES; k++) y[ds_start_state[k]] = c->start[DS_START_STATES0 + k];
}

static double norm2(int m, const double *v) {
    double s = 0.0;
    for (int i = 0; i < m; i++) s += v[i] * v[i];
    return sqrt(s);
}

static int finite_all(int m, const double *v) {
    for (int i = 0; i < m; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* the two systems of the initial conditions as G(z) = 0 with their Jacobians */
typedef struct {
    ds_instance *c;
    double t;
    int settle;                 /* 1: static settling, 0: consistency */
    double *y, *yp;             /* the full state that z is placed into */
    double *r, *J, *J1;         /* n, n x n, n x n */
} system_t;

static int place(system_t *s, const double *z) {
    if (s->settle) {
        for (int k = 0; k < DS_NSETTLE; k++) s->y[ds_settle_cols[k]] = z[k];
    } else {
        for (int k = 0; k < DS_NALG; k++) s->y[ds_alg[k]] = z[k];
        for (int k = 0; k < DS_NDIFF; k++) s->yp[ds_diff[k]] = z[DS_NALG + k];
    }
    return 0;
}

static int system_size(const system_t *s) { return s->settle ? DS_NSETTLE : DS_N; }

static int fun(system_t *s, const double *z, double *g) {
    place(s, z);
    if (ds_residual_at(s->c, s->t, s->y, s->yp, s->r) != 0) return -1;
    if (s->settle)
        for (int k = 0; k < DS_NSETTLE; k++) g[k] = s->r[ds_settle_rows[k]];
    else
        memcpy(g, s->r, sizeof(double) * DS_N);
    return 0;
}

/* column-major m x m Jacobian of G into A */
static int jac(system_t *s, const double *z, double *A) {
    int n = DS_N;
    place(s, z);
    if (ds_matrix_at(s->c, s->t, s->y, s->yp, 0.0, s->J) != 0) return -1;
    if (s->settle) {
        int m = DS_NSETTLE;
        for (int j = 0; j < m; j++)
            for (int i = 0; i < m; i++) A[(long)j * m + i] = s->J[(long)ds_settle_cols[j] * n + ds_settle_rows[i]];
        return 0;
    }
    if (ds_matrix_at(s->c, s->t, s->y, s->yp, 1.0, s->J1) != 0) return -1;
    for (int k = 0; k < DS_NALG; k++)
        memcpy(A + (long)k * n, s->J + (long)ds_alg[k] * n, sizeof(double) * n);
    for (int k = 0; k < DS_NDIFF; k++) {
        double *col = A + (long)(DS_NALG + k) * n;
        const double *a = s->J1 + (long)ds_diff[k] * n, *b = s->J + (long)ds_diff[k] * n;
        for (int i = 0; i < n; i++) col[i] = a[i] - b[i];
    }
    return 0;
}

/* Newton with a simple backtracking on the residual norm (initial.py: _newton) */
static int newton(system_t *s, double *z, double *work, int *piv, const char *what, int *iterations) {
    ds_instance *c = s->c;
    int m = system_size(s);
    double *A = work, *r = A + (long)m * m, *dz = r + m, *z_new = dz + m, *r_new = z_new + m, *best = r_new + m;
    double norms[NEWTON_MAX_ITER + 1];
    int nn = 0;
    if (fun(s, z, r) != 0) goto failed_eval;
    memcpy(best, z, sizeof(double) * m);
    double best_norm = norm2(m, r);
    for (int it = 1; it <= NEWTON_MAX_ITER; it++) {
        if (jac(s, z, A) != 0) goto failed_eval;
        for (int i = 0; i < m; i++) dz[i] = -r[i];
        if (dense_lu(A, m, piv) != 0) {
            snprintf(c->message, sizeof(c->message), "%s: singular Jacobian (Singular matrix)", what);
            return -1;
        }
        dense_solve(A, m, piv, dz);
        double step = 1.0, norm0 = norm2(m, r);
        for (int ls = 0; ls < 30; ls++) {
            for (int i = 0; i < m; i++) z_new[i] = z[i] + step * dz[i];
            if (fun(s, z_new, r_new) != 0) goto failed_eval;
            double nr = norm2(m, r_new);
            double floor0 = norm0 > 1e-300 ? norm0 : 1e-300;
            if ((finite_all(m, r_new) && nr <= floor0 * (1.0 - 1e-4 * step)) || nr < 1e-14) break;
            step *= 0.5;
        }
        memcpy(z, z_new, sizeof(double) * m);
        memcpy(r, r_new, sizeof(double) * m);
        int small = 1;
        for (int i = 0; i < m; i++)
            if (!(fabs(step * dz[i]) <= NEWTON_TOL * (1.0 + fabs(z[i])))) { small = 0; break; }
        if (small) { *iterations = it; place(s, z); return 0; }
        norms[nn++] = norm2(m, r);
        if (norms[nn - 1] < best_norm) { memcpy(best, z, sizeof(double) * m); best_norm = norms[nn - 1]; }
        if (nn > STALLED_ITERATIONS && best_norm <= ROUND_OFF_RESIDUAL &&
            best_norm > 0.5 * norms[nn - 1 - STALLED_ITERATIONS]) {
            memcpy(z, best, sizeof(double) * m);
            *iterations = it;
            place(s, z);
            return 0;
        }
    }
    snprintf(c->message, sizeof(c->message), "%s: Newton did not converge in %d iterations (residual %.3e)",
             what, NEWTON_MAX_ITER, norm2(m, r));
    return -1;
failed_eval:
    snprintf(c->message, sizeof(c->message), "%s: the model functions could not be evaluated", what);
    return -1;
}

int ds_consistent(ds_instance *c, double t, double *y, double *yp, int settle) {
    int n = DS_N, iterations = 0;
    double *J = c->work, *J1 = J + (long)n * n, *r = J1 + (long)n * n, *z = r + n, *work = z + n;
    system_t s = {c, t, 0, y, yp, r, J, J1};
    memset(yp, 0, sizeof(double) * n);
    if (settle && DS_NSETTLE > 0) {
        double rest_yp[DS_N];
        memset(rest_yp, 0, sizeof(rest_yp));
        double y_rest[DS_N];
        memcpy(y_rest, y, sizeof(y_rest));
        for (int k = 0; k < DS_NREST; k++) y_rest[ds_rest_zero[k]] = 0.0;
        system_t st = {c, t, 1, y_rest, rest_yp, r, J, J1};
        for (int k = 0; k < DS_NSETTLE; k++) z[k] = y_rest[ds_settle_cols[k]];
        if (newton(&st, z, work, c->piv, "static settling", &iterations) != 0) {
#if DS_TERRAIN
            char first[1024];
            memcpy(first, c->message, sizeof(first));
            snprintf(c->message, sizeof(c->message),
                     "%s: no static equilibrium on the wheels on this ground (terrain.slope %.1f deg; the settling "
                     "holds height, pitch and roll with the tyres' side forces at zero; `dualsteer tipover` gives "
                     "the slope at which the tractor tips; initial.settle = false drops it onto the slope instead)",
                     first, c->p[DS_P_SLOPE] * 57.29577951308232);
#endif
            return -1;
        }
        for (int k = 0; k < DS_NSETTLE; k++) y[ds_settle_cols[k]] = z[k];
    }
    for (int k = 0; k < DS_NALG; k++) z[k] = y[ds_alg[k]];
    for (int k = 0; k < DS_NDIFF; k++) z[DS_NALG + k] = yp[ds_diff[k]];
    if (newton(&s, z, work, c->piv, "consistent initial conditions", &iterations) != 0) return -1;
    if (ds_residual_at(c, t, y, yp, r) != 0) {
        snprintf(c->message, sizeof(c->message), "consistent initial conditions: the residual could not be evaluated");
        return -1;
    }
    double worst = 0.0;
    for (int k = 0; k < DS_NPOSROWS; k++)
        if (fabs(r[ds_position_rows[k]]) > worst) worst = fabs(r[ds_position_rows[k]]);
    if (worst > LOOP_CLOSURE_LIMIT) {
        snprintf(c->message, sizeof(c->message), "loop closure residual %.2e m after Newton", worst);
        return -1;
    }
    return 0;
}
