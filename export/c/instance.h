/* The FMU instance: parameters, start values, inputs, the state and the
 * integrator, and the calls into the CasADi-generated model functions. */
#ifndef DUALSTEER_INSTANCE_H
#define DUALSTEER_INSTANCE_H

#include "fmi2Functions.h"
#include "model_data.h"
#include "bdf.h"

enum { MODE_INSTANTIATED, MODE_INITIALISATION, MODE_STEP, MODE_TERMINATED, MODE_ERROR };

typedef struct ds_instance ds_instance;

struct ds_instance {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment environment;
    char name[128];
    int logging;
    int mode;
    /* values set by the importer */
    double p[DS_NP];
    double start[DS_NSTART > 0 ? DS_NSTART : 1];
    double solver[DS_NSOLVER];
    fmi2Boolean flags[DS_NBOOL];
    double u0[DS_NU > 0 ? DS_NU : 1], du[DS_NU > 0 ? DS_NU : 1], tu[DS_NU > 0 ? DS_NU : 1];
    /* the state */
    double t, t_start;
    double y[DS_N], yp[DS_N], out[DS_NOUT];
    double u[DS_NU > 0 ? DS_NU : 1];            /* inputs at the time of the last evaluation */
    double atol[DS_N];
    int initialised, outputs_current, restart, parameters_changed, terminated;
    double last_successful_time;
    bdf_t *bdf;
    /* CasADi work memory */
    const double **arg;
    double **res;
    long long *iw;
    double *w;
    double *jac_nz;
    double *work;                   /* n x n and vectors for the initial Newton */
    int *piv;
    char message[1024];
};

void ds_log(ds_instance *c, fmi2Status status, const char *category, const char *fmt, ...);
void ds_inputs_at(ds_instance *c, double t);
int ds_residual_at(void *ctx, double t, const double *y, const double *yp, double *r);
int ds_matrix_at(void *ctx, double t, const double *y, const double *yp, double cj, double *J);
int ds_outputs_at(ds_instance *c, double t, const double *y, const double *yp, double *out);
/* the tip-over check of dualsteer.runtime.tipping.TipWatch on the outputs: 1 and c->message when tipped */
int ds_tipped(ds_instance *c, double t, const double *out);

#endif
