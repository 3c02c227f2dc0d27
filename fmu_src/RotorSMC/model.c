/* RotorSMC -- geometric sliding-mode tracking (Thm 3.3, eqs. w, s2, TckCtrl) for the planar rotor with one
 * reaction wheel, SO(2) x S^1, with the log kinematic controller xi_u = theta_e, V = 4 sin^2(theta_e/4),
 * dV = sin(theta_e/2) (SO(3)'s about one axis).  Uses its own model parameters J, Js; gains lambda, k_s.
 * The law (equations there) is common/rotor_smc.h, shared with RotorISMC.
 *
 * The same operations in the same order as geosmc.control.SlidingModeTracking on
 * geosmc.systems.rotor.PlanarRotor (tests/systems/test_rotor.py holds them together).
 */
#include "model.h"
#include "rotor.h"
#include "rotor_smc.h"

int model_check_parameters(ModelInstance *M) {
    int bad = rotor_smc_check_gains(M);
    if (!bad) bad = rotor_check_inertia(M, M->r[VR_J], M->r[VR_Js], 1);
    return bad;
}

void model_initialize(ModelInstance *M) { rotor_smc_initialize(M); }

int model_evaluate(ModelInstance *M) {
    RotorSmcLaw L;
    rotor_smc_law(M, &L);
    return rotor_smc_outputs(M, &L, L.tau);
}

void model_project(ModelInstance *M) { (void)M; }
