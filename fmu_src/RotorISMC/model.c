/* RotorISMC -- the integral geometric sliding-mode law (issue 18, docs/integral_smc.md) for the planar rotor with one
 * reaction wheel, SO(2) x S^1: RotorSMC's law with the integral zeta (rad) of the kinematic controller's
 * differential inside the sliding variable, lambda theta_e -> lambda (theta_e + zeta); the same operations in the
 * same order as geosmc.control.IntegralSlidingModeTracking on geosmc.systems.rotor.PlanarRotor:
 *
 *   dV = sin(theta_e/2),  zeta_dot = k_i (2 dV)  (= k_i H^{-1} dV, H = Hess V(e) = 1/2), projected when
 *        |zeta| >= integral_limit > 0 and zeta zeta_dot > 0 (the outward part removed)
 *   w = -A^dagger (lambda (theta_e + zeta) - omega_d + p/I),  varsigma = phi_dot + w
 *   w_dot = -A^dagger (lambda (xi_e + zeta_dot) - omega_d_dot)
 *   f_u = -w_dot - k_s varsigma + A dV / M,  tau = M f_u (clipped to +-tau_max if tau_max > 0)
 *   W = V_G + (lambda/(2 k_i)) zeta H zeta + 1/2 M varsigma^2
 * zeta is a discrete state advanced in model_sample (doStep) after the evaluation at t (from its outputs dV, tau):
 * unchanged when the command reached the limit (|tau| >= tau_max > 0), else zeta + h zeta_dot, rescaled onto
 * |zeta| <= integral_limit (0 = no bound).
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
#define AUX_ON   5   /* 1 when the integral is on (k_i > 0) */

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
        LOG_ERROR(M, "parameter k_i must be 0 in Model Exchange: the integral zeta is a sampled-data state advanced "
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
    M->aux[AUX_ON] = M->r[VR_k_i] > 0.0 ? 1.0 : 0.0;
}

/* zeta_dot = k_i (2 dV), the outward part removed on the ball's boundary (IntegralSlidingModeTracking.integral_rate) */
static double integral_rate(const ModelInstance *M, double zt, double dV) {
    double lim = M->r[VR_integral_limit], zd = M->r[VR_k_i] * (2.0 * dV);
    if (lim > 0.0 && sqrt(zt * zt) >= lim) {
        double out = zt * zd;
        if (out > 0.0) zd = zd - (out / (zt * zt)) * zt;
    }
    return zd;
}

/* zeta(t + h): IntegralSlidingModeTracking.update_controller_state */
int model_sample(ModelInstance *M, double h) {
    double lim = M->r[VR_integral_limit], tmax = M->r[VR_tau_max], z;
    if (M->aux[AUX_ON] == 0.0 || (tmax > 0.0 && fabs(M->r[VR_tau]) >= tmax)) return 0;
    z = M->r[VR_zeta] + h * integral_rate(M, M->r[VR_zeta], M->r[VR_dV]);
    if (lim > 0.0) { double n = sqrt(z * z); if (n > lim) z = z * (lim / n); }
    M->r[VR_zeta] = z;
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
    double on = M->aux[AUX_ON], ki = M->r[VR_k_i];
    double zt = on != 0.0 ? M->r[VR_zeta] : 0.0, zd = 0.0;

    /* R_e = R_d^T R, entries as the 2x2 product (sum over k in order) */
    e00 = cd * c + sd * s;
    e01 = cd * (-s) + sd * c;
    e10 = (-sd) * c + cd * s;
    e11 = (-sd) * (-s) + cd * c;
    th = (e10 == 0.0 && e00 < 0.0) ? M_PI : atan2(e10, e00);

    dV = sin(0.5 * th);
    if (on != 0.0) zd = integral_rate(M, zt, dV);
    p = I * Om + Js * pd;
    xi = -A * pd + Iinv * p;
    xie = xi - omd;
    mv = Iinv * p;
    a = lam * (th + zt) - omd + mv;
    w = -Ad * a;
    vs = pd + w;
    wdot = -Ad * (lam * (xie + zd) - omdd);
    fu = -wdot - ks * vs + (A * dV) / Mm;
    tau = Mm * fu;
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
    if (on != 0.0) M->r[VR_W] += 0.5 * lam / ki * (zt * (0.5 * zt));
    M->r[VR_dV] = dV;
    M->r[VR_pose_error_fro] = sqrt(d00 * d00 + e01 * e01 + e10 * e10 + d11 * d11);
    M->r[VR_xi_e_norm] = fabs(xie);
    M->r[VR_varsigma_norm] = fabs(vs);
    M->r[VR_tau_norm] = fabs(tau);
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
