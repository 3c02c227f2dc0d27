/* UnicycleSMC -- geometric sliding-mode tracking on SE(2) (eqs. wRM, CtrlRM).
 *
 * Two kinematic controllers (xi_u, V) in the same Thm 4.2 law, chosen by the Integer parameter kinematic:
 *   1 (default): the paper's (geosmc.kinematic.SE2LogController; parameters k_b, k_1, k_2),
 *   2 (smooth_smc): the smooth one (geosmc.kinematic.SE2SmoothController; parameters smooth_k_1, smooth_k_2,
 *     k_12, c_nu, c_omega -- the Python class's k_1, k_2, k_12, c_nu, c_omega).
 *
 * Shared:
 *   p_e = R(theta_d)^T (p - p_d), theta_e = wrap(theta - theta_d) in (-pi, pi], each 0 when within round-off of
 *   the identity (se2.h, se2_snap_error; the same convention as geosmc.lie.SE2Group.error)
 *   xi = (nu, 0, omega) = -A sigma_dot, xi_d = (nu_d, 0, omega_d)
 *   xi_e = xi - Ad_{g_e^{-1}} xi_d,  g_e^{-1} = (-R(theta_e)^T p_e, -theta_e)
 *   xi_d_dot = (nu_d_dot, 0, omega_d_dot)
 *   Adag = [[-1/rho, 0, -d/rho], [-1/rho, 0, d/rho]]
 *   wbar = -Adag (lambda xi_u - xi_d), varsigma = sigma_dot + wbar, w_dot = -Adag (lambda xi_u_dot - xi_d_dot)
 *   tau = -Mbar (w_dot + k_s varsigma) + A^T dV
 *   W = V_G + 1/2 varsigma' Mbar varsigma, xi_e_norm = |xi_e|, pose_error_fro = |I_3 - G_e|_F.
 *
 * kinematic = 1 (the paper):
 *   v_z = E^{-1}(theta_e) p_e, z = (v_z, theta_e)
 *   beta = -atan(z_y/z_x); beta = 0 if v_z = 0; beta = -(pi/2) sign(z_y) if z_x = 0 != z_y
 *   xi_u = (z_x, 0, theta_e + k_b beta)
 *   z_dot = H(z) xi_e,  beta_dot = (z_y zx_dot - z_x zy_dot)/|v_z|^2 (0 if v_z = 0)
 *   xi_u_dot = (zx_dot, 0, ztheta_dot + k_b beta_dot)
 *   dV = k_1 H^T z + k_2 (beta/|v_z|^2) Hbar^T (z_y, -z_x)   (second term 0 if v_z = 0)
 *   V_G = k_1/2 |z|^2 + k_2/2 beta^2
 *
 * kinematic = 2 (smooth_smc; geosmc/kinematic/se2_smooth.py), (x, y) = p_e, c = cos theta_e, s = sin theta_e,
 * q = R(theta_e)^T p_e = (c x + s y, -s x + c y), xi_e = (v_x, v_y, w), K1 = smooth_k_1, K2 = smooth_k_2:
 *   V_G = K1/2 (x^2 + y^2) + K2 (1 - c) + k_12 y s      (1 - c = s^2/(1 + c) for c > 0: no cancellation)
 *   dV = (K1 q_x + k_12 s^2, K1 q_y + k_12 c s, K2 s + k_12 y c)
 *   xi_u = (c_nu dV_x, 0, c_omega dV_theta)
 *   qx_dot = w q_y + v_x, y_dot = s v_x + c v_y
 *   xi_u_dot = (c_nu (K1 qx_dot + 2 k_12 s c w), 0, c_omega (K2 c w + k_12 (c y_dot - s y w)))
 *   rule: k_12^2 < K1 K2 (V positive definite), checked at initialization.
 */
#include <math.h>
#include "model.h"
#include "se2.h"
#include "rules.h"
#include "unicycle_wheels.h"

enum { KIN_PAPER = 1, KIN_SMOOTH = 2 };

