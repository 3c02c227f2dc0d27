/* Spacecraft3RW -- rigid body with three reaction wheels (reduced form on
 * SO(3) x T^3).
 *
 *   I = J + Jphi, Jphi = diag(Js), A = I^{-1} Jphi, M = Jphi - Jphi I^{-1} Jphi
 *   Omega = I^{-1}(p - Jphi phi_dot)
 *   q_dot = 1/2 q (x) (0, Omega)           (R = R(q) body -> inertial, R_dot = R hat(Omega))
 *   p_dot = p x Omega + tau_ext              (tau_ext: external torque, body frame)
 *   M phi_ddot = tau_eff - tau_friction - A^T p_dot   (A^T = Jphi I^{-1})
 *
 * Robustness inputs (parameters, all 0 = off by default):
 *   tau_ext = tau_dist + tau_dist_amp_i sin(tau_dist_freq_i t)
 *           + 3 n^2 c x (I c),  c = R^T (cos nt, sin nt, 0)  (gravity gradient,
 *             circular orbit in the inertial x-y plane, n = orbit_rate)
 *   tau_friction_i = friction_coulomb_i sign(phi_dot_i) + friction_viscous_i phi_dot_i
 *             (wheel bearing; an internal torque: the body feels its reaction)
 *
 * Continuous states (ME and CS): q_raw[1..4], p[1..3], phi[1..3], phi_dot[1..3].
 *
 * Keeping the attitude valid:
 *   - CS: after every internal RK4 sub-step (<= h_int) q_raw is normalized
 *     (model_project), so R stays orthonormal to rounding.
 *   - ME: the integrator owns q_raw, which is not normalized by the FMU; the
 *     derivative adds the stabilizing term k_q (1 - |q_raw|^2) q_raw with
 *     k_q = 1/s, which makes |q_raw| = 1 attractive, and all outputs use
 *     q = q_raw/|q_raw| (R built from q is orthonormal to rounding whatever
 *     |q_raw| is).
 *
 * Saturation (applied to the input to give tau_eff):
 *   - tau_max > 0: each tau_i is clipped to [-tau_max, tau_max];
 *   - phi_dot_max > 0: if |phi_dot_i| >= phi_dot_max and tau_i has the sign
 *     of phi_dot_i (it would spin the wheel up further), tau_i is set to 0.
 *     (Per-axis rule on the motor torque; no events are generated, so in ME
 *     the right-hand side is discontinuous there.)
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

#define K_Q 1.0
/* aux layout */
#define AUX_IINV 0    /* 9 */
#define AUX_MINV 9    /* 9 */
#define AUX_I    18   /* 9 */

