/* PlanarRotor -- planar rotor with one reaction wheel (reduced form on
 * SO(2) x S^1; the spacecraft of Section 5.1 about one axis).
 *
 *   L = 1/2 J theta_dot^2 + 1/2 Js (theta_dot + phi_dot)^2
 *   I = J + Js, A = Js/I, M = J Js/I           (locked inertia, connection, reduced inertia)
 *   Omega = theta_dot = -A phi_dot + p/I         (eq. xi)
 *   p_dot = 0                                   (eq. pp: SO(2) is abelian, ad* = 0)
 *   M phi_ddot = tau_eff                        (eq. ShapeDyn: h = -2 A p_dot = 0, no Christoffel symbols)
 *   tau_eff = clip(tau, -tau_max, tau_max) when tau_max > 0, else tau
 *
 * Continuous states (ME and CS): theta_raw (the hub angle, not wrapped), phi, phi_dot, p; the output theta is
 * theta_raw wrapped to (-pi, pi] (atan2(sin, cos), +pi on the cut locus), the principal log of
 * geosmc.systems.rotor.so2.  Initial values: theta_raw = theta0, phi = 0, phi_dot = phi_dot0,
 * p = I Omega0 + Js phi_dot0.  The same arithmetic as geosmc.systems.rotor.plant.PlanarRotor.
 */
#include <math.h>
#include "model.h"
#include "rotor.h"
#include "rules.h"

#define AUX_I    0
#define AUX_IINV 1
#define AUX_A    2
#define AUX_M    3

int model_check_parameters(ModelInstance *M) {
    static const unsigned vr[] = {VR_J, VR_Js, VR_h_int};
    int bad = check_positive_params(M, vr, sizeof vr / sizeof vr[0]);
    bad |= check_tau_max(M);
    /* derived: M = J Js/(J + Js) > 0 and finite (the ranges bound it; checked all the same) */
    if (!bad) bad = rotor_check_inertia(M, M->r[VR_J], M->r[VR_Js], 0);
    return bad;
}

void model_initialize(ModelInstance *M) {
    double Js = M->r[VR_Js];
    RotorInertia r = rotor_inertia(M->r[VR_J], Js);
    M->aux[AUX_I] = r.I;
    M->aux[AUX_IINV] = r.Iinv;
    M->aux[AUX_A] = r.A;
    M->aux[AUX_M] = r.M;
    M->r[VR_theta_raw] = M->r[VR_theta0];
    M->r[VR_phi] = 0.0;
    M->r[VR_phi_dot] = M->r[VR_phi_dot0];
    M->r[VR_p] = r.I * M->r[VR_Omega0] + Js * M->r[VR_phi_dot0];
}

int model_evaluate(ModelInstance *M) {
    double J = M->r[VR_J], Js = M->r[VR_Js], tmax = M->r[VR_tau_max];
    double A = M->aux[AUX_A], Iinv = M->aux[AUX_IINV], Mm = M->aux[AUX_M];
    double pd = M->r[VR_phi_dot], p = M->r[VR_p], t = clip_sym(M->r[VR_tau], tmax);
    double Om = -A * pd + Iinv * p;
    M->r[VR_der_theta_raw] = Om;
    M->r[VR_der_phi] = pd;
    M->r[VR_der_phi_dot] = t / Mm;
    M->r[VR_der_p] = 0.0;
    M->r[VR_theta] = so2_angle(cos(M->r[VR_theta_raw]), sin(M->r[VR_theta_raw]));   /* wrapped, SO2.log */
    M->r[VR_Omega] = Om;
    M->r[VR_tau_eff] = t;
    M->r[VR_energy] = 0.5 * J * Om * Om + 0.5 * Js * (Om + pd) * (Om + pd);
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
