"""The closed loops as python-control systems: plant, controller and reference as separate, named
``control.NonlinearIOSystem``s with labelled signals, joined by ``control.interconnect``.

Gains are ``params`` of the controller (``lambda``, ``k_s`` and the kinematic controller's constants), read at every
evaluation, so ``control.linearize(loop, x0, u0, params={"lambda": 0.5})`` or ``control.input_output_response(...,
params=...)`` use them. A user can put an actuator model, a sensor filter or a delay between the blocks (rename the
controller's output with ``tau_name``) and linearize again.

Signals (SI units):

spacecraft  plant ``spacecraft``: states q[0..2] (rotation vector of R, rad), phi_dot[0..2] (wheel rates, rad/s);
            input tau[0..2] (wheel motor torques, N m); outputs q[i], Omega[i] (body rate, rad/s), phi_dot[i].
            Zero total angular momentum (p ≡ 0, so Ω = −Aφ̇): the setting of the paper's rest-to-rest examples.
            reference ``attitude_reference``: outputs q_d[i], Omega_d[i], Omega_d_dot[i] (hold at I by default).
            controller ``smc``: inputs q[i], phi_dot[i], q_d[i], Omega_d[i], Omega_d_dot[i];
            outputs tau[i], W, V_G, pose_error_fro (‖I − R_e‖_F).
unicycle    plant ``unicycle`` in error coordinates: states z[0..2] = log(g_d⁻¹g)^∨ (m, m, rad), sigma_dot[0..1]
            (wheel rates, rad/s); inputs tau[0..1] (N m), xi_d[0..2] (ν_d m/s, 0, ω_d rad/s);
            outputs z[i], sigma_dot[i], pose_error_fro (‖I₃ − g_e‖_F). ż = H(z)(ξ − Ad_{g_e⁻¹}ξ_d), ξ = −𝔸σ̇,
            σ̈ = 𝕄̄⁻¹τ (eqs. KinRM, DynRM: the error dynamics are exact, g_d enters only through ξ_d).
            reference ``planar_reference``: outputs xi_d[i], xi_d_dot[i] (constant or from a reference object).
            controller ``smc``: inputs z[i], sigma_dot[i], xi_d[i], xi_d_dot[i]; outputs tau[i], W, V_G.

``linearize`` refuses (``NotLinearizableError``) a loop whose vector field has no Jacobian at the point, as the
paper's unicycle controller at the identity, instead of returning the 1/eps² entries of a finite difference.
"""
from __future__ import annotations

import numpy as np
import control

from geosmc.control import Reference, SlidingModeGains, SlidingModeTracking
from geosmc.kinematic import SE2_KINDS, SO3LogController
from geosmc.lie import SE2, SO3

from .linear import directional_differentiability, poles_and_damping

__all__ = ["spacecraft_plant", "attitude_reference", "spacecraft_controller", "spacecraft_loop", "unicycle_plant",
           "planar_reference", "unicycle_controller", "unicycle_loop", "unicycle_equilibrium",
           "NotLinearizableError", "linearize", "loop_poles", "loop_from_spec"]


def _vec(name, n):
    return [f"{name}[{i}]" for i in range(n)]


# ---------------------------------------------------------------------------------------------------------------
# spacecraft
def spacecraft_plant(sc, name: str = "spacecraft") -> control.NonlinearIOSystem:
    """The rigid spacecraft with three wheels (Section 5.1) with p ≡ 0: q̇ = J_r⁻¹(q)Ω, Ω = −Aφ̇, 𝕄φ̈ = τ.

    Parameters
    ----------
    sc : Spacecraft
        The plant.
    name : str, optional
        The system's name (default ``"spacecraft"``).

    Returns
    -------
    control.NonlinearIOSystem
        States ``q[i]`` (rad), ``phi_dot[i]`` (rad/s); input ``tau[i]`` (N m); outputs ``q[i]``, ``Omega[i]``,
        ``phi_dot[i]``.
    """
    p0 = np.zeros(3)

    def upd(t, x, u, params):
        q, phid = x[:3], x[3:6]
        Om = sc.body_velocity(None, phid, p0)
        return np.concatenate([SO3.right_jacobian_inv(q) @ Om, sc.shape_acceleration(None, phid, Om, p0, u[:3])])

    def out(t, x, u, params):
        return np.concatenate([x[:3], sc.body_velocity(None, x[3:6], p0), x[3:6]])

    return control.nlsys(upd, out, states=_vec("q", 3) + _vec("phi_dot", 3), inputs=_vec("tau", 3),
                         outputs=_vec("q", 3) + _vec("Omega", 3) + _vec("phi_dot", 3), name=name)


