/* rotor_smc.h -- the geometric sliding-mode tracking law (Thm 3.3, eqs. w, s2, TckCtrl) of the planar rotor with one
 * reaction wheel, SO(2) x S^1, shared by RotorSMC (the law) and RotorISMC (the law plus an integral), with the log
 * kinematic controller xi_u = theta_e, V = 4 sin^2(theta_e/4), dV = sin(theta_e/2) (SO(3)'s about one axis):
 *
 *   I = J + Js, A = Js/I, A^dagger = I/Js, M = J Js/I;   p = I Omega + Js phi_dot
 *   R_e = R(theta_d)^T R(theta), theta_e = atan2(R_e[2,1], R_e[1,1]) in (-pi, pi] (+pi on the cut locus)
 *   xi = -A phi_dot + p/I,  xi_e = xi - omega_d                      (Ad = 1, ad = 0 on SO(2))
 *   w = -A^dagger (lambda theta_e - omega_d + p/I),  varsigma = phi_dot + w           (eqs. w, s2)
 *   w_dot = -A^dagger (lambda xi_e - omega_d_dot)                    (p_dot = 0, J_r^{-1} = 1)
 *   f_u = -w_dot - k_s varsigma + A dV / M,  tau = M f_u (clipped to +-tau_max if tau_max > 0)    (eq. TckCtrl)
 *   W = V_G + 1/2 M varsigma^2;  pose_error_fro = |I - R_e|_F
 *
 * The same operations in the same order as geosmc.control.SlidingModeTracking on geosmc.systems.rotor.PlanarRotor.
 * Include after model.h in a model whose variables.json has the rotor controller variables (inputs theta, Omega,
 * phi_dot, theta_d, omega_d, omega_d_dot; parameters J, Js, lambda, k_s, tau_max; outputs tau, theta_e, xi_e,
 * varsigma, V_G, W, pose_error_fro, xi_e_norm, varsigma_norm, tau_norm).  aux[0..4] hold the inertias.
 *
 *   rotor_smc_check_gains: J, Js, lambda, k_s > 0 and tau_max >= 0 (the model adds its own rules, then
 *     rotor_check_inertia on valid ones);
 *   rotor_smc_initialize: aux[] from J, Js;
 *   rotor_smc_law: the law at the current inputs up to the torque before its limit (RotorSmcLaw.tau);
 *   rotor_smc_outputs(M, L, tau): tau clipped to +-tau_max, refused (logged, -1) if not finite, and the outputs.
 */
#ifndef GEOSMC_ROTOR_SMC_H
#define GEOSMC_ROTOR_SMC_H
#include <math.h>
#include "model.h"
#include "rotor.h"
#include "rules.h"

#define AUX_I    0
#define AUX_IINV 1
#define AUX_A    2
#define AUX_AD   3
#define AUX_M    4

static inline int rotor_smc_check_gains(ModelInstance *M) {
    static const unsigned vr[] = {VR_J, VR_Js, VR_lambda, VR_k_s};
    int bad = check_positive_params(M, vr, sizeof vr / sizeof vr[0]);
    bad |= check_tau_max(M);
    return bad;
}

static inline void rotor_smc_initialize(ModelInstance *M) {
    RotorInertia r = rotor_inertia(M->r[VR_J], M->r[VR_Js]);
    M->aux[AUX_I] = r.I;
    M->aux[AUX_IINV] = r.Iinv;
    M->aux[AUX_A] = r.A;
    M->aux[AUX_AD] = r.Ad;
    M->aux[AUX_M] = r.M;
}

typedef struct {
    double e00, e01, e10, e11;   /* R_e = R_d^T R */
    double th, xie, vs;          /* theta_e, xi_e, varsigma */
    double tau;                  /* M f_u, before the limit */
} RotorSmcLaw;

static inline void rotor_smc_law(const ModelInstance *M, RotorSmcLaw *L) {
    double I = M->aux[AUX_I], Iinv = M->aux[AUX_IINV], A = M->aux[AUX_A], Ad = M->aux[AUX_AD];
    double Mm = M->aux[AUX_M], Js = M->r[VR_Js];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s];
    double Om = M->r[VR_Omega], pd = M->r[VR_phi_dot];
    double omd = M->r[VR_omega_d], omdd = M->r[VR_omega_d_dot];
    double c = cos(M->r[VR_theta]), s = sin(M->r[VR_theta]);
    double cd = cos(M->r[VR_theta_d]), sd = sin(M->r[VR_theta_d]);
    double th, p, xi, xie, mv, a, w, vs, wdot, dV, fu;

    /* R_e = R_d^T R, entries as the 2x2 product (sum over k in order) */
    L->e00 = cd * c + sd * s;
    L->e01 = cd * (-s) + sd * c;
    L->e10 = (-sd) * c + cd * s;
    L->e11 = (-sd) * (-s) + cd * c;
    th = so2_angle(L->e00, L->e10);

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
    L->th = th;
    L->xie = xie;
    L->vs = vs;
    L->tau = Mm * fu;
}

static inline int rotor_smc_outputs(ModelInstance *M, const RotorSmcLaw *L, double tau) {
    double Mm = M->aux[AUX_M], th = L->th, vs = L->vs, s4, VG, d00, d11;
    tau = clip_sym(tau, M->r[VR_tau_max]);
    if (!isfinite(tau)) { LOG_ERROR(M, "output tau would be non-finite"); return -1; }

    s4 = sin(0.25 * th);
    VG = 4.0 * s4 * s4;
    d00 = 1.0 - L->e00;
    d11 = 1.0 - L->e11;
    M->r[VR_tau] = tau;
    M->r[VR_theta_e] = th;
    M->r[VR_xi_e] = L->xie;
    M->r[VR_varsigma] = vs;
    M->r[VR_V_G] = VG;
    M->r[VR_W] = VG + 0.5 * (vs * Mm * vs);
    M->r[VR_pose_error_fro] = sqrt(d00 * d00 + L->e01 * L->e01 + L->e10 * L->e10 + d11 * d11);
    M->r[VR_xi_e_norm] = fabs(L->xie);
    M->r[VR_varsigma_norm] = fabs(vs);
    M->r[VR_tau_norm] = fabs(tau);
    return 0;
}

#endif