int model_check_parameters(ModelInstance *M) {
    static const unsigned pos[] = {VR_mu, VR_J_R, VR_J_sigma, VR_rho, VR_d, VR_lambda, VR_k_s, VR_k_1, VR_k_2,
                                   VR_smooth_k_1, VR_smooth_k_2, VR_k_12, VR_c_nu, VR_c_omega};
    int bad = check_positive_params(M, pos, sizeof pos / sizeof pos[0]), kin = M->i[VRI_kinematic];
    if (kin != KIN_PAPER && kin != KIN_SMOOTH) {
        LOG_ERROR(M, "parameter kinematic must be 1 (the paper's SE(2) controller) or 2 (smooth_smc), got %d", kin);
        bad = 1;
    }
    if (kin == KIN_PAPER && !(M->r[VR_k_b] > 2.0)) {
        LOG_ERROR(M, "parameter k_b must be > 2 (got %g)", M->r[VR_k_b]);
        bad = 1;
    }
    if (kin == KIN_SMOOTH && !bad) {   /* all three are positive and finite here */
        double k12 = M->r[VR_k_12], prod = M->r[VR_smooth_k_1] * M->r[VR_smooth_k_2];
        if (!(k12 * k12 < prod)) {
            LOG_ERROR(M, "parameter k_12 must satisfy k_12^2 < smooth_k_1 smooth_k_2 (V positive definite), got "
                      "k_12^2 = %g, smooth_k_1 smooth_k_2 = %g", k12 * k12, prod);
            bad = 1;
        }
    }
    return bad;
}

void model_initialize(ModelInstance *M) { unicycle_mbar_initialize(M); }

static double beta_of(double zx, double zy) {
    if (zx == 0.0 && zy == 0.0) return 0.0;
    if (zx == 0.0) return zy > 0.0 ? -0.5 * M_PI : 0.5 * M_PI;
    return -atan(zy / zx);
}

/* The paper's kinematic controller at g_e = (p_e, theta_e) along xi_e: xi_u, its rate, dV, V_G. */
static void paper_kinematics(const ModelInstance *M, const double pe[2], double the, const double xie[3],
                             double xiu[3], double xiud[3], double dV[3], double *VG) {
    double kb = M->r[VR_k_b], k1 = M->r[VR_k_1], k2 = M->r[VR_k_2];
    double Ei[4], z[3], nv2, beta, H[9], zd[3], betad;
    int i;
    se2_Einv(the, Ei);
    z[0] = Ei[0] * pe[0] + Ei[1] * pe[1];
    z[1] = Ei[2] * pe[0] + Ei[3] * pe[1];
    z[2] = the;
    nv2 = z[0] * z[0] + z[1] * z[1];
    beta = beta_of(z[0], z[1]);
    xiu[0] = z[0]; xiu[1] = 0.0; xiu[2] = the + kb * beta;
    se2_H(z, H);
    for (i = 0; i < 3; i++) zd[i] = H[3*i] * xie[0] + H[3*i+1] * xie[1] + H[3*i+2] * xie[2];
    betad = nv2 > 0.0 ? (z[1] * zd[0] - z[0] * zd[1]) / nv2 : 0.0;
    xiud[0] = zd[0]; xiud[1] = 0.0; xiud[2] = zd[2] + kb * betad;
    /* dV = k1 H^T z + k2 beta/|v|^2 Hbar^T (z_y, -z_x) */
    for (i = 0; i < 3; i++) {
        dV[i] = k1 * (H[i] * z[0] + H[3 + i] * z[1] + H[6 + i] * z[2]);
        if (nv2 > 0.0) dV[i] += k2 * beta / nv2 * (H[i] * z[1] - H[3 + i] * z[0]);
    }
    *VG = 0.5 * k1 * (nv2 + the * the) + 0.5 * k2 * beta * beta;
}

/* The smooth kinematic controller (smooth_smc) at g_e with pose (x, y) = p_e, (c, s) = (cos, sin) theta_e. */
static void smooth_kinematics(const ModelInstance *M, const double pe[2], double c, double s, const double xie[3],
                              double xiu[3], double xiud[3], double dV[3], double *VG) {
    double K1 = M->r[VR_smooth_k_1], K2 = M->r[VR_smooth_k_2], k12 = M->r[VR_k_12];
    double cnu = M->r[VR_c_nu], com = M->r[VR_c_omega];
    double x = pe[0], y = pe[1], qx = c * x + s * y, qy = -s * x + c * y;
    double vx = xie[0], vy = xie[1], w = xie[2], qx_dot = w * qy + vx, y_dot = s * vx + c * vy;
    double one_minus_c = c > 0.0 ? s * s / (1.0 + c) : 1.0 - c;
    dV[0] = K1 * qx + k12 * s * s;
    dV[1] = K1 * qy + k12 * c * s;
    dV[2] = K2 * s + k12 * y * c;
    xiu[0] = cnu * dV[0]; xiu[1] = 0.0; xiu[2] = com * dV[2];
    xiud[0] = cnu * (K1 * qx_dot + 2.0 * k12 * s * c * w);
    xiud[1] = 0.0;
    xiud[2] = com * (K2 * c * w + k12 * (c * y_dot - s * y * w));
    *VG = 0.5 * K1 * (x * x + y * y) + K2 * one_minus_c + k12 * y * s;
}

