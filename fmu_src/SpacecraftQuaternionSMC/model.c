/* SpacecraftQuaternionSMC -- quaternion sliding mode with a boundary layer (Crassidis & Markley 1996, quaternion
 * form), the same law as geosmc/baselines/quaternion_smc.py:
 *
 *   R_e = R_d^T R, q = quat(R_e) (q0 >= 0), sgn = +1 if q0 >= 0 else -1
 *   p = (J + Jphi) Omega + Jphi phi_dot, w_r = R_e^T Omega_d, w_r_dot = R_e^T Omega_d_dot, dw = Omega - w_r
 *   s = dw + k sgn q_1:3,  sat(s/eps) componentwise in [-1, 1]
 *   a = -(k/2)(|q0| dw + sgn q_1:3 x dw) - G sat(s/eps)
 *   tau = -Omega x p + J (Omega x w_r - w_r_dot) - J a      (clipped to +-tau_max if > 0)
 *   V_G = 1 - |q0|,  W = 1/2 s' s
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

int model_check_parameters(ModelInstance *M) {
    int i, bad = check_inertia3(M, &M->r[VR_J], "J");
    for (i = 0; i < 3; i++)
        if (!(M->r[VR_Js + i] > 0.0)) { LOG_ERROR(M, "parameter Js[%d] must be > 0 (got %g)", i+1, M->r[VR_Js + i]); bad = 1; }
    if (!bad) bad = check_reduced_inertia(M, &M->r[VR_J], &M->r[VR_Js]);
    if (!(M->r[VR_k] > 0.0)) { LOG_ERROR(M, "parameter k must be > 0 (got %g)", M->r[VR_k]); bad = 1; }
    if (!(M->r[VR_G] > 0.0)) { LOG_ERROR(M, "parameter G must be > 0 (got %g)", M->r[VR_G]); bad = 1; }
    if (!(M->r[VR_epsilon] > 0.0)) { LOG_ERROR(M, "parameter epsilon must be > 0 (got %g)", M->r[VR_epsilon]); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    return bad;
}

void model_initialize(ModelInstance *M) { (void)M; }

int model_evaluate(ModelInstance *M) {
    const double *J = &M->r[VR_J], *Js = &M->r[VR_Js];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *pd = &M->r[VR_phi_dot];
    const double *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double k = M->r[VR_k], G = M->r[VR_G], eps = M->r[VR_epsilon], tmax = M->r[VR_tau_max];
    double Re[9], q[4], sgn, p[3], wr[3], wrd[3], dw[3], s[3], qxdw[3], a[3], b[3], c[3], Ja[3], tau[3];
    int i, bad = 0;

    bad |= check_rotation(M, R, "R");
    bad |= check_rotation(M, Rd, "R_d");
    if (bad) return -1;
    m3t_mul(Rd, R, Re);
    R_to_quat(Re, q);
    sgn = q[0] >= 0.0 ? 1.0 : -1.0;
    m3_mul_v(J, Om, p);
    for (i = 0; i < 3; i++) p[i] += Js[i] * (Om[i] + pd[i]);
    m3t_mul_v(Re, Omd, wr);
    m3t_mul_v(Re, Omdd, wrd);
    for (i = 0; i < 3; i++) { dw[i] = Om[i] - wr[i]; s[i] = dw[i] + k * sgn * q[i + 1]; }
    v3_cross(&q[1], dw, qxdw);
    for (i = 0; i < 3; i++) {
        double z = s[i] / eps;
        if (z > 1.0) z = 1.0;
        if (z < -1.0) z = -1.0;
        a[i] = -(0.5 * k * (fabs(q[0]) * dw[i] + sgn * qxdw[i]) + G * z);
    }
    v3_cross(Om, wr, b);
    for (i = 0; i < 3; i++) b[i] -= wrd[i];
    m3_mul_v(J, b, c);                     /* J (Omega x w_r - w_r_dot) */
    m3_mul_v(J, a, Ja);
    v3_cross(Om, p, b);                    /* Omega x p */
    for (i = 0; i < 3; i++) {
        tau[i] = -b[i] + c[i] - Ja[i];
        tau[i] = clip_sym(tau[i], tmax);
        if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    }
    {
        double x[3], E = 0.0;
        so3_log(Re, x);
        for (i = 0; i < 9; i++) { double d = (i % 4 == 0 ? 1.0 : 0.0) - Re[i]; E += d * d; }
        for (i = 0; i < 3; i++) M->r[VR_tau + i] = tau[i];
        M->r[VR_varsigma_norm] = v3_norm(s);
        M->r[VR_V_G] = 1.0 - fabs(q[0]);
        M->r[VR_W] = 0.5 * v3_dot(s, s);
        M->r[VR_attitude_error] = v3_norm(x);
        M->r[VR_pose_error_fro] = sqrt(E);
        M->r[VR_xi_e_norm] = v3_norm(dw);
    }
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
