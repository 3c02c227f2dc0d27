/* Unicycle -- differential-drive robot, reduced form on SE(2) x T^2.
 *
 *   A = [[-rho/2, -rho/2], [0, 0], [-rho/(2d), rho/(2d)]],  xi = (nu, 0, omega) = -A sigma_dot
 *   nu = rho/2 (sigma_dot1 + sigma_dot2),  omega = rho/(2d) (sigma_dot1 - sigma_dot2)
 *   Ibar = diag(mu, mu, J_R),  Mbar = J_sigma I_2 + A^T Ibar A
 *   sigma_ddot = Mbar^{-1} tau_applied,  x_dot = nu cos(theta), y_dot = nu sin(theta), theta_dot = omega
 *   tau_applied_i = clip(tau_i, -tau_max, tau_max) when tau_max > 0, else tau_i (wheel motor torque
 *   limit, an actuator limit the controller does not know; 0 = off, the default: bitwise the input)
 * States: x, y, theta (not wrapped), sigma[1..2], sigma_dot[1..2]; initial values from the
 * parameters x0, y0, theta0, sigma0[1..2], sigma_dot0[1..2].
 */
#include <math.h>
#include "model.h"
#include "rules.h"

#define AUX_MINV 0  /* 4, row-major */

int model_check_parameters(ModelInstance *M) {
    static const unsigned vr[] = {VR_mu, VR_J_R, VR_J_sigma, VR_rho, VR_d, VR_h_int};
    int bad = check_positive_params(M, vr, sizeof vr / sizeof vr[0]);
    bad |= check_tau_max(M);
    if (!bad) {
        /* derived: Mbar = [[m11, m12], [m12, m11]] must be invertible in floating point (cond <= 1e8) */
        double mu = M->r[VR_mu], JR = M->r[VR_J_R], Js = M->r[VR_J_sigma], rho = M->r[VR_rho], d = M->r[VR_d];
        double a = 0.25 * rho * rho * mu, b = 0.25 * rho * rho / (d * d) * JR;
        double m11 = Js + a + b, m12 = a - b, det = m11 * m11 - m12 * m12;
        if (!(det >= 1e-8 * m11 * m11) || !isfinite(m11 / det)) {
            LOG_ERROR(M, "parameters mu, J_R, J_sigma, rho, d give a singular wheel mass matrix Mbar "
                      "(det %g, m11 %g: condition number above 1e8)", det, m11);
            bad = 1;
        }
    }
    return bad;
}

void model_initialize(ModelInstance *M) {
    double mu = M->r[VR_mu], JR = M->r[VR_J_R], Js = M->r[VR_J_sigma], rho = M->r[VR_rho], d = M->r[VR_d];
    double a = 0.25 * rho * rho * mu, b = 0.25 * rho * rho / (d * d) * JR;
    /* A^T Ibar A = mu a1 a1^T + J_R a3 a3^T, a1 = (-rho/2, -rho/2), a3 = (-rho/(2d), rho/(2d)) */
    double m11 = Js + a + b, m12 = a - b, det = m11 * m11 - m12 * m12;
    M->aux[AUX_MINV + 0] = m11 / det;
    M->aux[AUX_MINV + 1] = -m12 / det;
    M->aux[AUX_MINV + 2] = -m12 / det;
    M->aux[AUX_MINV + 3] = m11 / det;
    M->r[VR_x] = M->r[VR_x0];
    M->r[VR_y] = M->r[VR_y0];
    M->r[VR_theta] = M->r[VR_theta0];
    M->r[VR_sigma_1] = M->r[VR_sigma0_1];
    M->r[VR_sigma_2] = M->r[VR_sigma0_2];
    M->r[VR_sigma_dot_1] = M->r[VR_sigma_dot0_1];
    M->r[VR_sigma_dot_2] = M->r[VR_sigma_dot0_2];
}

int model_evaluate(ModelInstance *M) {
    double rho = M->r[VR_rho], d = M->r[VR_d];
    double s1 = M->r[VR_sigma_dot_1], s2 = M->r[VR_sigma_dot_2], th = M->r[VR_theta];
    double tmax = M->r[VR_tau_max], t1 = clip_sym(M->r[VR_tau_1], tmax), t2 = clip_sym(M->r[VR_tau_2], tmax);
    const double *Mi = &M->aux[AUX_MINV];
    double nu = 0.5 * rho * (s1 + s2), om = 0.5 * rho / d * (s1 - s2);
    M->r[VR_tau_applied_1] = t1;
    M->r[VR_tau_applied_2] = t2;
    M->r[VR_nu] = nu;
    M->r[VR_omega] = om;
    M->r[VR_der_x] = nu * cos(th);
    M->r[VR_der_y] = nu * sin(th);
    M->r[VR_der_theta] = om;
    M->r[VR_der_sigma_1] = s1;
    M->r[VR_der_sigma_2] = s2;
    M->r[VR_der_sigma_dot_1] = Mi[0] * t1 + Mi[1] * t2;
    M->r[VR_der_sigma_dot_2] = Mi[2] * t1 + Mi[3] * t2;
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
