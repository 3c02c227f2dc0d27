/* PoseSensor -- planar pose measurement with seeded, reproducible noise (the unicycle's sensor).
 *
 *   (n0, n1, n2) = 3 standard normals of (seed, k = floor(t/h + 1/2)) from the counter-based
 *       generator of common/noise.h (splitmix64 + Box-Muller), the same as AttitudeSensor's
 *   x_meas = x + sigma_p n0,  y_meas = y + sigma_p n1   (m, per inertial axis)
 *   theta_meas = theta + sigma_theta n2                 (rad, not wrapped, like theta)
 *
 * Counter-based: a sample depends only on (seed, k), so runs are reproducible, reset-safe and
 * identical in CS and ME.  With sigma_p = sigma_theta = 0 the outputs equal the inputs bitwise.
 * geosmc.systems.unicycle.PoseSensorNoise is the same measurement in Python.
 */
#include <math.h>
#include "model.h"
#include "noise.h"

int model_check_parameters(ModelInstance *M) {
    int bad = 0;
    if (M->i[VRI_seed] < 0) { LOG_ERROR(M, "parameter seed must be >= 0 (got %d)", M->i[VRI_seed]); bad = 1; }
    if (!(M->r[VR_sigma_p] >= 0.0)) {
        LOG_ERROR(M, "parameter sigma_p must be >= 0 (0 = off, got %g)", M->r[VR_sigma_p]);
        bad = 1;
    }
    if (!(M->r[VR_sigma_theta] >= 0.0)) {
        LOG_ERROR(M, "parameter sigma_theta must be >= 0 (0 = off, got %g)", M->r[VR_sigma_theta]);
        bad = 1;
    }
    if (!(M->r[VR_h] > 0.0)) { LOG_ERROR(M, "parameter h must be > 0 (got %g)", M->r[VR_h]); bad = 1; }
    return bad;
}

void model_initialize(ModelInstance *M) { (void)M; }

int model_evaluate(ModelInstance *M) {
    double n[3] = {0.0, 0.0, 0.0};
    double sp = M->r[VR_sigma_p], st = M->r[VR_sigma_theta];
    if (sp > 0.0 || st > 0.0) noise_normals(M->i[VRI_seed], M->time, M->r[VR_h], 3, n);
    M->r[VR_x_meas] = sp > 0.0 ? M->r[VR_x] + sp * n[0] : M->r[VR_x];
    M->r[VR_y_meas] = sp > 0.0 ? M->r[VR_y] + sp * n[1] : M->r[VR_y];
    M->r[VR_theta_meas] = st > 0.0 ? M->r[VR_theta] + st * n[2] : M->r[VR_theta];
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
