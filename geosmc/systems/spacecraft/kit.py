"""The spacecraft's system kit: spec schema and spec → run translations live in ``geosmc.spec.spacecraft`` (the
schema module of this kit), the plant in ``plant``, the FMUs in fmu_src/{AttitudeReference, SpacecraftSMC,
Spacecraft3RW, AttitudeSensor}."""
from __future__ import annotations

from ..kit import Built, FolderCampaign
from ..kit_schema import ModuleSchemaKit


class SpacecraftKit(FolderCampaign, ModuleSchemaKit):
    name = "spacecraft"
    title = "rigid spacecraft with three reaction wheels, SO(3) × T³ (Section 5.1)"
    builtin_specs = ("spacecraft_slew", "spacecraft_track", "spacecraft_almost_global", "spacecraft_robust")
    fmu_roles = {"reference": "AttitudeReference", "controller": "SpacecraftSMC", "plant": "Spacecraft3RW"}
    kind_fmus = {"integral_smc": "SpacecraftISMC"}  # schema.INTEGRAL_FMU
    moved = {"geosmc.systems": "geosmc.systems.spacecraft",
             "geosmc.cosim": "geosmc.systems.spacecraft.fmu", "geosmc.cosim.scenarios": "geosmc.systems.spacecraft.fmu",
             "geosmc.scenarios.twins": "geosmc.systems.spacecraft.twin",
             "geosmc.scenarios": "geosmc.systems.spacecraft.scenario",
             "geosmc.scenarios.spacecraft": "geosmc.systems.spacecraft.scenario",
             "geosmc.spec.spacecraft": "geosmc.systems.spacecraft.schema",
             # the baseline laws and their gain rule, once in geosmc.baselines (the old submodule paths are aliases)
             "geosmc.baselines": ("geosmc.systems.spacecraft.mrp_feedback", "geosmc.systems.spacecraft.quaternion_smc"),
             "geosmc.baselines.mrp_feedback": "geosmc.systems.spacecraft.mrp_feedback",
             "geosmc.baselines.quaternion_smc": "geosmc.systems.spacecraft.quaternion_smc",
             "geosmc.baselines.gains": "geosmc.systems.spacecraft.gain_rule",
             "geosmc.baselines.linear": "geosmc.systems.spacecraft.linear"}
    result_series = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "tau", "xi_e", "R",
                     "Omega", "phi", "phi_dot", "p", "h_inertial", "pose_error_fro_measured", "xi_e_norm_measured")
    result_series_only = {
        # the controller FMU's attitude error angle, the plant FMU's quaternion state, the reference FMU's outputs
        "fmu": ("attitude_error", "q", "R_d", "Omega_d", "Omega_d_dot"),
        # the Python law's diagnostics and the simulator's kinetic energy
        "python": ("dW_dt_theory", "varsigma", "xi_aux", "energy"),
    }
    sensor_fmu = "AttitudeSensor"
    constrained = False
    demo_specs = ("spacecraft_slew", "spacecraft_track")
    campaign_metric_names = ("final_angle", "wheel_limit_time")
    model_keys = ("J",)
    rule_plant_keys = ("J", "Js", "tau_max")
    campaign_metric_labels = {"final_angle": "final error angle (rad)",
                              "wheel_limit_time": "time at the wheel-speed limit (s)"}
    shape_rate_series = "phi_dot"
    shape_rate_label = "wheel"
    body_velocity_units = "rad/s"
    modes = {"slew": "spacecraft_slew", "track": "spacecraft_track"}

    def keep_on_kind_change(self, table):
        return ("lambda", "k_s", "J") if table == "controller" else ()

    def build(self, spec) -> Built:
        """Plant ``Spacecraft(J, Js)``, the law (geometric SMC on SO3LogController, or the spec's baseline), the
        reference, the initial state and the wheels' limits."""
        from ...route import baselines

        S = self._schema()
        plant = S.system(spec)
        c = spec["controller"]
        if baselines.is_baseline(c["kind"]):
            law = baselines.controller_law(spec)[0]
        elif c["kind"] == "integral_smc":
            law = S.integral_law(spec, S.controller_model(spec) or plant)
        else:
            model = S.controller_model(spec) or plant
            law = self.build_law(model, c, spec["plant"]["tau_max"])
        return Built(plant=plant, law=law, reference=S.reference(spec), initial=S.initial_state(spec, plant),
                     actuator=S.actuator(spec))

    def controller_model(self, spec):
        return self._schema().controller_model(spec)

    def _make_baselines(self):
        from . import gain_rule as _rule
        from .mrp_feedback import MRPFeedback
        from .quaternion_smc import QuaternionSlidingMode

        return {
            "geometric_smc": None,
            "mrp_pd": lambda S, a, b, tau_max, ctx: MRPFeedback(S, _rule.mrp_gains(S.J, a, b, tau_max)),
            "mrp_pid": lambda S, a, b, tau_max, ctx: MRPFeedback(S, _rule.mrp_pid_gains(S.J, a, b, tau_max)),
            "quaternion_smc": lambda S, a, b, tau_max, ctx: QuaternionSlidingMode(
                S, _rule.quaternion_smc_gains(S.J, a, b, tau_max)),
            # the integral law with the spec's own λ, k_s (not a matched rate) and its defaults k_i = k_s/4,
            # integral_limit = schema.INTEGRAL_KEYS' (docs/integral_smc.md)
            "integral_smc": self.own_gains(lambda S, a, b, tau_max, ctx: _integral_smc(S, ctx["geometric"], tau_max)),
        }

    def robustness_kwargs(self, plant, model, h, **inputs):
        from .twin import spacecraft_robustness

        return spacecraft_robustness(plant, model, h, **inputs)

    def actuator_of(self, tau_max, phi_dot_max=0.0):
        from .plant import wheel_actuator

        return wheel_actuator(tau_max, phi_dot_max)

    def build_law(self, model, gains, tau_max=0.0):
        """The Thm 3.3 law (eq. TckCtrl) on SO3LogController with ``gains`` λ, k_s (1/s) and the torque limit
        ``tau_max`` (N m): the only place the kit constructs it (``build``, the twin, the continuous run, compare)."""
        from ...control import SlidingModeGains, SlidingModeTracking
        from ...kinematic import SO3LogController

        return SlidingModeTracking(model, SO3LogController(), SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def compare_law(self, model, geometric, tau_max, scenario):
        """The rule's α, β from the geometric law's local rates (``gain_rule.spacecraft_budget``)."""
        from . import gain_rule as rule

        geo = self.build_law(model, geometric, tau_max)
        alpha, beta = rule.spacecraft_budget(geo)
        return geo, alpha, beta, {"geometric": dict(geometric)}

    @property
    def matching_rule(self):
        from .gain_rule import RULE

        return RULE

    def linear_field(self, law, nu):
        """Every law on SO(3) (the spacecraft's chart: ``linear``)."""
        from ...lie import SO3

        if law.system.group is not SO3:
            return None
        from .linear import field

        return field(law)

    def simulate_continuous(self, spec):
        from ..kit import KitError
        from .scenario import continuous

        kind = spec["controller"]["kind"]
        if kind == "integral_smc":
            raise KitError("--sample-time 0 (continuous law): integral_smc's integral z is a sampled-data state "
                           "advanced once per run.h (as in its FMU); run it with run.h > 0")
        if kind != "geometric_smc":  # the continuous runner is the geometric law's; never run it in a baseline's name
            raise KitError(f"--sample-time 0 (continuous law): runs the geometric law (controller.kind = "
                           f"\"geometric_smc\"); controller.kind = {kind!r} runs sampled-data only: run it with "
                           f"run.h > 0")
        return continuous(spec)

    def controller_info(self, spec):
        if spec["controller"]["kind"] == "integral_smc":
            S = self._schema()
            g, src = S.integral_gains(spec)
            gains = {"lambda": g.lambda_, "k_s": g.k_s, "k_i": g.k_i, "integral_limit": g.integral_limit,
                     "tau_max": g.tau_max}
            if spec["controller"].get("J") is not None:
                gains["J"], src = spec["controller"]["J"], dict(src, J="spec")
            return {"kind": "integral_smc", "fmu": S.INTEGRAL_FMU, "gains": gains, "gain_source": src,
                    "rule": {"k_i": "k_s/4 when absent (critically damped PI reaching law)"}}
        return super().controller_info(spec)

    def run_meta(self, spec, res):
        return {"margins": self._schema().margins(spec, res)}

    def analysis_case(self, spec, quick=True, progress=False):
        """The closed loop linearized at the identity (geosmc.analysis.cases.analyze_spacecraft)."""
        import numpy as np

        from ...analysis.cases import analyze_spacecraft

        p, c = spec["plant"], spec["controller"]
        if c["kind"] == "integral_smc":  # the loop with the integral state (docs/integral_smc.md)
            from .integral_analysis import spacecraft_integral_case

            return spacecraft_integral_case(spec)
        return analyze_spacecraft(np.asarray(p["J"]), np.asarray(p["Js"]), lambda_=c["lambda"], k_s=c["k_s"],
                                  label=spec.name)

    # -- compare's FMU backend (geosmc.compare.fmu_backend) -------------------------------------------------------
    def controller_fmu_of(self, law):
        """(controller FMU, parameters) implementing ``law`` with the same gains."""
        import numpy as np

        from ...control import IntegralSlidingModeTracking, SlidingModeTracking
        from .mrp_feedback import MRPFeedback
        from .quaternion_smc import QuaternionSlidingMode

        if isinstance(law, IntegralSlidingModeTracking):
            return self._schema().integral_fmu_parameters(law)
        S = law.system  # the controller's model of the plant
        base = {"J": S.J.reshape(9), "Js": list(S.Js), "tau_max": law.gains.tau_max}
        if isinstance(law, SlidingModeTracking):
            return "SpacecraftSMC", dict(base, **{"lambda": law.gains.lambda_, "k_s": law.gains.k_s})
        if isinstance(law, MRPFeedback):
            par = dict(base, K=law.gains.K, P=law.gains.P.reshape(9))
            if np.any(law.gains.K_I):  # the integral term: a discrete state advanced in the FMU's doStep
                par.update(K_I=law.gains.K_I.reshape(9), integral_limit=law.gains.integral_limit)
            return "SpacecraftMRPFeedback", par
        if isinstance(law, QuaternionSlidingMode):
            g = law.gains
            return "SpacecraftQuaternionSMC", dict(base, k=g.k, G=g.G, epsilon=g.epsilon)
        raise ValueError(f"fmu backend: no controller FMU for {type(law).__name__} on {self.name}")

    # -- the FMU loop ---------------------------------------------------------------------------------------------
    sensor_keys = ("attitude_noise", "rate_noise")

    def fmu_connections(self, controller=None, sensor=False):
        from .fmu import spacecraft_connections

        return spacecraft_connections(controller or self.controller_fmu, sensor)

    def fmu_parameters(self, spec, complete=False):
        """The map spacecraft_fmu builds: a baseline controller.kind's controller FMU, or integral_smc's
        SpacecraftISMC, in SpacecraftSMC's place (the FMU backend's map)."""
        from ...cosim.loops import swap_controller
        from .fmu import spacecraft_parameters
        from .problem import SpacecraftProblem

        S = self._schema()
        P = spacecraft_parameters(spec["run"]["h"], problem=SpacecraftProblem.from_spec(spec))
        if spec["controller"]["kind"] == "integral_smc":
            return swap_controller(P, "SpacecraftSMC", S.integral_fmu_parameters(S.integral_law(spec)))[1]
        return self.baseline_parameters(P, spec)

    def cosim(self, fmu_dir, controller=None, sensor=False, loop="auto"):
        from .fmu import spacecraft_cosim

        return spacecraft_cosim(fmu_dir, loop, sensor=sensor, **({"controller": controller} if controller else {}))

    def figures(self, res, out, name, reference=None):
        """wheel_speeds.png (against plant.phi_dot_max) and attitude_error.png (log(R_dᵀR) per body axis)."""
        from ...scenarios import plots

        limit = res.meta.get("spec", {}).get("plant", {}).get("phi_dot_max")
        plots.wheel_speeds(res, out / "wheel_speeds.png", limit, title=name)
        plots.attitude_error_axes(res, out / "attitude_error.png", title=name)

    # -- the named-signal python-control loop (geosmc.analysis.iosys.loop_from_spec) ------------------------------
    def iosys_loop(self, spec, **kw):
        """(spacecraft_loop of the spec's plant and gains, its equilibrium): hold reference at the identity."""
        import numpy as np

        from ...analysis.iosys import spacecraft_loop
        from .plant import Spacecraft

        c, p = spec["controller"], spec["plant"]
        loop = spacecraft_loop(Spacecraft(np.asarray(p["J"], float), np.asarray(p["Js"], float)), c["lambda"],
                               c["k_s"], **kw)
        return loop, np.zeros(loop.nstates)

    def fmu_chart(self, spec):
        return _SpacecraftChart()


def _integral_smc(S, geometric: dict, tau_max: float):
    """compare's integral_smc on the model ``S``: the geometric law's λ, k_s, k_i = k_s/4, the default integral limit."""
    from ...control import IntegralSlidingModeGains, IntegralSlidingModeTracking
    from ...control.integral_sliding_mode import default_k_i
    from ...kinematic import SO3LogController
    from .schema import INTEGRAL_KEYS

    lam, k_s = geometric["lambda"], geometric["k_s"]
    return IntegralSlidingModeTracking(S, SO3LogController(), IntegralSlidingModeGains(
        lam, k_s, default_k_i(k_s), INTEGRAL_KEYS["integral_limit"][1], tau_max))


class _SpacecraftChart:
    """x = (z = log R, φ̇) ↔ Spacecraft3RW's states (q_raw = quat(exp z), p = 0, φ = 0, φ̇); ż = J_r⁻¹(z)Ω with
    Ω = 2 vec(q* ⊗ q̇) from the FMU's q̇, φ̈ its der(phi_dot)."""

    dim = 6

    @staticmethod
    def reference_inputs():
        import numpy as np

        return {"R_d": np.eye(3).reshape(9), "Omega_d": np.zeros(3), "Omega_d_dot": np.zeros(3)}

    @staticmethod
    def states(x):
        import numpy as np

        from ...lie import SO3

        return {"q_raw": SO3.to_quaternion(SO3.exp(np.asarray(x[:3], float))), "p": np.zeros(3),
                "phi": np.zeros(3), "phi_dot": np.asarray(x[3:6], float)}

    @staticmethod
    def rates(x, d):
        import numpy as np

        from ...lie import SO3

        q = SO3.to_quaternion(SO3.exp(np.asarray(x[:3], float)))
        qd = np.array([d[f"q_raw[{i}]"] for i in range(1, 5)])
        w, v = q[0], q[1:]
        wd, vd = qd[0], qd[1:]
        Omega = 2.0 * (w * vd - wd * v - np.cross(v, vd))  # 2 vec(q* ⊗ q̇)
        zdot = SO3.right_jacobian_inv(np.asarray(x[:3], float)) @ Omega
        return np.concatenate([zdot, [d[f"phi_dot[{i}]"] for i in range(1, 4)]])


KIT = SpacecraftKit()
