/* RotorISMC -- the integral geometric sliding-mode law (issue 18, docs/integral_smc.md) for the planar rotor with one
 * reaction wheel, SO(2) x S^1: RotorSMC's law (common/rotor_smc.h) plus the integral z (rad) of the sliding residual
 * in the Lie algebra, the same operations in the same order as geosmc.control.IntegralSlidingModeTracking on
 * PlanarRotor:
 *
 *   sigma = xi_e + lambda theta_e (= -A varsigma),  dz/dt = sigma
 *   tau = tau_SMC + k_s k_i M A^dagger z   (before the clip),   varsigma_z = -A^dagger z
 *   W = V_G + 1/2 M varsigma^2 + 1/2 k_s k_i M varsigma_z^2
 * z is a discrete state advanced in model_sample (doStep) after the evaluation at t, from its outputs sigma, tau
 * (common/integral_smc.h): unchanged when |tau| >= tau_max > 0, else z + h zdot (zdot = sigma with the outward part
 * removed on the boundary of |z|_N <= integral_limit, N = A^dagger M A^dagger, |z|_N = sqrt(z N z / N) = |z|),
 * rescaled onto the ball.
 * k_i = 0 is RotorSMC's law (the only value Model Exchange accepts: it has no communication step).
 */
#include "model.h"
#include "rotor.h"
#include "rotor_smc.h"
#include "integral_smc.h"

#define AUX_N    5   /* N = A^dagger M A^dagger */
#define AUX_ON   6   /* 1 when the integral is on (k_i > 0) */

int model_check_parameters(ModelInstance *M) {
    int bad = rotor_smc_check_gains(M);
    bad |= integral_check_parameters(M);
    if (!bad) bad = rotor_check_inertia(M, M->r[VR_J], M->r[VR_Js], 1);
    return bad;
}

void model_initialize(ModelInstance *M) {
    rotor_smc_initialize(M);
    M->aux[AUX_N] = (M->aux[AUX_AD] * M->aux[AUX_M]) * M->aux[AUX_AD];
    M->aux[AUX_ON] = M->r[VR_k_i] > 0.0 ? 1.0 : 0.0;
}

/* z(t + h): IntegralSlidingModeTracking.integral_rate and update_controller_state (nbar = N: |z|_N = |z|) */
int model_sample(ModelInstance *M, double h) {
    return integral_sample(M, 1, &M->aux[AUX_N], M->aux[AUX_N], M->aux[AUX_ON] != 0.0, h);
}

int model_evaluate(ModelInstance *M) {
    double Ad = M->aux[AUX_AD], Mm = M->aux[AUX_M];
    double on = M->aux[AUX_ON], kI = M->r[VR_k_s] * M->r[VR_k_i], zt = on != 0.0 ? M->r[VR_z] : 0.0, vz, tau;
    RotorSmcLaw L;

    rotor_smc_law(M, &L);
    tau = L.tau;
    vz = -(Ad * zt);
    if (on != 0.0) tau = tau + kI * ((Mm * Ad) * zt);
    if (rotor_smc_outputs(M, &L, tau)) return -1;
    if (on != 0.0) M->r[VR_W] += 0.5 * kI * (vz * Mm * vz);
    M->r[VR_sigma] = L.xie + M->r[VR_lambda] * L.th;
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
