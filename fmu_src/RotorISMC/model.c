/* RotorISMC -- the integral geometric sliding-mode law (issue 18, docs/integral_smc.md) for the planar rotor with one
 * reaction wheel, SO(2) x S^1: RotorSMC's law plus the integral z (rad) of the sliding residual in the Lie algebra,
 * the same operations in the same order as geosmc.control.IntegralSlidingModeTracking on PlanarRotor:
 *
 *   sigma = xi_e + lambda theta_e (= -A varsigma),  dz/dt = sigma
 *   tau = tau_SMC + k_s k_i M A^dagger z   (before the clip),   varsigma_z = -A^dagger z
 *   W = V_G + 1/2 M varsigma^2 + 1/2 k_s k_i M varsigma_z^2
 * z is a discrete state advanced in model_sample (doStep) after the evaluation at t, from its outputs sigma, tau:
 * unchanged when |tau| >= tau_max > 0, else z + h zdot (zdot = sigma with the outward part removed on the boundary
 * of |z|_N <= integral_limit, N = A^dagger M A^dagger, |z|_N = sqrt(z N z / N) = |z|), rescaled onto the ball.
 * k_i = 0 is RotorSMC's law (the only value Model Exchange accepts: it has no communication step).
 */
#include <math.h>
#include "model.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define AUX_I    0
#define AUX_IINV 1
#define AUX_A    2
#define AUX_AD   3
#define AUX_M    4
#define AUX_N    5   /* N = A^dagger M A^dagger */
#define AUX_ON   6   /* 1 when the integral is on (k_i > 0) */

int model_check_parameters(ModelInstance *M) {
    static const unsigned vr[] = {VR_J, VR_Js, VR_lambda, VR_k_s};
    unsigned k;
    int bad = 0;
    for (k = 0; k < sizeof vr / sizeof vr[0]; k++)
        if (!(M->r[vr[k]] > 0.0)) {
            LOG_ERROR(M, "parameter %s must be > 0 (got %g)", REAL_NAME[vr[k]], M->r[vr[k]]);
            bad = 1;
        }
    if (!(M->r[VR_tau_max] >= 0.0)) {
        LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off, got %g)", M->r[VR_tau_max]);
        bad = 1;
    }
    if (!(M->r[VR_k_i] >= 0.0)) { LOG_ERROR(M, "parameter k_i must be >= 0 (0 = no integral; got %g)", M->r[VR_k_i]); bad = 1; }
    if (!(M->r[VR_integral_limit] >= 0.0)) {
        LOG_ERROR(M, "parameter integral_limit must be >= 0 (0 = no bound; got %g)", M->r[VR_integral_limit]); bad = 1;
    }
    if (M->r[VR_k_i] > 0.0 && M->kind != MK_CO_SIMULATION) {
        LOG_ERROR(M, "parameter k_i must be 0 in Model Exchange: the integral z is a sampled-data state advanced "
                  "in doStep (use Co-Simulation)");
        bad = 1;
    }
    if (!bad) {
        double I = M->r[VR_J] + M->r[VR_Js], Mm = M->r[VR_J] * M->r[VR_Js] / I;
        if (!(Mm > 0.0) || !isfinite(1.0 / Mm) || !isfinite(I / M->r[VR_Js])) {
            LOG_ERROR(M, "parameters J, Js give a reduced inertia M = J Js/(J + Js) = %g that is not positive "
                      "with a finite inverse", Mm);
            bad = 1;
        }
    }
    return bad;
}

void model_initialize(ModelInstance *M) {
    double J = M->r[VR_J], Js = M->r[VR_Js], I = J + Js;
    M->aux[AUX_I] = I;
    M->aux[AUX_IINV] = 1.0 / I;
    M->aux[AUX_A] = Js / I;
    M->aux[AUX_AD] = I / Js;
    M->aux[AUX_M] = J * Js / I;
    M->aux[AUX_N] = (M->aux[AUX_AD] * M->aux[AUX_M]) * M->aux[AUX_AD];
    M->aux[AUX_ON] = M->r[VR_k_i] > 0.0 ? 1.0 : 0.0;
}