def attitude_reference(reference=None, name: str = "attitude_reference") -> control.NonlinearIOSystem:
    """The attitude reference as a static system: outputs q_d = log(R_d)^∨, Ω_d, Ω̇_d.

    Parameters
    ----------
    reference : callable, optional
        t → :class:`geosmc.control.Reference` (None: hold at the identity).
    name : str, optional
        The system's name (default ``"attitude_reference"``).

    Returns
    -------
    control.NonlinearIOSystem
    """

    def out(t, x, u, params):
        if reference is None:
            return np.zeros(9)
        r = reference(t)
        return np.concatenate([SO3.log(r.g_d), r.xi_d, r.xi_d_dot])

    return control.nlsys(None, out, inputs=0, outputs=_vec("q_d", 3) + _vec("Omega_d", 3) + _vec("Omega_d_dot", 3),
                         name=name)


def spacecraft_controller(sc, lambda_: float = 0.01, k_s: float = 0.02, *, tau_name: str = "tau",
                          name: str = "smc") -> control.NonlinearIOSystem:
    """The Thm 3.3 law with the SO(3) logarithmic kinematic controller; params ``lambda`` and ``k_s`` (1/s).

    Parameters
    ----------
    sc : Spacecraft
        The law's model of the plant.
    lambda_ : float, optional
        λ, 1/s (the param ``lambda``).
    k_s : float, optional
        k_s, 1/s (the param ``k_s``).
    tau_name : str, optional
        Name of the torque output signals (``tau_cmd`` to insert an actuator).
    name : str, optional
        The system's name (default ``"smc"``).

    Returns
    -------
    control.NonlinearIOSystem
        Outputs ``<tau_name>[i]`` (N m), ``W``, ``V_G``, ``pose_error_fro``.
    """
    kin = SO3LogController()
    p0 = np.zeros(3)

    def out(t, x, u, params):
        law = SlidingModeTracking(sc, kin, SlidingModeGains(params["lambda"], params["k_s"]))
        R, phid = SO3.exp(u[:3]), u[3:6]
        ref = Reference(SO3.exp(u[6:9]), u[9:12], u[12:15])
        tau, d = law.evaluate(R, np.zeros(3), phid, p0, ref, check=False)
        return np.concatenate([tau, [d["W"], d["V_G"], d["pose_error_fro"]]])

    return control.nlsys(None, out, inputs=_vec("q", 3) + _vec("phi_dot", 3) + _vec("q_d", 3) + _vec("Omega_d", 3)
                         + _vec("Omega_d_dot", 3), outputs=_vec(tau_name, 3) + ["W", "V_G", "pose_error_fro"],
                         params={"lambda": float(lambda_), "k_s": float(k_s)}, name=name)


