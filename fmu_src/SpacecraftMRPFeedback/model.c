/* SpacecraftMRPFeedback -- MRP PD feedback with feed-forward and the optional integral term (Schaub & Junkins,
 * Analytical Mechanics of Space Systems, ch. 8, the law behind Basilisk's mrpFeedback), the same law as
 * geosmc/baselines/mrp_feedback.py:
 *
 *   R_e = R_d^T R, q = quat(R_e) (q0 >= 0), sigma = q_1:3 / (1 + q0), shadow set: sigma <- -sigma/|sigma|^2 if > 1
 *   p = (J + Jphi) Omega + Jphi phi_dot,  w_r = R_e^T Omega_d,  w_r_dot = R_e^T Omega_d_dot,  dw = Omega - w_r
 *   L_r = -K sigma - P dw + J (w_r_dot - Omega x w_r) + Omega x p [- P K_I z],   tau = -L_r   (clipped to +-tau_max)
 *   V_G = 2 ln(1 + sigma' sigma),  W = 1/2 dw' J dw + K V_G [+ 1/2 z' K_I z]
 * The body feels -tau: J Omega_dot = -Omega x p - tau (plant Spacecraft3RW).
 * Integral term (only when K_I != 0; Schaub & Junkins' integral measure, delta omega_0 = 0 as in Basilisk):
 *   z = int_sigma + J dw,  int_sigma = K int(sigma) dt, a discrete state advanced in model_sample (doStep):
 *   int_sigma(t + h) = clip(int_sigma(t) + (K h) sigma(t), +-integral_limit)   (forward Euler; 0 = no clip)
 * K_I != 0 needs Co-Simulation (Model Exchange has no communication step to sample at).
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

/* K_I: symmetric (1e-12 relative) and positive semidefinite (every principal minor >= 0); nonzero only in CS */
static int check_integral_gain(ModelInstance *M) {
    const double *A = &M->r[VR_K_I];
    double S[9], amax = 0.0, m2;
    int i, j, bad = 0, on = 0;
    for (i = 0; i < 9; i++) { if (fabs(A[i]) > amax) amax = fabs(A[i]); if (A[i] != 0.0) on = 1; }
    for (i = 0; i < 3; i++)
        for (j = i + 1; j < 3; j++)
            if (fabs(A[3*i+j] - A[3*j+i]) > 1e-12 * amax) {
                LOG_ERROR(M, "parameter K_I must be symmetric: K_I[%d,%d]=%g != K_I[%d,%d]=%g", i+1, j+1, A[3*i+j],
                          j+1, i+1, A[3*j+i]);
                bad = 1;
            }
    if (bad) return 1;
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) S[3*i+j] = 0.5 * (A[3*i+j] + A[3*j+i]);
    for (i = 0; i < 3; i++) if (S[4*i] < 0.0) bad = 1;
    for (i = 0; i < 3 && !bad; i++)
        for (j = i + 1; j < 3; j++) {
            m2 = S[4*i] * S[4*j] - S[3*i+j] * S[3*i+j];
            if (m2 < 0.0) bad = 1;
        }
    if (!bad && m3_det(S) < 0.0) bad = 1;
    if (bad) { LOG_ERROR(M, "parameter K_I must be positive semidefinite (a principal minor is negative)"); return 1; }
    if (on && M->kind != MK_CO_SIMULATION) {
        LOG_ERROR(M, "parameter K_I must be 0 in Model Exchange: the integral term is a sampled-data state advanced "
                  "in doStep (use Co-Simulation)");
        return 1;
    }
    return 0;
}

int model_check_parameters(ModelInstance *M) {
    int i, bad = check_inertia3(M, &M->r[VR_J], "J");
    bad |= check_inertia3(M, &M->r[VR_P], "P");
    for (i = 0; i < 3; i++)
        if (!(M->r[VR_Js + i] > 0.0)) { LOG_ERROR(M, "parameter Js[%d] must be > 0 (got %g)", i+1, M->r[VR_Js + i]); bad = 1; }
    if (!bad) bad = check_reduced_inertia(M, &M->r[VR_J], &M->r[VR_Js]);
    if (!(M->r[VR_K] > 0.0)) { LOG_ERROR(M, "parameter K must be > 0 (got %g)", M->r[VR_K]); bad = 1; }
    if (!(M->r[VR_tau_max] >= 0.0)) { LOG_ERROR(M, "parameter tau_max must be >= 0 (0 = off)"); bad = 1; }
    bad |= check_integral_gain(M);
    return bad;
}

/* aux[0] = 1 when the integral term is on (some K_I entry nonzero) */
void model_initialize(ModelInstance *M) {
    int i;
    M->aux[0] = 0.0;
    for (i = 0; i < 9; i++) if (M->r[VR_K_I + i] != 0.0) M->aux[0] = 1.0;
}

