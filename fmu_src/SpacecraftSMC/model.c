/* SpacecraftSMC -- geometric sliding-mode attitude tracking (eq. TckCtrl,
 * specialized to the rigid body with three reaction wheels).  Uses its own
 * model parameters J, Js; gains lambda, k_s.  The law (equations there) is
 * common/spacecraft_smc.h, shared with SpacecraftISMC.
 *
 * On the singular set theta = pi the log convention of so3.h applies (axis
 * sign: largest-magnitude component positive); Jr^{-1} and dV are finite there.
 * R and R_d must be rotations: max|X^T X - I| <= 1e-6 and det X > 0, else the
 * evaluation fails with fmi2Error and a message naming the input.
 */
#include "model.h"
#include "spacecraft_smc.h"

int model_check_parameters(ModelInstance *M) { return spacecraft_smc_check_parameters(M); }

void model_initialize(ModelInstance *M) { spacecraft_smc_initialize(M); }

int model_evaluate(ModelInstance *M) {
    SpacecraftSmcLaw L;
    if (spacecraft_smc_law(M, &L)) return -1;
    return spacecraft_smc_outputs(M, &L);
}

void model_project(ModelInstance *M) { (void)M; }
