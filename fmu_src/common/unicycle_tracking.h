/* unicycle_tracking.h -- what the two unicycle baseline controller FMUs (UnicycleKanayama, UnicycleSamson) share:
 * the wheel mass matrix, the parameter rule, the error posture of the tracking laws, the pose diagnostics of
 * g_e = g_d^{-1} g and the torque-level backstepping inner loop (geosmc/baselines/_common.py).  Include after
 * model.h in a model whose variables.json has the unicycle controller variables (x, y, theta, sigma_dot, the
 * reference inputs, rho, d, k_s, c_V, tau_max, tau, V_G, W, varsigma_norm, xi_e_norm, pose_error_fro).
 */
#ifndef GEOSMC_UNICYCLE_TRACKING_H
#define GEOSMC_UNICYCLE_TRACKING_H

#include <math.h>
#include "model.h"
#include "se2.h"
#include "rules.h"
#include "unicycle_wheels.h"

/* the wheel mass matrix Mbar (aux[AUX_MBAR..+3]), set at initialization */
static inline void unicycle_tracking_initialize(ModelInstance *M) { unicycle_mbar_initialize(M); }

static inline int check_positive(ModelInstance *M, const unsigned *vr, unsigned n) {
    int bad = check_positive_params(M, vr, n);
    if (!(M->r[VR_c_V] >= 0.0)) { LOG_ERROR(M, "parameter c_V must be >= 0 (got %g)", M->r[VR_c_V]); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    return bad;
}

/* Shared by the two unicycle baselines: error posture e = pose of g^{-1} g_d, its rate, body velocity xi,
 * and the diagnostics of g_e = g_d^{-1} g (pose_error_fro, xi_e_norm). */
static inline void error_posture(ModelInstance *M, double e[3], double edot[3], double xi[3], double xid[3]) {
    double rho = M->r[VR_rho], d = M->r[VR_d];
    double th = M->r[VR_theta], c = cos(th), s = sin(th);
    double dx = M->r[VR_x_d] - M->r[VR_x], dy = M->r[VR_y_d] - M->r[VR_y];
    double sd1 = M->r[VR_sigma_dot_1], sd2 = M->r[VR_sigma_dot_2];
    e[0] = c * dx + s * dy;
    e[1] = -s * dx + c * dy;
    e[2] = se2_wrap(M->r[VR_theta_d] - th);
    xi[0] = 0.5 * rho * (sd1 + sd2); xi[1] = 0.0; xi[2] = 0.5 * rho / d * (sd1 - sd2);
    xid[0] = M->r[VR_nu_d]; xid[1] = 0.0; xid[2] = M->r[VR_omega_d];
    edot[0] = xi[2] * e[1] - xi[0] + xid[0] * cos(e[2]);
    edot[1] = -xi[2] * e[0] + xid[0] * sin(e[2]);
    edot[2] = xid[2] - xi[2];
}

static inline void pose_diagnostics(ModelInstance *M, const double xi[3], const double xid[3]) {
    double thd = M->r[VR_theta_d], cd = cos(thd), sdn = sin(thd);
    double dx = M->r[VR_x] - M->r[VR_x_d], dy = M->r[VR_y] - M->r[VR_y_d];
    double pe[2], the, ce, se, pinv[2], Adxd[3], xie[3];
    int i;
    pe[0] = cd * dx + sdn * dy;               /* g_e = g_d^{-1} g */
    pe[1] = -sdn * dx + cd * dy;
    the = se2_wrap(M->r[VR_theta] - thd);
    ce = cos(the); se = sin(the);
    pinv[0] = -(ce * pe[0] + se * pe[1]);     /* g_e^{-1} = (-R(theta_e)^T p_e, -theta_e) */
    pinv[1] = -(-se * pe[0] + ce * pe[1]);
    se2_Ad(pinv, -the, xid, Adxd);
    for (i = 0; i < 3; i++) xie[i] = xi[i] - Adxd[i];
    M->r[VR_xi_e_norm] = sqrt(xie[0] * xie[0] + xie[1] * xie[1] + xie[2] * xie[2]);
    M->r[VR_pose_error_fro] = sqrt(2.0 * (1.0 - ce) * (1.0 - ce) + 2.0 * se * se + pe[0] * pe[0] + pe[1] * pe[1]);
}

/* Inner loop: sigma_dot_c = -Adag xi_c, e = sigma_dot - sigma_dot_c,
 * tau = Mbar (sigma_ddot_c - k_s e) + w_V A^T b;  writes tau, varsigma_norm, W (= w_V V + 1/2 e' Mbar e). */
static inline int inner_loop(ModelInstance *M, const double xc[3], const double xcd[3], const double b[3], double w_V,
                      double V) {
    const double *Mb = &M->aux[AUX_MBAR];
    double rho = M->r[VR_rho], d = M->r[VR_d], ks = M->r[VR_k_s], tmax = M->r[VR_tau_max];
    double sdc[2], sddc[2], e[2], a[2], tau[2], Me[2];
    int i;
    sdc[0] = (xc[0] + d * xc[2]) / rho;   sdc[1] = (xc[0] - d * xc[2]) / rho;
    sddc[0] = (xcd[0] + d * xcd[2]) / rho; sddc[1] = (xcd[0] - d * xcd[2]) / rho;
    e[0] = M->r[VR_sigma_dot_1] - sdc[0];
    e[1] = M->r[VR_sigma_dot_2] - sdc[1];
    a[0] = sddc[0] - ks * e[0];
    a[1] = sddc[1] - ks * e[1];
    tau[0] = Mb[0] * a[0] + Mb[1] * a[1] + w_V * (-0.5 * rho * b[0] - 0.5 * rho / d * b[2]);
    tau[1] = Mb[2] * a[0] + Mb[3] * a[1] + w_V * (-0.5 * rho * b[0] + 0.5 * rho / d * b[2]);
    for (i = 0; i < 2; i++) {
        tau[i] = clip_sym(tau[i], tmax);
        if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    }
    Me[0] = Mb[0] * e[0] + Mb[1] * e[1];
    Me[1] = Mb[2] * e[0] + Mb[3] * e[1];
    M->r[VR_tau_1] = tau[0];
    M->r[VR_tau_2] = tau[1];
    M->r[VR_varsigma_norm] = sqrt(e[0] * e[0] + e[1] * e[1]);
    M->r[VR_V_G] = V;
    M->r[VR_W] = w_V * V + 0.5 * (e[0] * Me[0] + e[1] * Me[1]);
    return 0;
}

#endif