/* z(t + h): IntegralSlidingModeTracking.integral_rate and update_controller_state */
int model_sample(ModelInstance *M, double h) {
    double lim = M->r[VR_integral_limit], tmax = M->r[VR_tau_max], N = M->aux[AUX_N], z0 = M->r[VR_z];
    double zd = M->r[VR_sigma], z;
    if (M->aux[AUX_ON] == 0.0 || (tmax > 0.0 && fabs(M->r[VR_tau]) >= tmax)) return 0;
    if (lim > 0.0 && sqrt(z0 * (N * z0) / N) >= lim * (1.0 - 1e-12)) {   /* on the boundary (ON_BOUNDARY) */
        double out = (N * z0) * zd;
        if (out > 0.0) zd = zd - (out / ((N * z0) * z0)) * z0;
    }
    z = z0 + h * zd;
    if (lim > 0.0) { double n = sqrt(z * (N * z) / N); if (n > lim) z = z * (lim / n); }
    M->r[VR_z] = z;
    return 0;
}

int model_evaluate(ModelInstance *M) {
    double I = M->aux[AUX_I], Iinv = M->aux[AUX_IINV], A = M->aux[AUX_A], Ad = M->aux[AUX_AD];
    double Mm = M->aux[AUX_M], Js = M->r[VR_Js];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s], tmax = M->r[VR_tau_max];
    double Om = M->r[VR_Omega], pd = M->r[VR_phi_dot];
    double omd = M->r[VR_omega_d], omdd = M->r[VR_omega_d_dot];
    double c = cos(M->r[VR_theta]), s = sin(M->r[VR_theta]);
    double cd = cos(M->r[VR_theta_d]), sd = sin(M->r[VR_theta_d]);
    double e00, e01, e10, e11, th, p, xi, xie, mv, a, w, vs, wdot, dV, fu, tau, VG, d00, d11, s4;
    double on = M->aux[AUX_ON], kI = M->r[VR_k_s] * M->r[VR_k_i], zt = on != 0.0 ? M->r[VR_z] : 0.0, vz;

    /* R_e = R_d^T R, entries as the 2x2 product (sum over k in order) */
    e00 = cd * c + sd * s;
    e01 = cd * (-s) + sd * c;
    e10 = (-sd) * c + cd * s;
    e11 = (-sd) * (-s) + cd * c;
    th = (e10 == 0.0 && e00 < 0.0) ? M_PI : atan2(e10, e00);

    p = I * Om + Js * pd;
    xi = -A * pd + Iinv * p;
    xie = xi - omd;
    mv = Iinv * p;
    a = lam * th - omd + mv;
    w = -Ad * a;
    vs = pd + w;
    wdot = -Ad * (lam * xie - omdd);
    dV = sin(0.5 * th);
    fu = -wdot - ks * vs + (A * dV) / Mm;
    tau = Mm * fu;
    vz = -(Ad * zt);
    if (on != 0.0) tau = tau + kI * ((Mm * Ad) * zt);
    if (tmax > 0.0) { if (tau > tmax) tau = tmax; if (tau < -tmax) tau = -tmax; }
    if (!isfinite(tau)) { LOG_ERROR(M, "output tau would be non-finite"); return -1; }

    s4 = sin(0.25 * th);
    VG = 4.0 * s4 * s4;
    d00 = 1.0 - e00;
    d11 = 1.0 - e11;
    M->r[VR_tau] = tau;
    M->r[VR_theta_e] = th;
    M->r[VR_xi_e] = xie;
    M->r[VR_varsigma] = vs;
    M->r[VR_V_G] = VG;
    M->r[VR_W] = VG + 0.5 * (vs * Mm * vs);
    if (on != 0.0) M->r[VR_W] += 0.5 * kI * (vz * Mm * vz);
    M->r[VR_sigma] = xie + lam * th;
    M->r[VR_pose_error_fro] = sqrt(d00 * d00 + e01 * e01 + e10 * e10 + d11 * d11);
    M->r[VR_xi_e_norm] = fabs(xie);
    M->r[VR_varsigma_norm] = fabs(vs);
    M->r[VR_tau_norm] = fabs(tau);
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