def spacecraft_loop(sc, lambda_: float = 0.01, k_s: float = 0.02, *, reference=None, extra=(),
                    tau_name: str = "tau", name: str = "spacecraft_loop", inplist=(), outlist=None):
    """The spacecraft's closed loop: plant + controller + reference (+ ``extra`` systems), connected by signal name.

    Parameters
    ----------
    sc : Spacecraft
        The plant (and the law's model).
    lambda_, k_s : float, optional
        The law's gains, 1/s (params ``lambda``, ``k_s`` of the loop).
    reference : callable, optional
        t → Reference (None: hold at the identity).
    extra : sequence of control.InputOutputSystem, optional
        More systems, e.g. an actuator from ``tau_name`` to ``tau``.
    tau_name : str, optional
        The controller's torque output name.
    name : str, optional
        The loop's name.
    inplist : sequence of str, optional
        External inputs of the loop.
    outlist : sequence of str, optional
        Outputs (default: ``q[i]``, ``Omega[i]``, ``phi_dot[i]``, ``tau[i]``, ``W``, ``pose_error_fro``).

    Returns
    -------
    control.InterconnectedSystem
    """
    syss = [spacecraft_plant(sc), spacecraft_controller(sc, lambda_, k_s, tau_name=tau_name),
            attitude_reference(reference), *extra]
    outlist = list(outlist) if outlist is not None else (_vec("q", 3) + _vec("Omega", 3) + _vec("phi_dot", 3)
                                                         + _vec("tau", 3) + ["W", "pose_error_fro"])
    return control.interconnect(syss, inplist=list(inplist), outlist=outlist, inputs=list(inplist) or None,
                                outputs=outlist, name=name, check_unused=False)


# ---------------------------------------------------------------------------------------------------------------
# unicycle
def unicycle_plant(uni, name: str = "unicycle") -> control.NonlinearIOSystem:
    """The unicycle (Section 5.2) in error coordinates z = log(g_d⁻¹g)^∨ with the reference velocity as input.

    Parameters
    ----------
    uni : Unicycle
        The plant.
    name : str, optional
        The system's name (default ``"unicycle"``).

    Returns
    -------
    control.NonlinearIOSystem
        States ``z[i]``, ``sigma_dot[i]`` (rad/s); inputs ``tau[i]`` (N m), ``xi_d[i]``; outputs the states and
        ``pose_error_fro``.
    """

    def upd(t, x, u, params):
        z, sd = x[:3], x[3:5]
        xi = uni.body_velocity(None, sd, np.zeros(0))
        g_e = SE2.exp(z)
        xi_e = xi - SE2.adjoint(SE2.inverse(g_e)) @ u[2:5]
        return np.concatenate([SE2.H(z) @ xi_e, np.linalg.solve(uni.M(), u[:2])])

    def out(t, x, u, params):
        g_e = SE2.exp(x[:3])
        return np.concatenate([x[:5], [np.linalg.norm(np.eye(3) - g_e)]])

    return control.nlsys(upd, out, states=_vec("z", 3) + _vec("sigma_dot", 2), inputs=_vec("tau", 2) + _vec("xi_d", 3),
                         outputs=_vec("z", 3) + _vec("sigma_dot", 2) + ["pose_error_fro"], name=name)


def planar_reference(reference=None, xi_d=(0.1, 0.0, 0.0), name: str = "planar_reference"):
    """The planar reference as a static system: outputs ξ_d, ξ̇_d.

    Parameters
    ----------
    reference : callable, optional
        t → Reference; None: the constant ``xi_d`` (ξ̇_d = 0).
    xi_d : tuple of 3 float, optional
        The constant body velocity (ν m/s, 0, ω rad/s) when ``reference`` is None.
    name : str, optional
        The system's name (default ``"planar_reference"``).

    Returns
    -------
    control.NonlinearIOSystem
    """
    xi_c = np.asarray(xi_d, float)

    def out(t, x, u, params):
        if reference is None:
            return np.concatenate([xi_c, np.zeros(3)])
        r = reference(t)
        return np.concatenate([r.xi_d, r.xi_d_dot])

    return control.nlsys(None, out, inputs=0, outputs=_vec("xi_d", 3) + _vec("xi_d_dot", 3), name=name)


