/* SpacecraftISMC -- the integral geometric sliding-mode attitude law (issue 18, docs/integral_smc.md), the same
 * law as geosmc/control/integral_sliding_mode.py on the spacecraft with three reaction wheels: SpacecraftSMC's law
 * (eq. TckCtrl, common/spacecraft_smc.h) plus the integral z (rad, body frame) of the sliding residual in the Lie
 * algebra
 *
 *   sigma = Omega_e + lambda x   (= xi_e + lambda xi_u(R_e) = -A varsigma),   dz/dt = sigma,
 *   tau = tau_SMC + k_s k_i M A^{-1} z          (before the clip; A^{-1} v = Jphi^{-1} I v)
 *   W = V_G + 1/2 varsigma' M varsigma + 1/2 k_s k_i varsigma_z' M varsigma_z,   varsigma_z = -A^{-1} z
 *
 * with SpacecraftSMC's notation (I = J + Jphi, A = I^{-1} Jphi, M = Jphi - Jphi I^{-1} Jphi, x = log(R_d^T R)^vee,
 * Omega_e = Omega - R_e^T Omega_d).  z is a discrete state advanced in model_sample (doStep), after the evaluation
 * at t, from its outputs sigma and tau at t (common/integral_smc.h):
 *   z(t + h) = z(t) if some |tau_i| >= tau_max > 0 (conditional integration), else z(t) + h zdot with zdot = sigma,
 *   its outward part removed on the boundary of the ball |z|_N <= integral_limit (N = A^{-T} M A^{-1},
 *   |z|_N^2 = z' N z / (tr N / 3)), and the sum rescaled onto the ball when outside (0 = no bound).
 * k_i = 0 is SpacecraftSMC's law (no memory; the only value Model Exchange accepts: it has no communication step).
 * R and R_d must be rotations (max|X^T X - I| <= 1e-6, det X > 0), else the evaluation fails naming the input.
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_smc.h"
#include "integral_smc.h"

#define AUX_N    27   /* N = A^{-T} M A^{-1} (9) */
#define AUX_NBAR 36   /* tr N / 3 */
#define AUX_ON   37   /* 1 when the integral is on (k_i > 0) */

int model_check_parameters(ModelInstance *M) {
    int bad = spacecraft_smc_check_parameters(M);
    bad |= integral_check_parameters(M);
    return bad;
}

void model_initialize(ModelInstance *M) {
    const double *I = &M->aux[AUX_I], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    double Ad[9], T[9];
    int i, j;
    spacecraft_smc_initialize(M);
    /* A^{-1} = Jphi^{-1} I (row i of I over Js_i), N = A^{-T} M A^{-1} */
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) Ad[3*i+j] = I[3*i+j] / Js[i];
    m3_mul(Mm, Ad, T);
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
        double s = 0.0; int k;
        for (k = 0; k < 3; k++) s += Ad[3*k+i] * T[3*k+j];
        M->aux[AUX_N + 3*i+j] = s;
    }
    for (i = 0; i < 3; i++) for (j = i + 1; j < 3; j++) {
        double s = 0.5 * (M->aux[AUX_N + 3*i+j] + M->aux[AUX_N + 3*j+i]);
        M->aux[AUX_N + 3*i+j] = s; M->aux[AUX_N + 3*j+i] = s;
    }
    M->aux[AUX_NBAR] = (M->aux[AUX_N] + M->aux[AUX_N + 4] + M->aux[AUX_N + 8]) / 3.0;
    M->aux[AUX_ON] = M->r[VR_k_i] > 0.0 ? 1.0 : 0.0;
}

/* z(t + h): IntegralSlidingModeTracking.integral_rate and update_controller_state */
int model_sample(ModelInstance *M, double h) {
    return integral_sample(M, 3, &M->aux[AUX_N], M->aux[AUX_NBAR], M->aux[AUX_ON] != 0.0, h);
}

int model_evaluate(ModelInstance *M) {
    const double *I = &M->aux[AUX_I], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    double kI = M->r[VR_k_s] * M->r[VR_k_i], lam = M->r[VR_lambda], zt[3], a[3], vz[3], Mvz[3];
    SpacecraftSmcLaw L;
    int i;

    if (spacecraft_smc_law(M, &L)) return -1;
    /* the integral: varsigma_z = -A^{-1} z, tau += k_s k_i M A^{-1} z = -k_s k_i M varsigma_z */
    for (i = 0; i < 3; i++) zt[i] = M->aux[AUX_ON] != 0.0 ? M->r[VR_z + i] : 0.0;
    m3_mul_v(I, zt, a);
    for (i = 0; i < 3; i++) vz[i] = -(a[i] / Js[i]);
    m3_mul_v(Mm, vz, Mvz);
    if (M->aux[AUX_ON] != 0.0) for (i = 0; i < 3; i++) L.tau[i] = L.tau[i] - kI * Mvz[i];
    if (spacecraft_smc_outputs(M, &L)) return -1;
    if (M->aux[AUX_ON] != 0.0) M->r[VR_W] += 0.5 * kI * v3_dot(vz, Mvz);
    for (i = 0; i < 3; i++) M->r[VR_sigma + i] = L.Oe[i] + lam * L.x[i];
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
