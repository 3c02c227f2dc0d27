"""The planar rotor's system kit: schema, build, both runners, the analysis hook, the built-in spec ``rotor_slew``.

Added to geosmc the way another package adds a system (``geosmc.systems`` entry point, see ``geosmc.systems.kit``):
nothing outside this folder, its FMU folders (fmu_src/{PlanarRotor, RotorSMC, AngleReference}) and its tests names it.

Tables and keys (SI units):

- ``[plant]`` ``J`` (hub inertia without the wheel's spin inertia, kg m², > 0), ``Js`` (wheel spin inertia, kg m²,
  > 0), ``tau_max`` (N m, ≥ 0, 0 = off; the controller saturates its command at it too)
- ``[controller]`` ``kind = "geometric_smc"`` (Thm 3.3 with ξ_u = log g = θ, V = 4 sin²(θ/4)): ``lambda``, ``k_s``
  (1/s, > 0)
- ``[reference]`` ``kind = "slew"`` (``angle`` rad, ``t0`` s, ``T`` s > 0; quintic rest-to-rest from 0 to angle) |
  ``"hold"`` (``theta`` rad)
- ``[initial]`` ``theta0`` (rad), ``Omega0`` (hub rate, rad/s), ``phi_dot0`` (wheel rate relative to the hub, rad/s);
  φ(0) = 0
- ``[run]`` as every system (t_end, h, h_int, backend, n_out)
"""
from __future__ import annotations

from importlib import resources

import numpy as np

from ..kit import Built, KitError
from ..kit_schema import TableSchemaKit

SPEC = "rotor_slew"
# role -> FMU model of the closed loop AngleReference → RotorSMC ⇄ PlanarRotor
ROLES = {"reference": "AngleReference", "controller": "RotorSMC", "plant": "PlanarRotor"}
INTEGRAL_FMU = "RotorISMC"  # the controller FMU of controller.kind = "integral_smc" (same ports as RotorSMC)
REFERENCE_MODES = {"slew": 1, "hold": 2}  # AngleReference's Integer parameter ``mode``