int model_evaluate(ModelInstance *M) {
    const double *Mb = &M->aux[AUX_MBAR];
    double rho = M->r[VR_rho], d = M->r[VR_d];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s];
    double sd1 = M->r[VR_sigma_dot_1], sd2 = M->r[VR_sigma_dot_2];
    double thd = M->r[VR_theta_d], cd = cos(thd), sdn = sin(thd);
    double dx = M->r[VR_x] - M->r[VR_x_d], dy = M->r[VR_y] - M->r[VR_y_d];
    double pe[2], the, xi[3], xid[3], pinv[2], Adxd[3], xie[3];
    double xiu[3], xiud[3], xidd[3], u[3], wbar[2], vs[2], wdot[2], dV[3], tau[2], a[2], Mv[2], VG;
    double ce, se;
    int i;

    pe[0] = cd * dx + sdn * dy;
    pe[1] = -sdn * dx + cd * dy;
    the = se2_wrap(M->r[VR_theta] - thd);
    {   /* an error within round-off of the identity is the identity (se2.h, se2_snap_error) */
        const double p[2] = {M->r[VR_x], M->r[VR_y]}, pd[2] = {M->r[VR_x_d], M->r[VR_y_d]}, dp[2] = {dx, dy};
        se2_snap_error(p, pd, dp, pe, &the);
    }
    xi[0] = 0.5 * rho * (sd1 + sd2); xi[1] = 0.0; xi[2] = 0.5 * rho / d * (sd1 - sd2);
    xid[0] = M->r[VR_nu_d]; xid[1] = 0.0; xid[2] = M->r[VR_omega_d];
    ce = cos(the); se = sin(the);
    pinv[0] = -(ce * pe[0] + se * pe[1]);     /* -R(theta_e)^T p_e */
    pinv[1] = -(-se * pe[0] + ce * pe[1]);
    se2_Ad(pinv, -the, xid, Adxd);
    for (i = 0; i < 3; i++) xie[i] = xi[i] - Adxd[i];
    if (M->i[VRI_kinematic] == KIN_SMOOTH) smooth_kinematics(M, pe, ce, se, xie, xiu, xiud, dV, &VG);
    else paper_kinematics(M, pe, the, xie, xiu, xiud, dV, &VG);
    xidd[0] = M->r[VR_nu_d_dot]; xidd[1] = 0.0; xidd[2] = M->r[VR_omega_d_dot];
    /* -Adag v = ((v0 + d v2)/rho, (v0 - d v2)/rho) */
    for (i = 0; i < 3; i++) u[i] = lam * xiu[i] - xid[i];
    wbar[0] = (u[0] + d * u[2]) / rho;
    wbar[1] = (u[0] - d * u[2]) / rho;
    vs[0] = sd1 + wbar[0];
    vs[1] = sd2 + wbar[1];
    for (i = 0; i < 3; i++) u[i] = lam * xiud[i] - xidd[i];
    wdot[0] = (u[0] + d * u[2]) / rho;
    wdot[1] = (u[0] - d * u[2]) / rho;
    /* tau = -Mbar (w_dot + k_s vs) + A^T dV */
    a[0] = wdot[0] + ks * vs[0];
    a[1] = wdot[1] + ks * vs[1];
    tau[0] = -(Mb[0] * a[0] + Mb[1] * a[1]) + (-0.5 * rho * dV[0] - 0.5 * rho / d * dV[2]);
    tau[1] = -(Mb[2] * a[0] + Mb[3] * a[1]) + (-0.5 * rho * dV[0] + 0.5 * rho / d * dV[2]);
    for (i = 0; i < 2; i++) if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    Mv[0] = Mb[0] * vs[0] + Mb[1] * vs[1];
    Mv[1] = Mb[2] * vs[0] + Mb[3] * vs[1];
    M->r[VR_tau_1] = tau[0];
    M->r[VR_tau_2] = tau[1];
    M->r[VR_V_G] = VG;
    M->r[VR_W] = VG + 0.5 * (vs[0] * Mv[0] + vs[1] * Mv[1]);
    M->r[VR_varsigma_norm] = sqrt(vs[0] * vs[0] + vs[1] * vs[1]);
    M->r[VR_xi_e_norm] = sqrt(xie[0] * xie[0] + xie[1] * xie[1] + xie[2] * xie[2]);
    M->r[VR_pose_error_fro] = sqrt(2.0 * (1.0 - ce) * (1.0 - ce) + 2.0 * se * se + pe[0] * pe[0] + pe[1] * pe[1]);
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
