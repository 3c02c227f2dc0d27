/* unicycle_wheels.h -- the unicycle's wheel-space mass matrix, shared by its controller FMUs (UnicycleSMC and the
 * baselines through unicycle_tracking.h).  Include after model.h in a model whose variables.json has the
 * parameters mu, J_R, J_sigma, rho, d; the model keeps aux[AUX_MBAR..AUX_MBAR+3] for it.
 */
#ifndef GEOSMC_UNICYCLE_WHEELS_H
#define GEOSMC_UNICYCLE_WHEELS_H

#include "model.h"

#define AUX_MBAR 0  /* 4 */

/* Mbar = J_sigma I + A^T diag(mu, mu, J_R) A (eq. DynRM), stored in aux[AUX_MBAR..+3]. */
static inline void unicycle_mbar_initialize(ModelInstance *M) {
    double mu = M->r[VR_mu], JR = M->r[VR_J_R], Js = M->r[VR_J_sigma], rho = M->r[VR_rho], d = M->r[VR_d];
    double a = 0.25 * rho * rho * mu, b = 0.25 * rho * rho / (d * d) * JR;
    M->aux[AUX_MBAR + 0] = Js + a + b;
    M->aux[AUX_MBAR + 1] = a - b;
    M->aux[AUX_MBAR + 2] = a - b;
    M->aux[AUX_MBAR + 3] = Js + a + b;
}

#endif