class RotorKit(TableSchemaKit):
    name = "rotor"
    title = "planar rotor with one reaction wheel, SO(2) × S¹ (the spacecraft of Section 5.1 about one axis)"
    builtin_specs = (SPEC, "rotor_almost_global")
    fmu_roles = dict(ROLES)
    kind_fmus = {"integral_smc": INTEGRAL_FMU}
    sensor_fmu = None
    shape_rate_series = "phi_dot"  # the wheel rate φ̇ (rad/s)
    shape_rate_label = "wheel"
    body_velocity_units = "rad/s"
    # result.csv: the same columns in this order on both backends, then those only one backend produces
    result_series = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "tau", "xi_e",
                     "varsigma", "theta_e", "theta", "Omega", "phi", "phi_dot", "p", "energy", "R", "theta_d",
                     "omega_d", "omega_d_dot", "R_d")
    result_series_only = {"python": ("dW_dt_theory", "xi_aux")}
    demo_specs = (SPEC,)
    constrained = False
    spec_dir = resources.files(__package__)
    default_spec = SPEC

    # -- spec schema -------------------------------------------------------------------------------------------
    def schema_tables(self) -> dict:
        """[plant], [controller] by kind, [reference] by kind and [initial] of a rotor spec, the defaults those of
        ``rotor_slew``."""
        from ...spec.fields import nonnegative, positive, real

        d = self.spec_defaults()
        plant = {"J": (positive(), d["plant"]["J"]), "Js": (positive(), d["plant"]["Js"]),
                 "tau_max": (nonnegative(), d["plant"]["tau_max"])}
        rates = {"lambda": (positive(), d["controller"]["lambda"]), "k_s": (positive(), d["controller"]["k_s"])}
        controllers = {"geometric_smc": dict(rates),
                       # the integral law (docs/integral_smc.md): k_i 1/s (None = k_s/4), integral_limit rad (0 = none)
                       "integral_smc": {**rates, "k_i": (positive(), None), "integral_limit": (nonnegative(), 0.1)}}
        references = {"slew": {"angle": (real(), d["reference"]["angle"]), "t0": (real(), d["reference"]["t0"]),
                               "T": (positive(), d["reference"]["T"])},
                      "hold": {"theta": (real(), 0.0)}}
        initial = {k: (real(), d["initial"][k]) for k in ("theta0", "Omega0", "phi_dot0")}
        return {"plant": plant, "controller": controllers, "reference": references, "initial": initial}

    # -- building ------------------------------------------------------------------------------------------------
    @staticmethod
    def plant(spec):
        """``PlanarRotor(plant.J, plant.Js)``."""
        from .plant import PlanarRotor

        return PlanarRotor(spec["plant"]["J"], spec["plant"]["Js"])

    @staticmethod
    def reference(spec):
        """``AngleSlew(angle, t0, T)`` or ``AngleHold(theta)``."""
        from .plant import AngleHold, AngleSlew

        r = spec["reference"]
        if r["kind"] == "hold":
            return AngleHold(r["theta"])
        return AngleSlew(r["angle"], r["t0"], r["T"])

    def build(self, spec) -> Built:
        """Plant ``PlanarRotor(J, Js)``, the Thm 3.3 law (eq. TckCtrl) on ``SO2LogController``, the reference, the
        initial state (g₀ = R(θ₀), φ₀ = 0, φ̇₀, p₀ = (J + J_s)Ω₀ + J_s φ̇₀) and the torque limit."""
        from ...simulate.simulator import InitialState
        from .so2 import SO2

        p, c, ini = spec["plant"], spec["controller"], spec["initial"]
        plant = self.plant(spec)
        if c["kind"] == "integral_smc":
            law = self.integral_law(spec, plant)
        else:
            law = self.build_law(plant, c, p["tau_max"])
        x0 = InitialState(SO2.exp([ini["theta0"]]), np.zeros(1), np.array([ini["phi_dot0"]], float),
                          plant.momentum(ini["Omega0"], ini["phi_dot0"]))
        return Built(plant=plant, law=law, reference=self.reference(spec), initial=x0,
                     actuator=torque_limit(p["tau_max"]))

    @staticmethod
    def integral_law(spec, plant=None):
        """The integral_smc law (geosmc.control.integral_sliding_mode) on SO2LogController; k_i absent: k_s/4."""
        from ...control import IntegralSlidingModeGains, IntegralSlidingModeTracking
        from ...control.integral_sliding_mode import default_k_i
        from .so2 import SO2LogController

        c = spec["controller"]
        k_i = default_k_i(c["k_s"]) if c.get("k_i") is None else c["k_i"]
        return IntegralSlidingModeTracking(plant or RotorKit.plant(spec), SO2LogController(),
                                           IntegralSlidingModeGains(c["lambda"], c["k_s"], k_i, c["integral_limit"],
                                                                    spec["plant"]["tau_max"]))

    def controller_info(self, spec):
        info = super().controller_info(spec)
        if spec["controller"]["kind"] == "integral_smc":
            g = self.integral_law(spec).gains
            info.update(fmu=INTEGRAL_FMU, gains=dict(info["gains"], k_i=g.k_i),
                        gain_source=dict(info["gain_source"],
                                         k_i="spec" if spec["controller"].get("k_i") is not None else "rule"))
        return info

    def build_law(self, model, gains, tau_max=0.0):
        """The Thm 3.3 law on ``model`` with SO2LogController and the spec's λ, k_s (N m torque limit ``tau_max``):
        the only place the kit constructs it (``build`` and compare)."""
        from ...control import SlidingModeGains, SlidingModeTracking
        from .so2 import SO2LogController

        return SlidingModeTracking(model, SO2LogController(), SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def fmu_chart(self, spec):
        """x = (θ, φ̇) ↔ PlanarRotor's states (θ_raw = θ, p = 0, φ = 0, φ̇); ẋ = (der θ_raw, der φ̇)."""
        return _RotorChart()

    # -- campaigns ------------------------------------------------------------------------------------------------
    @property
    def campaign_schema(self):
        from .campaign import CAMPAIGN

        return CAMPAIGN

    def campaign_sample(self, data, camp, seed, index, s):
        from .campaign import sample

        sample(data, camp, seed, index, s)

    def _make_baselines(self):
        """The geometric law and a PD on the hub angle with matched rates (geosmc.systems.rotor.pd)."""
        from .pd import RotorPD, RotorPDGains

        return {"geometric_smc": None,
                "pd": lambda S, a, b, tau_max, ctx: RotorPD(S, RotorPDGains.matched(a, b, tau_max))}

    # -- running -------------------------------------------------------------------------------------------------
    def simulate_python(self, spec, **kw):
        """The sampled-data loop at run.h with the plant integrated by RK4 at run.h_int (the FMU's scheme); the
        series of the FMU run are added (the reference θ_d, ω_d, ω̇_d, the attitude error θ_e, R_d)."""
        kw.setdefault("plant_integrator", "rk4")
        res = super().simulate_python(spec, **kw)
        ref = self.reference(spec)
        ang = np.array([ref.angles(t) for t in res.t])
        res.series.update(reference_series(ang[:, 0], ang[:, 1], ang[:, 2]))
        res.series["theta_e"] = attitude_error(res["theta"], ang[:, 0])
        res.meta.update({"system": "PlanarRotor", "scenario": spec.name})
        return res

    def simulate_fmu(self, spec, fmu_dir, **kw):
        """AngleReference → RotorSMC ⇄ PlanarRotor co-simulated at run.h (geosmc.cosim.CoSimulation), connected
        by port name (:func:`geosmc.systems.rotor.fmu.connections`), the result named as the Python run's."""
        from .fmu import simulate_fmu

        extra = set(kw) - {"sim", "n_out", "stride"}
        if extra:
            raise KitError(f"system 'rotor': simulate_fmu takes sim, n_out, stride only, got {', '.join(sorted(extra))}")
        return simulate_fmu(spec, fmu_dir, **kw)

    def cosim(self, fmu_dir, controller=None, sensor=False, loop="auto"):
        """AngleReference → RotorSMC (or ``controller``, e.g. RotorISMC) ⇄ PlanarRotor as a not yet opened
        CoSimulation, wired by port name (the rotor has no sensor FMU)."""
        from .fmu import MODELS, cosimulation

        if sensor:
            raise KitError("system 'rotor': its FMU loop has no sensor FMU")
        models = MODELS if controller is None else (MODELS[0], controller, MODELS[2])  # e.g. RotorISMC
        return cosimulation(fmu_dir, loop, models)

    def fmu_connections(self, controller=None, sensor=False) -> list:
        """The loop's connections [("Src.var", "Dst.var"), …], derived from the models' port names."""
        from .fmu import connections

        if controller not in (None, self.controller_fmu, INTEGRAL_FMU) or sensor:
            raise KitError("system 'rotor': one loop only (AngleReference → RotorSMC or RotorISMC ⇄ PlanarRotor, "
                           "no sensor)")
        return connections((ROLES["reference"], controller or self.controller_fmu, ROLES["plant"]))

    def fmu_parameters(self, spec, complete=False) -> dict:
        """The spec as the loop's FMU parameters {"Model.var": value} (instances named as their models)."""
        from .fmu import parameters

        return parameters(spec)

    def run_meta(self, spec, res) -> dict:
        """Peak torque against the limit (margin = 1 − peak/limit; None when the limit is off)."""
        tmax = spec["plant"]["tau_max"]
        peak = float(np.max(np.abs(res["tau"])))
        return {"margins": {"tau_peak_Nm": peak, "tau_limit_Nm": tmax,
                            "tau_margin": 1 - peak / tmax if tmax > 0 else None}}

    # -- analysis ------------------------------------------------------------------------------------------------
    def analysis_case(self, spec, quick: bool = True, progress: bool = False) -> dict:
        """Poles of the loop linearized at the identity (python-control) against the closed form
        (s + λ)(s + k_s) + A²/(2𝕄), and the decay rate of a simulated run (geosmc.systems.rotor.analysis)."""
        if spec["controller"]["kind"] == "integral_smc":  # with the integral state (docs/integral_smc.md)
            from ...analysis.integral_linear import jacobian
            from ..spacecraft.integral_analysis import integral_case

            law = self.integral_law(spec)
            S = law.system
            case = integral_case(law, spec.name, [float(S.A()[0, 0])], [float(S.M()[0, 0])], jacobian=jacobian,
                                 states="θ_e = log g_e, φ̇, z = ∫(ξ_e + λθ_e) dt; reference at rest, p = 0")
            case["system"] = self.name
            return case
        from .analysis import analysis_case

        return analysis_case(self, spec, quick=quick)


def torque_limit(tau_max: float):
    """The wheel motor's limit |τ| ≤ tau_max (N m; 0 = off) as the simulator's actuator, or None when off."""
    if not tau_max > 0:
        return None

    def act(tau, phi_dot):
        return np.clip(np.asarray(tau, float), -tau_max, tau_max)

    return act


def reference_series(theta_d, omega_d, omega_d_dot) -> dict:
    """The reference's series (rad, rad/s, rad/s²) and R_d (row-major 3×3 about e_z), as both runners write them."""
    from .plant import rotation_z
    from .so2 import rotation

    theta_d = np.asarray(theta_d, float)
    return {"theta_d": theta_d, "omega_d": np.asarray(omega_d, float), "omega_d_dot": np.asarray(omega_d_dot, float),
            "R_d": np.array([rotation_z(rotation(t)).reshape(9) for t in theta_d])}


def attitude_error(theta, theta_d) -> np.ndarray:
    """θ_e = log(R(θ_d)ᵀR(θ)) ∈ (−π, π] (rad) of each sample."""
    from .so2 import SO2, rotation

    return np.array([SO2.angle(rotation(d).T @ rotation(t)) for t, d in zip(theta, theta_d)])


class _RotorChart:
    dim = 2

    @staticmethod
    def reference_inputs():
        return {"theta_d": 0.0, "omega_d": 0.0, "omega_d_dot": 0.0}

    @staticmethod
    def states(x):
        return {"theta_raw": float(x[0]), "p": 0.0, "phi": 0.0, "phi_dot": float(x[1])}

    @staticmethod
    def rates(x, d):
        return np.array([d["theta_raw"], d["phi_dot"]])


KIT = RotorKit()
