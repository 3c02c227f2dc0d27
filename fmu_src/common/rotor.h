/* rotor.h -- what the planar rotor with one reaction wheel (PlanarRotor) and its controllers (RotorSMC, RotorISMC)
 * share, on SO(2) x S^1 (geosmc.systems.rotor):
 *
 *   so2_angle(c, s): the principal log of the rotation [[c, -s], [s, c]], atan2(s, c) in (-pi, pi], +pi on the
 *     cut locus (s == 0, c < 0), as geosmc.systems.rotor.so2 (SO2.log);
 *   rotor_inertia(J, Js): I = J + Js (locked inertia), 1/I, A = Js/I (connection), A^dagger = I/Js,
 *     M = J Js/I (reduced inertia);
 *   rotor_check_inertia(M, J, Js, with_adagger): the derived rule, M > 0 with a finite inverse (and a finite
 *     A^dagger when with_adagger: the controllers use it); logs the broken rule, returns 1 if broken, else 0.
 */
#ifndef GEOSMC_ROTOR_H
#define GEOSMC_ROTOR_H
#include <math.h>
#include "model.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline double so2_angle(double c, double s) {
    return (s == 0.0 && c < 0.0) ? M_PI : atan2(s, c);
}

typedef struct { double I, Iinv, A, Ad, M; } RotorInertia;

static inline RotorInertia rotor_inertia(double J, double Js) {
    RotorInertia r;
    double I = J + Js;
    r.I = I;
    r.Iinv = 1.0 / I;
    r.A = Js / I;
    r.Ad = I / Js;
    r.M = J * Js / I;
    return r;
}

static inline int rotor_check_inertia(ModelInstance *M, double J, double Js, int with_adagger) {
    RotorInertia r = rotor_inertia(J, Js);
    if (!(r.M > 0.0) || !isfinite(1.0 / r.M) || (with_adagger && !isfinite(r.Ad))) {
        LOG_ERROR(M, "parameters J, Js give a reduced inertia M = J Js/(J + Js) = %g that is not positive "
                  "with a finite inverse", r.M);
        return 1;
    }
    return 0;
}

#endif
