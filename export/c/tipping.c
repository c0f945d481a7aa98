/* The tip-over check of dualsteer/runtime/tipping.py (TipWatch.tipped), on the
 * FMU's output vector at a communication point: two wheels of one side or of
 * one axle lifted (penetration <= 0) and the mass centre, seen from above,
 * beyond the line through the other two wheels.  The wheels and their pairs
 * (ds_tip_pairs, model_data.h) come from the model's vehicle description. */
#include "instance.h"

#include <stdio.h>
#include <string.h>

#if DS_TIP

static double sign(double x) { return (x > 0) - (x < 0); }
#endif

int ds_tipped(ds_instance *c, double t, const double *out) {
#if DS_TIP
    int up[4], n_up = 0;
    for (int w = 0; w < 4; w++) {
        up[w] = out[ds_tip_pen[w]] <= 0.0;
        n_up += up[w];
    }
    if (n_up < 2) return 0;
    double mass = 0.0, centre[2] = {0.0, 0.0};
    for (int b = 0; b < DS_NBODY; b++) {
        double m = c->p[ds_body_mass_p[b]];
        mass += m;
        centre[0] += m * out[ds_body_xy[b][0]];
        centre[1] += m * out[ds_body_xy[b][1]];
    }
    centre[0] /= mass;
    centre[1] /= mass;
    for (int k = 0; k < 4; k++) {
        int i = ds_tip_pairs[k][0], j = ds_tip_pairs[k][1];   /* a side or an axle */
        if (!(up[i] && up[j])) continue;
        int rest[2], nr = 0;
        for (int w = 0; w < 4; w++)
            if (w != i && w != j) rest[nr++] = w;
        double a[2] = {out[ds_tip_wxy[rest[0]][0]], out[ds_tip_wxy[rest[0]][1]]};
        double b[2] = {out[ds_tip_wxy[rest[1]][0]], out[ds_tip_wxy[rest[1]][1]]};
        double lifted[2] = {0.5 * (out[ds_tip_wxy[i][0]] + out[ds_tip_wxy[j][0]]),
                            0.5 * (out[ds_tip_wxy[i][1]] + out[ds_tip_wxy[j][1]])};
        double edge[2] = {b[0] - a[0], b[1] - a[1]};
        double normal[2] = {-edge[1], edge[0]};
        double side_lifted = sign(normal[0] * (lifted[0] - a[0]) + normal[1] * (lifted[1] - a[1]));
        double side_centre = sign(normal[0] * (centre[0] - a[0]) + normal[1] * (centre[1] - a[1]));
        if (side_centre != 0 && side_centre != side_lifted) {
            snprintf(c->message, sizeof(c->message),
                     "tipped over at t = %.3f s: wheels %s and %s lifted and the mass centre beyond the line "
                     "through wheels %s and %s", t, ds_wheel_names[i], ds_wheel_names[j],
                     ds_wheel_names[rest[0]], ds_wheel_names[rest[1]]);
            return 1;
        }
    }
#else
    (void)c; (void)t; (void)out;
#endif
    return 0;
}
