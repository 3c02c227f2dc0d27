/* RigidBodySMC -- the geometric sliding-mode law (Thm 3.3, eq. TckCtrl) with the SO(3) log controller, for the
 * rigid body driven directly by body torques (examples/own_system, rigidbody/kit.py build_law): geosmc's
 * SlidingModeTracking evaluated on the kit's encoding of the plant (virtual shape r with A = -I, A^dagger = -I,
 * metric M = J, h = 2 (J Omega) x Omega, no momentum, no Christoffel symbols):
 *
 *   R_e = R_d^T R,  x = log(R_e)^vee,  theta = |x|
 *   Omega_e = Omega - R_e^T Omega_d                                   (xi_e; Ad_{R_e^-1} = R_e^T)
 *   varsigma = Omega_e + lambda x                                     (rdot + w, w = -A^dagger(lambda x - R_e^T Omega_d))
 *   w_dot = lambda Jr^{-1}(x) Omega_e + Omega_e x (R_e^T Omega_d) - R_e^T Omega_d_dot
 *   dV = (sin(theta/2)/theta) x     (Taylor 1/2 (1 - theta^2/24 + theta^4/1920) x, theta < 1e-4)
 *   tau = -J (w_dot + k_s varsigma) - (J Omega) x Omega - dV          (M f_u, M^{-1}(-h/2 + A^T dV))
 *         clipped to +-tau_max when tau_max > 0
 *   V_G = 4 sin^2(theta/4),  W = V_G + 1/2 varsigma' J varsigma,  dW/dt = -lambda dV.x - k_s varsigma' J varsigma
 *
 * The closed loop is then J varsigma_dot = -k_s J varsigma - dV.  On the singular set theta = pi the log convention
 * of so3.h applies (axis sign: largest-magnitude component positive); Jr^{-1} and dV are finite there.  R and R_d
 * must be rotations (max|X^T X - I| <= 1e-6, det X > 0), else the evaluation fails with fmi2Error and a message
 * naming the input; non-finite inputs are refused where they are set (the shared glue).
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

int model_check_parameters(ModelInstance *M) {
    static const unsigned vr[] = {VR_lambda, VR_k_s};
    int bad = check_inertia3(M, &M->r[VR_J], "J");
    bad |= check_positive_params(M, vr, sizeof vr / sizeof vr[0]);
    bad |= check_tau_max(M);
    return bad;
}

void model_initialize(ModelInstance *M) {
    (void)M;
    /* spacecraft_inertia.h (check_inertia3, check_rotation) also defines the wheels' static helpers: unused */
    (void)check_reduced_inertia; (void)spacecraft_reduced_inertia;
}

int model_evaluate(ModelInstance *M) {
    const double *J = &M->r[VR_J];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double lam = M->r[VR_lambda], ks = M->r[VR_k_s], tmax = M->r[VR_tau_max];
    double Re[9], x[3], th, ReOd[3], Oe[3], vs[3], Jri[9], a[3], b[3], c[3], wdot[3], dV[3], f;
    double JO[3], gyro[3], Jv[3], tau[3], pe = 0.0, s4, VG, vJv;
    int i, bad = 0;

    bad |= check_rotation(M, R, "R");
    bad |= check_rotation(M, Rd, "R_d");
    if (bad) return -1;

    m3t_mul(Rd, R, Re);
    so3_log(Re, x);
    th = v3_norm(x);
    m3t_mul_v(Re, Omd, ReOd);                   /* R_e^T Omega_d */
    for (i = 0; i < 3; i++) { Oe[i] = Om[i] - ReOd[i]; vs[i] = Oe[i] + lam * x[i]; }
    so3_jr_inv(x, Jri);
    m3_mul_v(Jri, Oe, a);                       /* Jr^{-1} Omega_e */
    v3_cross(Oe, ReOd, b);                      /* Omega_e x R_e^T Omega_d */
    m3t_mul_v(Re, Omdd, c);                     /* R_e^T Omega_d_dot */
    for (i = 0; i < 3; i++) wdot[i] = lam * a[i] + b[i] - c[i];
    if (th < 1e-4) { double t2 = th * th; f = 0.5 * (1.0 - t2 / 24.0 + t2 * t2 / 1920.0); }
    else f = sin(0.5 * th) / th;
    for (i = 0; i < 3; i++) dV[i] = f * x[i];
    for (i = 0; i < 3; i++) a[i] = wdot[i] + ks * vs[i];
    m3_mul_v(J, a, b);                          /* J (w_dot + k_s varsigma) */
    m3_mul_v(J, Om, JO);
    v3_cross(JO, Om, gyro);                     /* (J Omega) x Omega = h/2 */
    for (i = 0; i < 3; i++) tau[i] = clip_sym(-b[i] - gyro[i] - dV[i], tmax);
    for (i = 0; i < 3; i++) if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }

    m3_mul_v(J, vs, Jv);
    vJv = v3_dot(vs, Jv);
    s4 = sin(0.25 * th);
    VG = 4.0 * s4 * s4;
    for (i = 0; i < 9; i++) { double e = (i % 4 == 0 ? 1.0 : 0.0) - Re[i]; pe += e * e; }
    for (i = 0; i < 3; i++) {
        M->r[VR_tau + i] = tau[i];
        M->r[VR_xi_e + i] = Oe[i];
        M->r[VR_varsigma + i] = vs[i];
        M->r[VR_xi_aux + i] = Om[i] - Omd[i];
    }
    M->r[VR_pose_error_fro] = sqrt(pe);
    M->r[VR_xi_e_norm] = v3_norm(Oe);
    M->r[VR_varsigma_norm] = v3_norm(vs);
    M->r[VR_tau_norm] = v3_norm(tau);
    M->r[VR_V_G] = VG;
    M->r[VR_W] = VG + 0.5 * vJv;
    M->r[VR_dW_dt_theory] = -lam * v3_dot(dV, x) - ks * vJv;
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
