/* SpacecraftISMC -- the integral geometric sliding-mode attitude law (issue 18, docs/integral_smc.md), the same
 * law as geosmc/control/integral_sliding_mode.py on the spacecraft with three reaction wheels: SpacecraftSMC's law
 * (eq. TckCtrl) with the integral zeta (rad) of the kinematic controller's differential inside the sliding variable,
 * lambda x -> lambda (x + zeta):
 *
 *   I = J + Jphi, A = I^{-1} Jphi, M = Jphi - Jphi I^{-1} Jphi;  p = I Omega + Jphi phi_dot;  R_e = R_d^T R
 *   x = log(R_e)^vee, theta = |x|, Omega_e = Omega - R_e^T Omega_d, dV = (sin(theta/2)/theta) x
 *   zeta_dot = 2 k_i dV  (= k_i H^{-1} dV, H = Hess V(e) = I/2), projected when |zeta| >= integral_limit > 0:
 *              the outward part (zeta . zeta_dot > 0) removed, zeta_dot -= (zeta . zeta_dot / |zeta|^2) zeta
 *   varsigma = -A^{-1}(Omega_e + lambda (x + zeta)),  p_dot = p x Omega
 *   w_dot = -A^{-1}( lambda (Jr^{-1}(x) Omega_e + zeta_dot) - (-Omega_e x (R_e^T Omega_d) + R_e^T Omega_d_dot)
 *                    + I^{-1} p_dot )
 *   tau = -M (w_dot + k_s varsigma) + A^T p_dot + A^T dV     (clipped to +-tau_max if tau_max > 0)
 *   V_G = 4 sin^2(theta/4),  W = V_G + (lambda/(2 k_i)) zeta' H zeta + 1/2 varsigma' M varsigma
 * The integral zeta is a discrete state advanced in model_sample (doStep), after the evaluation at t (from its
 * outputs dV and tau at t):
 *   zeta(t + h) = zeta(t) if the command at t reached the limit (some |tau_i| >= tau_max > 0: conditional
 *   integration), else zeta(t) + h zeta_dot(t), rescaled onto the ball |zeta| <= integral_limit when outside.
 * k_i = 0 is SpacecraftSMC's law (no memory; the only value Model Exchange accepts: it has no communication step).
 * R and R_d must be rotations (max|X^T X - I| <= 1e-6, det X > 0), else the evaluation fails naming the input.
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"

#define AUX_I    0
#define AUX_IINV 9
#define AUX_MM   18
#define AUX_ON   27   /* 1 when the integral is on (k_i > 0) */

