/* Shared parameter rule for the spacecraft models: a 3x3 inertia (row-major) must be symmetric (1e-12 relative)
 * and positive definite (Cholesky). Logs a message naming the parameter; returns 1 if the rule is broken. */
#ifndef GEOSMC_INERTIA_CHECK_H
#define GEOSMC_INERTIA_CHECK_H
#include <math.h>
#include "fmi2_glue.h"
#include "so3.h"

static int check_inertia3(ModelInstance *M, const double *J, const char *name) {
    double Jmax = 0.0;
    int i, j, bad = 0;
    for (i = 0; i < 9; i++) if (fabs(J[i]) > Jmax) Jmax = fabs(J[i]);
    for (i = 0; i < 3; i++)
        for (j = i + 1; j < 3; j++)
            if (fabs(J[3*i+j] - J[3*j+i]) > 1e-12 * Jmax) {
                LOG_ERROR(M, "parameter %s must be symmetric: %s[%d,%d]=%g != %s[%d,%d]=%g", name, name, i+1, j+1,
                          J[3*i+j], name, j+1, i+1, J[3*j+i]);
                bad = 1;
            }
    if (!bad && !m3_is_spd_cholesky(J)) {
        LOG_ERROR(M, "parameter %s must be positive definite (Cholesky factorization failed)", name);
        bad = 1;
    }
    return bad;
}
#endif