def unicycle_controller(uni, lambda_: float = 1.5, k_s: float = 2.2, *, kind: str = "paper", kin_params=None,
                        tau_name: str = "tau", name: str = "smc") -> control.NonlinearIOSystem:
    """The Thm 4.2 law with the SE(2) kinematic controller ``kind`` (geosmc.kinematic.SE2_KINDS).

    Its params: ``lambda``, ``k_s`` and the kinematic controller's constructor arguments (paper: k_b, k_1, k_2;
    smooth_smc: k_1, k_2, k_12, c_nu, c_omega).

    Parameters
    ----------
    uni : Unicycle
        The law's model of the plant.
    lambda_, k_s : float, optional
        The law's gains, 1/s.
    kind : str, optional
        ``"paper"`` (SE2LogController) or ``"smooth_smc"`` (SE2SmoothController).
    kin_params : dict, optional
        Constructor arguments of the kinematic controller.
    tau_name : str, optional
        Name of the torque outputs.
    name : str, optional
        The system's name (default ``"smc"``).

    Returns
    -------
    control.NonlinearIOSystem
    """
    cls = SE2_KINDS[kind]
    kin0 = cls(**(kin_params or {}))
    knames = [k for k in ("k_b", "k_1", "k_2", "k_12", "c_nu", "c_omega") if hasattr(kin0, k)]
    defaults = {"lambda": float(lambda_), "k_s": float(k_s), **{k: float(getattr(kin0, k)) for k in knames}}
    cache = {}

    def law_for(params):
        key = tuple(float(params[k]) for k in ["lambda", "k_s", *knames])
        if key not in cache:
            kin = cls(**{k: params[k] for k in knames})
            cache.clear()
            cache[key] = SlidingModeTracking(uni, kin, SlidingModeGains(params["lambda"], params["k_s"]))
        return cache[key]

    def out(t, x, u, params):
        law = law_for(params)
        ref = Reference(np.eye(3), u[5:8], u[8:11])
        tau, d = law.evaluate(SE2.exp(u[:3]), np.zeros(2), u[3:5], np.zeros(0), ref, check=False)
        return np.concatenate([tau, [d["W"], d["V_G"]]])

    return control.nlsys(None, out, inputs=_vec("z", 3) + _vec("sigma_dot", 2) + _vec("xi_d", 3) + _vec("xi_d_dot", 3),
                         outputs=_vec(tau_name, 2) + ["W", "V_G"], params=defaults, name=name)


def unicycle_loop(uni, lambda_: float = 1.5, k_s: float = 2.2, *, kind: str = "paper", kin_params=None,
                  reference=None, xi_d=(0.1, 0.0, 0.0), extra=(), tau_name: str = "tau",
                  name: str = "unicycle_loop", inplist=(), outlist=None):
    """The unicycle's closed loop: plant + controller + reference (+ ``extra``), connected by signal name.

    Parameters
    ----------
    uni : Unicycle
        The plant (and the law's model).
    lambda_, k_s : float, optional
        The law's gains, 1/s.
    kind : str, optional
        The kinematic controller (see :func:`unicycle_controller`).
    kin_params : dict, optional
        Its constructor arguments.
    reference : callable, optional
        t → Reference (None: the constant ``xi_d``).
    xi_d : tuple of 3 float, optional
        The constant reference velocity.
    extra : sequence of control.InputOutputSystem, optional
        More systems (e.g. an actuator).
    tau_name : str, optional
        The controller's torque output name.
    name : str, optional
        The loop's name.
    inplist : sequence of str, optional
        External inputs.
    outlist : sequence of str, optional
        Outputs (default: ``z[i]``, ``sigma_dot[i]``, ``tau[i]``, ``W``, ``pose_error_fro``).

    Returns
    -------
    control.InterconnectedSystem
    """
    syss = [unicycle_plant(uni), unicycle_controller(uni, lambda_, k_s, kind=kind, kin_params=kin_params,
                                                     tau_name=tau_name),
            planar_reference(reference, xi_d), *extra]
    outlist = list(outlist) if outlist is not None else (_vec("z", 3) + _vec("sigma_dot", 2) + _vec("tau", 2)
                                                         + ["W", "pose_error_fro"])
    return control.interconnect(syss, inplist=list(inplist), outlist=outlist, inputs=list(inplist) or None,
                                outputs=outlist, name=name, check_unused=False)


