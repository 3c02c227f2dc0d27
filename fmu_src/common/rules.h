/* rules.h -- the parameter rules several models state alike (with their logged messages) and the symmetric
 * actuator limit.  Include after model.h: it uses the model's vr.h (REAL_NAME; VR_tau_max where the model has it).
 *
 *   check_positive_params(M, vr, n): each listed Real parameter must be > 0, "parameter <name> must be > 0 (got v)";
 *   check_tau_max(M): the torque limit tau_max must be >= 0 (0 = off), "... (0 = off, got v)";
 *   clip_sym(x, lim): x clipped to [-lim, lim] when lim > 0, else x unchanged (a NaN passes through).
 * Each check logs every broken rule with LOG_ERROR and returns 1 if any is broken, else 0.
 */
#ifndef GEOSMC_RULES_H
#define GEOSMC_RULES_H
#include "model.h"

static inline int check_positive_params(ModelInstance *M, const unsigned *vr, unsigned n) {
    unsigned k;
    int bad = 0;
    for (k = 0; k < n; k++)
        if (!(M->r[vr[k]] > 0.0)) {
            LOG_ERROR(M, "parameter %s must be > 0 (got %g)", REAL_NAME[vr[k]], M->r[vr[k]]);
            bad = 1;
        }
    return bad;
}

#ifdef VR_tau_max
static inline int check_tau_max(ModelInstance *M) {
    if (!(M->r[VR_tau_max] >= 0.0)) {
        LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off, got %g)", M->r[VR_tau_max]);
        return 1;
    }
    return 0;
}
#endif

static inline double clip_sym(double x, double lim) {
    if (lim > 0.0) { if (x > lim) x = lim; if (x < -lim) x = -lim; }
    return x;
}

#endif