/* int_sigma += (K h) sigma(t), then the anti-windup clip (the update of geosmc.baselines.mrp_feedback.integral_update) */
int model_sample(ModelInstance *M, double h) {
    double K = M->r[VR_K], lim = M->r[VR_integral_limit];
    int i;
    if (M->aux[0] == 0.0) return 0;   /* PD law: no memory */
    for (i = 0; i < 3; i++) {
        double v = M->r[VR_int_sigma + i] + (K * h) * M->r[VR_sigma + i];
        if (lim > 0.0) { if (v > lim) v = lim; if (v < -lim) v = -lim; }
        M->r[VR_int_sigma + i] = v;
    }
    return 0;
}

int model_evaluate(ModelInstance *M) {
    const double *J = &M->r[VR_J], *Js = &M->r[VR_Js], *P = &M->r[VR_P];
    const double *R = &M->r[VR_R], *Rd = &M->r[VR_R_d];
    const double *Om = &M->r[VR_Omega], *pd = &M->r[VR_phi_dot];
    const double *Omd = &M->r[VR_Omega_d], *Omdd = &M->r[VR_Omega_d_dot];
    double K = M->r[VR_K], tmax = M->r[VR_tau_max];
    double Re[9], q[4], sg[3], s2, p[3], wr[3], wrd[3], dw[3], a[3], b[3], c[3], Pdw[3], Jdw[3], tau[3];
    double z[3], PKz[3] = {0.0, 0.0, 0.0}, KIz[3] = {0.0, 0.0, 0.0};
    int i, bad = 0;

    bad |= check_rotation(M, R, "R");
    bad |= check_rotation(M, Rd, "R_d");
    if (bad) return -1;
    m3t_mul(Rd, R, Re);
    R_to_quat(Re, q);
    for (i = 0; i < 3; i++) sg[i] = q[i + 1] / (1.0 + q[0]);
    s2 = v3_dot(sg, sg);
    if (s2 > 1.0) for (i = 0; i < 3; i++) sg[i] = -sg[i] / s2;
    s2 = v3_dot(sg, sg);
    m3_mul_v(J, Om, p);
    for (i = 0; i < 3; i++) p[i] += Js[i] * (Om[i] + pd[i]);   /* (J + Jphi) Omega + Jphi phi_dot */
    m3t_mul_v(Re, Omd, wr);
    m3t_mul_v(Re, Omdd, wrd);
    for (i = 0; i < 3; i++) dw[i] = Om[i] - wr[i];
    v3_cross(Om, wr, a);
    for (i = 0; i < 3; i++) a[i] = wrd[i] - a[i];
    m3_mul_v(J, a, b);                     /* J (w_r_dot - Omega x w_r) */
    v3_cross(Om, p, c);                    /* Omega x p */
    m3_mul_v(P, dw, Pdw);
    m3_mul_v(J, dw, Jdw);
    for (i = 0; i < 3; i++) z[i] = M->r[VR_int_sigma + i] + Jdw[i];   /* z = K int(sigma) dt + J dw */
    if (M->aux[0] != 0.0) {
        double PK[9];
        m3_mul(P, &M->r[VR_K_I], PK);
        m3_mul_v(PK, z, PKz);                 /* (P K_I) z */
        m3_mul_v(&M->r[VR_K_I], z, KIz);
    }
    for (i = 0; i < 3; i++) {
        tau[i] = M->aux[0] != 0.0 ? -((-K * sg[i] - Pdw[i] + b[i] + c[i]) - PKz[i])
                                  : -(-K * sg[i] - Pdw[i] + b[i] + c[i]);
        tau[i] = clip_sym(tau[i], tmax);
        if (!isfinite(tau[i])) { LOG_ERROR(M, "output tau[%d] would be non-finite", i + 1); return -1; }
    }
    {
        double x[3], VG = 2.0 * log1p(s2), E = 0.0;
        so3_log(Re, x);
        for (i = 0; i < 9; i++) { double d = (i % 4 == 0 ? 1.0 : 0.0) - Re[i]; E += d * d; }
        for (i = 0; i < 3; i++) { M->r[VR_tau + i] = tau[i]; M->r[VR_sigma + i] = sg[i]; M->r[VR_z + i] = z[i]; }
        M->r[VR_V_G] = VG;
        M->r[VR_W] = 0.5 * v3_dot(dw, Jdw) + K * VG;
        if (M->aux[0] != 0.0) M->r[VR_W] += 0.5 * v3_dot(z, KIz);
        M->r[VR_attitude_error] = v3_norm(x);
        M->r[VR_pose_error_fro] = sqrt(E);
        M->r[VR_xi_e_norm] = v3_norm(dw);
    }
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