int model_check_parameters(ModelInstance *M) {
    int i, bad = check_inertia3(M, &M->r[VR_J], "J");
    for (i = 0; i < 3; i++)
        if (!(M->r[VR_Js + i] > 0.0)) { LOG_ERROR(M, "parameter Js[%d] must be > 0 (got %g)", i+1, M->r[VR_Js + i]); bad = 1; }
    if (!bad) bad = check_reduced_inertia(M, &M->r[VR_J], &M->r[VR_Js]);
    if (!(M->r[VR_lambda] > 0.0)) { LOG_ERROR(M, "parameter lambda must be > 0 (got %g)", M->r[VR_lambda]); bad = 1; }
    if (!(M->r[VR_k_s] > 0.0)) { LOG_ERROR(M, "parameter k_s must be > 0 (got %g)", M->r[VR_k_s]); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    if (!(M->r[VR_k_i] >= 0.0)) { LOG_ERROR(M, "parameter k_i must be >= 0 (0 = no integral; got %g)", M->r[VR_k_i]); bad = 1; }
    if (!(M->r[VR_integral_limit] >= 0.0)) {
        LOG_ERROR(M, "parameter integral_limit must be >= 0 (0 = no bound; got %g)", M->r[VR_integral_limit]); bad = 1;
    }
    if (M->r[VR_k_i] > 0.0 && M->kind != MK_CO_SIMULATION) {
        LOG_ERROR(M, "parameter k_i must be 0 in Model Exchange: the integral zeta is a sampled-data state advanced "
                  "in doStep (use Co-Simulation)");
        bad = 1;
    }
    return bad;
}

void model_initialize(ModelInstance *M) {
    double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Mm = &M->aux[AUX_MM];
    spacecraft_reduced_inertia(&M->r[VR_J], &M->r[VR_Js], I, Iinv, Mm);
    M->aux[AUX_ON] = M->r[VR_k_i] > 0.0 ? 1.0 : 0.0;
}

/* zeta_dot = 2 k_i dV, the outward part removed on the ball's boundary (IntegralSlidingModeTracking.integral_rate) */
static void integral_rate(const ModelInstance *M, const double *zt, const double *dV, double *zd) {
    double ki = M->r[VR_k_i], lim = M->r[VR_integral_limit];
    int i;
    for (i = 0; i < 3; i++) zd[i] = ki * (2.0 * dV[i]);
    if (lim > 0.0 && sqrt(v3_dot(zt, zt)) >= lim) {
        double out = v3_dot(zt, zd);
        if (out > 0.0) { double s = out / v3_dot(zt, zt); for (i = 0; i < 3; i++) zd[i] = zd[i] - s * zt[i]; }
    }
}

/* zeta(t + h): the update of geosmc.control.integral_sliding_mode.IntegralSlidingModeTracking.update_controller_state */
int model_sample(ModelInstance *M, double h) {
    double lim = M->r[VR_integral_limit], tmax = M->r[VR_tau_max], z[3], zd[3], n;
    int i;
    if (M->aux[AUX_ON] == 0.0) return 0;
    if (tmax > 0.0)
        for (i = 0; i < 3; i++) if (fabs(M->r[VR_tau + i]) >= tmax) return 0;   /* at the limit: frozen */
    integral_rate(M, &M->r[VR_zeta], &M->r[VR_dV], zd);
    for (i = 0; i < 3; i++) z[i] = M->r[VR_zeta + i] + h * zd[i];
    if (lim > 0.0) {
        n = sqrt(v3_dot(z, z));
        if (n > lim) for (i = 0; i < 3; i++) z[i] = z[i] * (lim / n);
    }
    for (i = 0; i < 3; i++) M->r[VR_zeta + i] = z[i];
    return 0;
}

int model_evaluate(ModelInstance *M) {
    const double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *pd = &M->r[VR_phi_dot];
    const double *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s], tmax = M->r[VR_tau_max];
    double ki = M->r[VR_k_i], zt[3], zd[3] = {0.0, 0.0, 0.0};
    double Re[9], x[3], th, p[3], v[3], ReOd[3], Oe[3], vs[3], pdot[3], Jri[9], a[3], b[3], wdot[3];
    double dV[3], f, tau[3], Mv[3], c[3];
    int i, bad = 0;

    bad |= check_rotation(M, R, "R");
    bad |= check_rotation(M, Rd, "R_d");
    if (bad) return -1;

    m3t_mul(Rd, R, Re);
    so3_log(Re, x);
    th = v3_norm(x);
    /* dV and the integral's rate zeta_dot = 2 k_i dV (projected on the ball's boundary) */
    if (th < 1e-4) { double t2 = th * th; f = 0.5 * (1.0 - t2 / 24.0 + t2 * t2 / 1920.0); }
    else f = sin(0.5 * th) / th;
    for (i = 0; i < 3; i++) { dV[i] = f * x[i]; zt[i] = M->aux[AUX_ON] != 0.0 ? M->r[VR_zeta + i] : 0.0; }
    if (M->aux[AUX_ON] != 0.0) integral_rate(M, zt, dV, zd);
    m3_mul_v(I, Om, p);
    for (i = 0; i < 3; i++) p[i] += Js[i] * pd[i];
    m3t_mul_v(Re, Omd, ReOd);
    for (i = 0; i < 3; i++) Oe[i] = Om[i] - ReOd[i];
    /* varsigma = -A^{-1}(Omega_e + lambda (x + zeta)), A^{-1} v = Jphi^{-1} I v */
    for (i = 0; i < 3; i++) v[i] = Oe[i] + lam * (x[i] + zt[i]);
    m3_mul_v(I, v, a);
    for (i = 0; i < 3; i++) vs[i] = -a[i] / Js[i];
    v3_cross(p, Om, pdot);
    /* w_dot */
    so3_jr_inv(x, Jri);
    m3_mul_v(Jri, Oe, a);                   /* Jr^{-1} Omega_e */
    v3_cross(Oe, ReOd, b);                  /* Omega_e x R_e^T Omega_d */
    m3t_mul_v(Re, Omdd, c);                 /* R_e^T Omega_d_dot */
    m3_mul_v(Iinv, pdot, v);                /* I^{-1} p_dot */
    for (i = 0; i < 3; i++) a[i] = lam * (a[i] + zd[i]) - (-b[i] + c[i]) + v[i];
    m3_mul_v(I, a, b);
    for (i = 0; i < 3; i++) wdot[i] = -b[i] / Js[i];
    /* tau = -M (w_dot + k_s vs) + A^T (p_dot + dV), A^T v = Jphi I^{-1} v */
    for (i = 0; i < 3; i++) a[i] = wdot[i] + ks * vs[i];
    m3_mul_v(Mm, a, b);
    for (i = 0; i < 3; i++) c[i] = pdot[i] + dV[i];
    m3_mul_v(Iinv, c, v);
    for (i = 0; i < 3; i++) {
        tau[i] = -b[i] + Js[i] * v[i];
        if (tmax > 0.0) { if (tau[i] > tmax) tau[i] = tmax; if (tau[i] < -tmax) tau[i] = -tmax; }
    }
    for (i = 0; i < 3; i++) if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    m3_mul_v(Mm, vs, Mv);
    {
        double s4 = sin(0.25 * th), VG = 4.0 * s4 * s4;
        for (i = 0; i < 3; i++) M->r[VR_tau + i] = tau[i];
        M->r[VR_V_G] = VG;
        M->r[VR_varsigma_norm] = v3_norm(vs);
        M->r[VR_attitude_error] = th;
        M->r[VR_W] = VG + 0.5 * v3_dot(vs, Mv);
        if (M->aux[AUX_ON] != 0.0) {
            double Hz[3];
            for (i = 0; i < 3; i++) Hz[i] = 0.5 * zt[i];
            M->r[VR_W] += 0.5 * lam / ki * v3_dot(zt, Hz);
        }
        for (i = 0; i < 3; i++) M->r[VR_dV + i] = dV[i];
    }
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
