/* spacecraft_smc.h -- the geometric sliding-mode attitude tracking law (eq. TckCtrl, specialized to the rigid body
 * with three reaction wheels), shared by SpacecraftSMC (the law) and SpacecraftISMC (the law plus an integral):
 *
 *   I = J + Jphi, A = I^{-1} Jphi, A^{-1} = Jphi^{-1} I, A^T = Jphi I^{-1},
 *   M = Jphi - Jphi I^{-1} Jphi
 *   p = I Omega + Jphi phi_dot;  R_e = R_d^T R;  x = log(R_e)^vee, theta = |x|
 *   Omega_e = Omega - R_e^T Omega_d
 *   varsigma = -A^{-1}(Omega_e + lambda x)
 *   p_dot = p x Omega
 *   w_dot = -A^{-1}( lambda Jr^{-1}(x) Omega_e - (-Omega_e x (R_e^T Omega_d) + R_e^T Omega_d_dot) + I^{-1} p_dot )
 *   dV = (sin(theta/2)/theta) x     (Taylor 1/2 (1 - theta^2/24 + theta^4/1920) x, theta < 1e-4)
 *   tau = -M (w_dot + k_s varsigma) + A^T p_dot + A^T dV     (clipped to +-tau_max if tau_max > 0)
 *   V_G = 4 sin^2(theta/4), W = V_G + 1/2 varsigma' M varsigma
 *
 * On the singular set theta = pi the log convention of so3.h applies (axis sign: largest-magnitude component
 * positive); Jr^{-1} and dV are finite there.  R and R_d must be rotations: max|X^T X - I| <= 1e-6 and det X > 0,
 * else the evaluation fails with a message naming the input.
 * Include after model.h in a model whose variables.json has the spacecraft controller variables (inputs R, Omega,
 * phi_dot, R_d, Omega_d, Omega_d_dot; parameters J, Js, lambda, k_s, tau_max; outputs tau, V_G, varsigma_norm,
 * attitude_error, W).  aux[0..26] hold I, I^{-1} and M.
 *
 *   spacecraft_smc_check_parameters: J (symmetric, positive definite), Js > 0, the reduced mass matrix, lambda,
 *     k_s > 0, tau_max >= 0;
 *   spacecraft_smc_initialize: aux[] from J, Js;
 *   spacecraft_smc_law: the rotation checks (-1 if R or R_d is not a rotation) and the law at the current inputs
 *     up to the torque before its limit (SpacecraftSmcLaw.tau);
 *   spacecraft_smc_outputs(M, L): L->tau clipped to +-tau_max, refused (logged, -1) if not finite, and the outputs.
 */
#ifndef GEOSMC_SPACECRAFT_SMC_H
#define GEOSMC_SPACECRAFT_SMC_H
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

#define AUX_I    0
#define AUX_IINV 9
#define AUX_MM   18

static inline int spacecraft_smc_check_parameters(ModelInstance *M) {
    int i, bad = check_inertia3(M, &M->r[VR_J], "J");
    for (i = 0; i < 3; i++)
        if (!(M->r[VR_Js + i] > 0.0)) { LOG_ERROR(M, "parameter Js[%d] must be > 0 (got %g)", i+1, M->r[VR_Js + i]); bad = 1; }
    if (!bad) bad = check_reduced_inertia(M, &M->r[VR_J], &M->r[VR_Js]);
    if (!(M->r[VR_lambda] > 0.0)) { LOG_ERROR(M, "parameter lambda must be > 0 (got %g)", M->r[VR_lambda]); bad = 1; }
    if (!(M->r[VR_k_s] > 0.0)) { LOG_ERROR(M, "parameter k_s must be > 0 (got %g)", M->r[VR_k_s]); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    return bad;
}

static inline void spacecraft_smc_initialize(ModelInstance *M) {
    spacecraft_reduced_inertia(&M->r[VR_J], &M->r[VR_Js], &M->aux[AUX_I], &M->aux[AUX_IINV], &M->aux[AUX_MM]);
}

typedef struct {
    double x[3], th;    /* log(R_e)^vee, its norm */
    double Oe[3];       /* Omega_e */
    double vs[3];       /* varsigma */
    double tau[3];      /* before the limit */
} SpacecraftSmcLaw;

static inline int spacecraft_smc_law(ModelInstance *M, SpacecraftSmcLaw *L) {
    const double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Mm = &M->aux[AUX_MM];
    const double *Js = &M->r[VR_Js];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *pd = &M->r[VR_phi_dot];
    const double *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s];
    double *x = L->x, *Oe = L->Oe, *vs = L->vs;
    double Re[9], th, p[3], v[3], ReOd[3], pdot[3], Jri[9], a[3], b[3], wdot[3];
    double dV[3], f, c[3];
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
    for (i = 0; i < 3; i++) L->tau[i] = -b[i] + Js[i] * v[i];
    L->th = th;
    return 0;
}

static inline int spacecraft_smc_outputs(ModelInstance *M, SpacecraftSmcLaw *L) {
    double tmax = M->r[VR_tau_max], Mv[3], s4, VG;
    int i;
    for (i = 0; i < 3; i++) L->tau[i] = clip_sym(L->tau[i], tmax);
    for (i = 0; i < 3; i++) if (!isfinite(L->tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    m3_mul_v(&M->aux[AUX_MM], L->vs, Mv);
    s4 = sin(0.25 * L->th);
    VG = 4.0 * s4 * s4;
    for (i = 0; i < 3; i++) M->r[VR_tau + i] = L->tau[i];
    M->r[VR_V_G] = VG;
    M->r[VR_varsigma_norm] = v3_norm(L->vs);
    M->r[VR_attitude_error] = L->th;
    M->r[VR_W] = VG + 0.5 * v3_dot(L->vs, Mv);
    return 0;
}

#endif
