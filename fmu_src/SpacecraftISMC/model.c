/* SpacecraftISMC -- the integral geometric sliding-mode attitude law (issue 18, docs/integral_smc.md), the same
 * law as geosmc/control/integral_sliding_mode.py on the spacecraft with three reaction wheels: SpacecraftSMC's law
 * (eq. TckCtrl) plus the integral z (rad, body frame) of the sliding residual in the Lie algebra
 *
 *   sigma = Omega_e + lambda x   (= xi_e + lambda xi_u(R_e) = -A varsigma),   dz/dt = sigma,
 *   tau = tau_SMC + k_s k_i M A^{-1} z          (before the clip; A^{-1} v = Jphi^{-1} I v)
 *   W = V_G + 1/2 varsigma' M varsigma + 1/2 k_s k_i varsigma_z' M varsigma_z,   varsigma_z = -A^{-1} z
 *
 * with SpacecraftSMC's notation (I = J + Jphi, A = I^{-1} Jphi, M = Jphi - Jphi I^{-1} Jphi, x = log(R_d^T R)^vee,
 * Omega_e = Omega - R_e^T Omega_d).  z is a discrete state advanced in model_sample (doStep), after the evaluation
 * at t, from its outputs sigma and tau at t:
 *   z(t + h) = z(t) if some |tau_i| >= tau_max > 0 (conditional integration), else z(t) + h zdot with zdot = sigma,
 *   its outward part removed on the boundary of the ball |z|_N <= integral_limit (N = A^{-T} M A^{-1},
 *   |z|_N^2 = z' N z / (tr N / 3)), and the sum rescaled onto the ball when outside (0 = no bound).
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
#define AUX_N    27   /* N = A^{-T} M A^{-1} (9) */
#define AUX_NBAR 36   /* tr N / 3 */
#define AUX_ON   37   /* 1 when the integral is on (k_i > 0) */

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
        LOG_ERROR(M, "parameter k_i must be 0 in Model Exchange: the integral z is a sampled-data state advanced "
                  "in doStep (use Co-Simulation)");
        bad = 1;
    }
    return bad;
}

