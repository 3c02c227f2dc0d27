/* AttitudeSensor -- attitude and rate measurement with seeded, reproducible noise.
 *
 *   n = 6 standard normals of (seed, k = floor(t/h + 1/2)) from the counter-based
 *       generator of common/noise.h (splitmix64 + Box-Muller)
 *   R_meas = R exp(hat(sigma_R (n0, n1, n2)))   (body-frame attitude error)
 *   Omega_meas = Omega + sigma_Omega (n3, n4, n5)
 *
 * Counter-based: a sample depends only on (seed, k), not on the call history,
 * so runs are reproducible, reset-safe and identical in CS and ME.  With
 * sigma_R = sigma_Omega = 0 the outputs equal the inputs bitwise.
 * geosmc.systems.spacecraft.AttitudeSensorNoise is the same measurement in Python.
 */
#include <math.h>
#include "model.h"
#include "noise.h"
#include "so3.h"

int model_check_parameters(ModelInstance *M) {
    int bad = 0;
    if (M->i[VRI_seed] < 0) { LOG_ERROR(M, "parameter seed must be >= 0 (got %d)", M->i[VRI_seed]); bad = 1; }
    if (!(M->r[VR_sigma_R] >= 0.0)) { LOG_ERROR(M, "parameter sigma_R must be >= 0 (0 = off)"); bad = 1; }
    if (!(M->r[VR_sigma_Omega] >= 0.0)) { LOG_ERROR(M, "parameter sigma_Omega must be >= 0 (0 = off)"); bad = 1; }
    if (!(M->r[VR_h] > 0.0)) { LOG_ERROR(M, "parameter h must be > 0 (got %g)", M->r[VR_h]); bad = 1; }
    return bad;
}

void model_initialize(ModelInstance *M) { (void)M; }

int model_evaluate(ModelInstance *M) {
    double n[6], x[3], E[9], Rm[9];
    double sR = M->r[VR_sigma_R], sW = M->r[VR_sigma_Omega];
    int i;
    if (sR > 0.0 || sW > 0.0) noise_normals(M->i[VRI_seed], M->time, M->r[VR_h], 6, n);
    else for (i = 0; i < 6; i++) n[i] = 0.0;
    if (sR > 0.0) {
        for (i = 0; i < 3; i++) x[i] = sR * n[i];
        so3_exp(x, E);
        m3_mul(&M->r[VR_R], E, Rm);
        for (i = 0; i < 9; i++) M->r[VR_R_meas + i] = Rm[i];
    } else {
        for (i = 0; i < 9; i++) M->r[VR_R_meas + i] = M->r[VR_R + i];
    }
    for (i = 0; i < 3; i++) M->r[VR_Omega_meas + i] = M->r[VR_Omega + i] + sW * n[3 + i];
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
