/* RigidBody -- a rigid body on SO(3) driven directly by body torques (no wheels): the plant of the example kit
 * examples/own_system (kind "rigid_body", rigidbody/plant.py).
 *
 *   J Omega_dot = (J Omega) x Omega + tau_eff        (Euler's equation)
 *   R_dot = R hat(Omega)                             (R body -> inertial)
 *   tau_eff_i = clip(tau_i, -tau_max, tau_max) when tau_max > 0, else tau_i
 *
 * Continuous states (ME and CS): R[1..9] (row-major) and Omega[1..3]; R(0) = R0, Omega(0) = Omega0.
 * The nine entries of R are integrated as they stand and not re-orthonormalized (model_project does nothing): that
 * is the Python runner's scheme (geosmc.lie.SO3.to_state/state_rate, RK4 at run.h_int), so that FMU and Python
 * runs agree to rounding.  RK4 keeps R^T R = I to its truncation error, O((h_int |Omega|)^5) per step (max|R^T R - I|
 * measured 2.8e-13 after the 30 s of rigid_body_slew); the controller RigidBodySMC refuses an R farther than 1e-6 from a
 * rotation.  Omega_dot = J^{-1}((J Omega) x Omega + tau_eff), J^{-1} computed once (aux).
 * J must be symmetric (1e-12 relative) and positive definite (Cholesky), R0 a rotation (1e-9): else
 * fmi2Error / fmi3Error at initialization, with a logged message naming the parameter.
 */
#include <math.h>
#include "model.h"
#include "so3.h"
#include "spacecraft_inertia.h"
#include "rules.h"

#define AUX_JINV 0   /* 9 */

int model_check_parameters(ModelInstance *M) {
    const double *R0 = &M->r[VR_R0];
    int bad = check_inertia3(M, &M->r[VR_J], "J");
    double e = so3_orth_error(R0), d = m3_det(R0);
    if (!(e <= 1e-9) || !(d > 0.0)) {
        LOG_ERROR(M, "parameter R0 must be a rotation matrix (max|R0^T R0 - I| = %g, det = %g; tolerance 1e-9, "
                  "det > 0)", e, d);
        bad = 1;
    }
    bad |= check_tau_max(M);
    if (!(M->r[VR_h_int] > 0.0)) { LOG_ERROR(M, "parameter h_int must be > 0 (got %g)", M->r[VR_h_int]); bad = 1; }
    return bad;
}

void model_initialize(ModelInstance *M) {
    int i;
    /* spacecraft_inertia.h (check_inertia3, check_rotation) also defines the wheels' static helpers: unused */
    (void)check_reduced_inertia; (void)spacecraft_reduced_inertia;
    m3_inv(&M->r[VR_J], &M->aux[AUX_JINV]);
    for (i = 0; i < 9; i++) M->r[VR_R + i] = M->r[VR_R0 + i];
    for (i = 0; i < 3; i++) M->r[VR_Omega + i] = M->r[VR_Omega0 + i];
}

int model_evaluate(ModelInstance *M) {
    const double *J = &M->r[VR_J], *Jinv = &M->aux[AUX_JINV];
    const double *R = &M->r[VR_R], *Om = &M->r[VR_Omega];
    double W[9], Rd[9], JO[3], g[3], od[3];
    int i;
    for (i = 0; i < 3; i++) M->r[VR_tau_eff + i] = clip_sym(M->r[VR_tau + i], M->r[VR_tau_max]);
    m3_mul_v(J, Om, JO);
    v3_cross(JO, Om, g);
    for (i = 0; i < 3; i++) g[i] += M->r[VR_tau_eff + i];
    m3_mul_v(Jinv, g, od);
    so3_hat(Om, W);
    m3_mul(R, W, Rd);
    for (i = 0; i < 9; i++) M->r[VR_der_R_1_1 + i] = Rd[i];
    for (i = 0; i < 3; i++) M->r[VR_der_Omega_1 + i] = od[i];
    M->r[VR_E] = 0.5 * v3_dot(Om, JO);
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