void model_initialize(ModelInstance *M) {
    double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    double Ad[9], T[9];
    int i, j;
    spacecraft_reduced_inertia(&M->r[VR_J], &M->r[VR_Js], I, Iinv, Mm);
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

/* |z|_N = sqrt(z' N z / nbar) (IntegralSlidingModeTracking.integral_norm) */
static double integral_norm(const ModelInstance *M, const double *z, double *Nz) {
    m3_mul_v(&M->aux[AUX_N], z, Nz);
    return sqrt(v3_dot(z, Nz) / M->aux[AUX_NBAR]);
}

/* z(t + h): IntegralSlidingModeTracking.integral_rate and update_controller_state */
int model_sample(ModelInstance *M, double h) {
    double lim = M->r[VR_integral_limit], tmax = M->r[VR_tau_max], z[3], zd[3], Nz[3], n;
    const double *z0 = &M->r[VR_z];
    int i;
    if (M->aux[AUX_ON] == 0.0) return 0;
    if (tmax > 0.0)
        for (i = 0; i < 3; i++) if (fabs(M->r[VR_tau + i]) >= tmax) return 0;   /* at the limit: frozen */
    for (i = 0; i < 3; i++) zd[i] = M->r[VR_sigma + i];
    if (lim > 0.0 && integral_norm(M, z0, Nz) >= lim * (1.0 - 1e-12)) {   /* on the boundary (ON_BOUNDARY) */
        double out = v3_dot(Nz, zd);
        if (out > 0.0) { double s = out / v3_dot(Nz, z0); for (i = 0; i < 3; i++) zd[i] = zd[i] - s * z0[i]; }
    }
    for (i = 0; i < 3; i++) z[i] = z0[i] + h * zd[i];
    if (lim > 0.0) {
        n = integral_norm(M, z, Nz);
        if (n > lim) for (i = 0; i < 3; i++) z[i] = z[i] * (lim / n);
    }
    for (i = 0; i < 3; i++) M->r[VR_z + i] = z[i];
    return 0;
}

int model_evaluate(ModelInstance *M) {
    const double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *pd = &M->r[VR_phi_dot];
    const double *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s], tmax = M->r[VR_tau_max];
    double kI = M->r[VR_k_s] * M->r[VR_k_i], zt[3], vz[3], Mvz[3];
    double Re[9], x[3], th, p[3], v[3], ReOd[3], Oe[3], vs[3], pdot[3], Jri[9], a[3], b[3], wdot[3];
    double dV[3], f, tau[3], Mv[3], c[3];
    int i, bad = 0;

    bad |= check_rotation(M, R, "R");
    bad |= check_rotation(M, Rd, "R_d");
    if (bad) return -1;

    m3t_mul(Rd, R, Re);
    so3_log(Re, x);
    th = v3_norm(x);
    m3_mul_v(I, Om, p);
    for (i = 0; i < 3; i++) p[i] += Js[i] * pd[i];
    m3t_mul_v(Re, Omd, ReOd);
    for (i = 0; i < 3; i++) Oe[i] = Om[i] - ReOd[i];
    /* varsigma = -A^{-1}(Omega_e + lambda x), A^{-1} v = Jphi^{-1} I v */
    for (i = 0; i < 3; i++) v[i] = Oe[i] + lam * x[i];
    m3_mul_v(I, v, a);
    for (i = 0; i < 3; i++) vs[i] = -a[i] / Js[i];
    v3_cross(p, Om, pdot);
    /* w_dot */
    so3_jr_inv(x, Jri);
    m3_mul_v(Jri, Oe, a);                   /* Jr^{-1} Omega_e */
    v3_cross(Oe, ReOd, b);                  /* Omega_e x R_e^T Omega_d */
    m3t_mul_v(Re, Omdd, c);                 /* R_e^T Omega_d_dot */
    m3_mul_v(Iinv, pdot, v);                /* I^{-1} p_dot */
    for (i = 0; i < 3; i++) a[i] = lam * a[i] - (-b[i] + c[i]) + v[i];
    m3_mul_v(I, a, b);
    for (i = 0; i < 3; i++) wdot[i] = -b[i] / Js[i];
    /* dV */
    if (th < 1e-4) { double t2 = th * th; f = 0.5 * (1.0 - t2 / 24.0 + t2 * t2 / 1920.0); }
    else f = sin(0.5 * th) / th;
    for (i = 0; i < 3; i++) dV[i] = f * x[i];
    /* tau = -M (w_dot + k_s vs) + A^T (p_dot + dV), A^T v = Jphi I^{-1} v */
    for (i = 0; i < 3; i++) a[i] = wdot[i] + ks * vs[i];
    m3_mul_v(Mm, a, b);
    for (i = 0; i < 3; i++) c[i] = pdot[i] + dV[i];
    m3_mul_v(Iinv, c, v);
    /* the integral: varsigma_z = -A^{-1} z, tau += k_s k_i M A^{-1} z = -k_s k_i M varsigma_z */
    for (i = 0; i < 3; i++) zt[i] = M->aux[AUX_ON] != 0.0 ? M->r[VR_z + i] : 0.0;
    m3_mul_v(I, zt, a);
    for (i = 0; i < 3; i++) vz[i] = -(a[i] / Js[i]);
    m3_mul_v(Mm, vz, Mvz);
    for (i = 0; i < 3; i++) {
        tau[i] = -b[i] + Js[i] * v[i];
        if (M->aux[AUX_ON] != 0.0) tau[i] = tau[i] - kI * Mvz[i];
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
        if (M->aux[AUX_ON] != 0.0) M->r[VR_W] += 0.5 * kI * v3_dot(vz, Mvz);
        for (i = 0; i < 3; i++) M->r[VR_sigma + i] = Oe[i] + lam * x[i];
    }
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