int model_check_parameters(ModelInstance *M) {
    double nq;
    int i, bad = check_inertia3(M, &M->r[VR_J], "J");
    for (i = 0; i < 3; i++)
        if (!(M->r[VR_Js + i] > 0.0)) { LOG_ERROR(M, "parameter Js[%d] must be > 0 (got %g)", i+1, M->r[VR_Js + i]); bad = 1; }
    if (!bad) bad = check_reduced_inertia(M, &M->r[VR_J], &M->r[VR_Js]);
    nq = 0.0;
    for (i = 0; i < 4; i++) nq += M->r[VR_q0 + i] * M->r[VR_q0 + i];
    if (!(nq > 0.0)) { LOG_ERROR(M, "parameter q0 must be a nonzero quaternion"); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    if (!(M->r[VR_phi_dot_max] >= 0.0)) { LOG_ERROR(M, "parameter phi_dot_max must be >= 0 (0 = off)"); bad = 1; }
    if (!(M->r[VR_h_int] > 0.0)) { LOG_ERROR(M, "parameter h_int must be > 0 (got %g)", M->r[VR_h_int]); bad = 1; }
    if (!(M->r[VR_orbit_rate] >= 0.0)) { LOG_ERROR(M, "parameter orbit_rate must be >= 0 (0 = off)"); bad = 1; }
    for (i = 0; i < 3; i++) {
        if (!(M->r[VR_friction_coulomb + i] >= 0.0)) { LOG_ERROR(M, "parameter friction_coulomb[%d] must be >= 0", i+1); bad = 1; }
        if (!(M->r[VR_friction_viscous + i] >= 0.0)) { LOG_ERROR(M, "parameter friction_viscous[%d] must be >= 0", i+1); bad = 1; }
    }
    return bad;
}

void model_initialize(ModelInstance *M) {
    double *I = &M->aux[AUX_I], *Iinv = &M->aux[AUX_IINV], *Minv = &M->aux[AUX_MINV];
    double Mm[9], nq = 0.0, w[3];
    const double *Js = &M->r[VR_Js];
    int i;
    spacecraft_reduced_inertia(&M->r[VR_J], Js, I, Iinv, Mm);
    m3_inv(Mm, Minv);
    for (i = 0; i < 4; i++) nq += M->r[VR_q0 + i] * M->r[VR_q0 + i];
    nq = sqrt(nq);
    for (i = 0; i < 4; i++) M->r[VR_q_raw + i] = M->r[VR_q0 + i] / nq;
    /* p = I Omega0 + Jphi phi_dot0 */
    m3_mul_v(I, &M->r[VR_Omega0], w);
    for (i = 0; i < 3; i++) {
        M->r[VR_p + i] = w[i] + Js[i] * M->r[VR_phi_dot0 + i];
        M->r[VR_phi + i] = 0.0;
        M->r[VR_phi_dot + i] = M->r[VR_phi_dot0 + i];
    }
}

int model_evaluate(ModelInstance *M) {
    const double *Iinv = &M->aux[AUX_IINV], *Minv = &M->aux[AUX_MINV];
    const double *Js = &M->r[VR_Js], *J = &M->r[VR_J];
    const double *p = &M->r[VR_p], *pd = &M->r[VR_phi_dot], *qr = &M->r[VR_q_raw];
    double q[4], nq2, nq, R[9], Om[3], v[3], pdot[3], rhs[3], tau[3], dq[4], JO[3], w[3];
    double tmax = M->r[VR_tau_max], pdmax = M->r[VR_phi_dot_max], n = M->r[VR_orbit_rate];
    double text[3], tfr[3];
    int i;

    nq2 = qr[0]*qr[0] + qr[1]*qr[1] + qr[2]*qr[2] + qr[3]*qr[3];
    nq = sqrt(nq2);
    if (!(nq > 0.0) || !isfinite(nq)) { LOG_ERROR(M, "state q_raw is zero or not finite"); return -1; }
    for (i = 0; i < 4; i++) q[i] = qr[i] / nq;
    quat_to_R(q, R);

    for (i = 0; i < 3; i++) v[i] = p[i] - Js[i] * pd[i];
    m3_mul_v(Iinv, v, Om);
    v3_cross(p, Om, pdot);
    for (i = 0; i < 3; i++) {
        text[i] = M->r[VR_tau_dist + i];
        if (M->r[VR_tau_dist_amp + i] != 0.0) text[i] += M->r[VR_tau_dist_amp + i] * sin(M->r[VR_tau_dist_freq + i] * M->time);
    }
    if (n > 0.0) {  /* gravity gradient: c = R^T c_I, tau = 3 n^2 c x (I c) */
        double cI[3], c[3], Ic[3], g[3];
        cI[0] = cos(n * M->time); cI[1] = sin(n * M->time); cI[2] = 0.0;
        for (i = 0; i < 3; i++) c[i] = R[i] * cI[0] + R[3 + i] * cI[1] + R[6 + i] * cI[2];
        m3_mul_v(&M->aux[AUX_I], c, Ic);
        v3_cross(c, Ic, g);
        for (i = 0; i < 3; i++) text[i] += 3.0 * n * n * g[i];
    }
    for (i = 0; i < 3; i++) pdot[i] += text[i];

    for (i = 0; i < 3; i++) {
        double t = clip_sym(M->r[VR_tau + i], tmax);
        if (pdmax > 0.0 && fabs(pd[i]) >= pdmax && t * pd[i] > 0.0) t = 0.0;
        tau[i] = t;
        tfr[i] = M->r[VR_friction_viscous + i] * pd[i];
        if (pd[i] > 0.0) tfr[i] += M->r[VR_friction_coulomb + i];
        else if (pd[i] < 0.0) tfr[i] -= M->r[VR_friction_coulomb + i];
    }
    /* A^T p_dot = Jphi I^{-1} p_dot */
    m3_mul_v(Iinv, pdot, v);
    for (i = 0; i < 3; i++) rhs[i] = tau[i] - tfr[i] - Js[i] * v[i];
    m3_mul_v(Minv, rhs, w);   /* phi_ddot */

    quat_kinematics(qr, Om, dq);
    for (i = 0; i < 4; i++) M->r[VR_der_q_raw_1 + i] = dq[i] + K_Q * (1.0 - nq2) * qr[i];
    for (i = 0; i < 3; i++) {
        M->r[VR_der_p_1 + i] = pdot[i];
        M->r[VR_der_phi_1 + i] = pd[i];
        M->r[VR_der_phi_dot_1 + i] = w[i];
    }
    /* outputs */
    for (i = 0; i < 9; i++) M->r[VR_R + i] = R[i];
    for (i = 0; i < 4; i++) M->r[VR_q + i] = q[i];
    m3_mul_v(R, p, v);
    for (i = 0; i < 3; i++) {
        M->r[VR_Omega + i] = Om[i];
        M->r[VR_h_inertial + i] = v[i];
        M->r[VR_tau_eff + i] = tau[i];
        M->r[VR_tau_ext + i] = text[i];
        M->r[VR_tau_friction + i] = tfr[i];
    }
    m3_mul_v(J, Om, JO);
    M->r[VR_E] = 0.5 * v3_dot(Om, JO);
    for (i = 0; i < 3; i++) M->r[VR_E] += 0.5 * Js[i] * (Om[i] + pd[i]) * (Om[i] + pd[i]);
    return 0;
}

void model_project(ModelInstance *M) {
    double *qr = &M->r[VR_q_raw];
    double n = sqrt(qr[0]*qr[0] + qr[1]*qr[1] + qr[2]*qr[2] + qr[3]*qr[3]);
    int i;
    if (n > 0.0 && isfinite(n)) for (i = 0; i < 4; i++) qr[i] /= n;
}
