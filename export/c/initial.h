/* Consistent initial conditions inside the FMU: the same three steps and the
 * same damped Newton as dualsteer.runtime.solvers.initial (initial guess from
 * the start values, static settling on the tyres, then a Newton on the
 * algebraic states and the derivatives of the differential states). */
#ifndef DUALSTEER_INITIAL_H
#define DUALSTEER_INITIAL_H

typedef struct ds_instance ds_instance;

/* y from the start values (before settling) */
void ds_initial_guess(ds_instance *c, double *y);
/* settle (if asked) and make (y, yp) consistent at t; 0, or -1 with c->message set */
int ds_consistent(ds_instance *c, double t, double *y, double *yp, int settle);

#endif