def unicycle_equilibrium(uni, xi_d=(0.1, 0.0, 0.0)) -> np.ndarray:
    """The loop state at zero tracking error: z = 0, σ̇ = −𝔸†ξ_d (ξ = ξ_d).

    Parameters
    ----------
    uni : Unicycle
        The plant.
    xi_d : tuple of 3 float, optional
        The reference body velocity (m/s, 0, rad/s).

    Returns
    -------
    ndarray, shape (5,)
    """
    return np.concatenate([np.zeros(3), -uni.A_dagger() @ np.asarray(xi_d, float)])


# ---------------------------------------------------------------------------------------------------------------
class NotLinearizableError(ValueError):
    """The loop's vector field has no Jacobian at the requested point.

    Parameters
    ----------
    msg : str
        What failed (the components without a linear part).
    verdict : dict
        The directional differentiability test (kept as ``self.verdict``).
    """

    def __init__(self, msg, verdict):
        super().__init__(msg)
        self.verdict = verdict


def linearize(sys, x0=None, u0=None, params=None, *, check: bool = True) -> control.StateSpace:
    """``control.linearize`` at (x0, u0) with ``params``, after a directional test that the vector field is
    differentiable there.

    Parameters
    ----------
    sys : control.InputOutputSystem
        The loop.
    x0 : array_like, optional
        The state (default 0; the extra states of inserted blocks default to 0).
    u0 : array_like, optional
        The input (default 0).
    params : dict, optional
        Parameter values (e.g. ``{"lambda": 0.2, "T_a": 0.5}``).
    check : bool, optional
        Run the differentiability test first.

    Returns
    -------
    control.StateSpace

    Raises
    ------
    NotLinearizableError
        The vector field has no Jacobian at x0.
    """
    x0 = np.zeros(sys.nstates) if x0 is None else np.asarray(x0, float)
    u0 = np.zeros(sys.ninputs) if u0 is None else np.asarray(u0, float)
    if check:
        f = lambda x: np.asarray(sys.dynamics(0.0, x, u0, params=params), float)
        v = directional_differentiability(f, x0, eps_list=(1e-3, 1e-4, 1e-5), n_dirs=12)
        if not v["differentiable"]:
            bad = [sys.state_labels[i] for i in v["components_without_jacobian"]]
            raise NotLinearizableError(
                f"{sys.name}: no Jacobian at x0 (continuous: {v['continuous']}; the rates of {bad} have no "
                f"linear part: continuity defect {v['continuity_defect'][-1]:.3g} at eps = {v['eps'][-1]:g})", v)
    return control.linearize(sys, x0, u0, params=params)


def loop_poles(sys, x0=None, u0=None, params=None) -> dict:
    """Poles, damping and −max Re λ of the loop's linearization (see :func:`linearize`).

    Parameters
    ----------
    sys : control.InputOutputSystem
        The loop.
    x0, u0 : array_like, optional
        The point (default 0).
    params : dict, optional
        Parameter values.

    Returns
    -------
    dict
        ``ss`` (the StateSpace), ``poles`` (1/s), ``wn``, ``zeta``, ``measured_rate`` (1/s).

    Raises
    ------
    NotLinearizableError
        The vector field has no Jacobian at the point.
    """
    ss = linearize(sys, x0, u0, params)
    pdp = poles_and_damping(ss)
    return {"ss": ss, "poles": pdp["poles"], "wn": pdp["wn"], "zeta": pdp["zeta"],
            "measured_rate": pdp["measured_rate"]}


def loop_from_spec(spec, **kw):
    """The python-control loop of a resolved spec (its plant and gains), with the point to linearize at.

    Spacecraft: hold reference at the identity; unicycle: constant ξ_d = (ν, 0, ω) with ν = 0.1 m/s, ω = 0 unless
    given in ``kw`` as ``xi_d``.

    Parameters
    ----------
    spec : Spec
        A resolved spec.
    **kw
        Passed to the kit's ``iosys_loop``.

    Returns
    -------
    tuple
        (loop, x0).

    Raises
    ------
    KitError
        The spec's system has no python-control loop.
    """
    from geosmc.systems import kit

    return kit.get(spec.kind).iosys_loop(spec, **kw)  # the kit's named-signal loop (KitError if it has none)
