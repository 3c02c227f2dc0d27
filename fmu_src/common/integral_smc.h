/* integral_smc.h -- the integral action of the integral geometric sliding-mode controllers (issue 18,
 * docs/integral_smc.md; RotorISMC, SpacecraftISMC), the same operations in the same order as
 * geosmc.control.IntegralSlidingModeTracking (integral_norm, integral_rate, update_controller_state):
 *
 *   integral_check_parameters: k_i >= 0 (0 = no integral), integral_limit >= 0 (0 = no bound), and k_i = 0 in Model
 *     Exchange (z is a sampled-data state advanced in doStep); logs every broken rule, returns 1 if any, else 0.
 *   integral_norm: |z|_N = sqrt(z' N z / nbar) (N n x n row-major, nbar its mean diagonal), N z in Nz.
 *   integral_sample(M, n, N, nbar, on, h): z(t + h) from the outputs sigma and tau at t (model_sample):
 *     unchanged when the integral is off or some |tau_i| >= tau_max > 0 (conditional integration), else
 *     z + h zdot with zdot = sigma, its outward part removed on the boundary of |z|_N <= integral_limit
 *     (within 1e-12 relative), and the sum rescaled onto the ball when outside (integral_limit 0 = no bound).
 * Include after model.h in a model with the Real parameters k_i, integral_limit, tau_max and the n-element outputs
 * z (a discrete state), sigma and tau (n <= INTEGRAL_MAX_N).
 */
#ifndef GEOSMC_INTEGRAL_SMC_H
#define GEOSMC_INTEGRAL_SMC_H
#include <math.h>
#include "model.h"

#define INTEGRAL_MAX_N 3

static inline int integral_check_parameters(ModelInstance *M) {
    int bad = 0;
    if (!(M->r[VR_k_i] >= 0.0)) { LOG_ERROR(M, "parameter k_i must be >= 0 (0 = no integral; got %g)", M->r[VR_k_i]); bad = 1; }
    if (!(M->r[VR_integral_limit] >= 0.0)) {
        LOG_ERROR(M, "parameter integral_limit must be >= 0 (0 = no bound; got %g)", M->r[VR_integral_limit]); bad = 1;
    }
    if (M->r[VR_k_i] > 0.0 && M->kind != MK_CO_SIMULATION) {
        LOG_ERROR(M, "parameter k_i must be 0 in Model Exchange: the integral z is a sampled-data state advanced "
                  "in doStep (use Co-Simulation)");
        bad = 1;
    }
    return bad;
}

/* a . b, summed in index order */
static inline double integral_dot(int n, const double *a, const double *b) {
    double s = a[0] * b[0];
    int k;
    for (k = 1; k < n; k++) s += a[k] * b[k];
    return s;
}

static inline double integral_norm(int n, const double *N, double nbar, const double *z, double *Nz) {
    int i;
    for (i = 0; i < n; i++) Nz[i] = integral_dot(n, &N[n * i], z);
    return sqrt(integral_dot(n, z, Nz) / nbar);
}

static inline int integral_sample(ModelInstance *M, int n, const double *N, double nbar, int on, double h) {
    double lim = M->r[VR_integral_limit], tmax = M->r[VR_tau_max];
    double z[INTEGRAL_MAX_N], zd[INTEGRAL_MAX_N], Nz[INTEGRAL_MAX_N], nz;
    const double *z0 = &M->r[VR_z];
    int i;
    if (!on) return 0;
    if (tmax > 0.0)
        for (i = 0; i < n; i++) if (fabs(M->r[VR_tau + i]) >= tmax) return 0;   /* at the limit: frozen */
    for (i = 0; i < n; i++) zd[i] = M->r[VR_sigma + i];
    if (lim > 0.0 && integral_norm(n, N, nbar, z0, Nz) >= lim * (1.0 - 1e-12)) {   /* on the boundary (ON_BOUNDARY) */
        double out = integral_dot(n, Nz, zd);
        if (out > 0.0) { double s = out / integral_dot(n, Nz, z0); for (i = 0; i < n; i++) zd[i] = zd[i] - s * z0[i]; }
    }
    for (i = 0; i < n; i++) z[i] = z0[i] + h * zd[i];
    if (lim > 0.0) {
        nz = integral_norm(n, N, nbar, z, Nz);
        if (nz > lim) for (i = 0; i < n; i++) z[i] = z[i] * (lim / nz);
    }
    for (i = 0; i < n; i++) M->r[VR_z + i] = z[i];
    return 0;
}

#endif
