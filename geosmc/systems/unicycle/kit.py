"""The unicycle's system kit: spec schema and spec → run translations live in ``geosmc.spec.unicycle`` (the schema
module of this kit), the plant in ``plant``, the FMUs in fmu_src/{Lemniscate, UnicycleSMC, Unicycle, PoseSensor}."""
from __future__ import annotations

from ..kit import Built, FolderCampaign
from ..kit_schema import ModuleSchemaKit


class UnicycleKit(FolderCampaign, ModuleSchemaKit):
    name = "unicycle"
    title = "unicycle on SE(2) × T², nonholonomic (Section 5.2)"
    builtin_specs = ("unicycle", "unicycle_grid", "unicycle_robust")
    fmu_roles = {"reference": "Lemniscate", "controller": "UnicycleSMC", "plant": "Unicycle"}
    moved = {"geosmc.systems": "geosmc.systems.unicycle",
             "geosmc.cosim": "geosmc.systems.unicycle.fmu", "geosmc.cosim.scenarios": "geosmc.systems.unicycle.fmu",
             "geosmc.cosim.libcosim": "geosmc.systems.unicycle.libcosim",
             "geosmc.scenarios.twins": "geosmc.systems.unicycle.twin",
             "geosmc.scenarios": "geosmc.systems.unicycle.scenario",
             "geosmc.scenarios.unicycle": "geosmc.systems.unicycle.scenario",
             "geosmc.spec.defaults": "geosmc.systems.unicycle.defaults",
             "geosmc.spec.unicycle": "geosmc.systems.unicycle.schema",
             # the baseline laws and their gain rule, once in geosmc.baselines (the old submodule paths are aliases)
             "geosmc.baselines": ("geosmc.systems.unicycle.kanayama", "geosmc.systems.unicycle.samson"),
             "geosmc.baselines.kanayama": "geosmc.systems.unicycle.kanayama",
             "geosmc.baselines.samson": "geosmc.systems.unicycle.samson",
             "geosmc.baselines.gains": "geosmc.systems.unicycle.gain_rule",
             "geosmc.baselines.linear": "geosmc.systems.unicycle.linear"}
    result_series = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "tau", "x", "y", "theta",
                     "sigma", "sigma_dot", "nu", "omega", "pose_error_fro_measured", "x_meas", "y_meas", "theta_meas")
    result_series_only = {
        # the FMU plant's unwrapped heading state and the Lemniscate FMU's outputs
        "fmu": ("theta_unwrapped", "x_d", "y_d", "theta_d", "nu_d", "omega_d", "nu_d_dot", "omega_d_dot"),
        # the Python law's diagnostics (the controller FMU does not output them)
        "python": ("dW_dt_theory", "xi_e", "varsigma", "xi_aux"),
    }
    sensor_fmu = "PoseSensor"
    constrained = True
    demo_specs = ("unicycle",)
    campaign_metric_names = ("final_distance",)
    rule_plant_keys = ("mu", "J_R", "J_sigma", "rho", "d")
    rule_reads_reference = True
    campaign_metric_labels = {"final_distance": "final distance to the reference (m)"}
    shape_rate_series = "sigma_dot"
    shape_rate_label = "wheel"
    body_velocity_units = "m/s and rad/s: ξₑ = (v_x, v_y, ω)"

    def build(self, spec) -> Built:
        """Plant ``Unicycle(mu, J_R, J_sigma, rho, d)``, the Thm 4.2 law on the kind's SE(2) kinematic controller (or
        the spec's baseline), the reference and the initial state."""
        from ...route import baselines

        S = self._schema()
        plant = S.system(spec)
        c = spec["controller"]
        if baselines.is_baseline(c["kind"]):
            law = baselines.controller_law(spec)[0]
        else:
            law = self.build_law(plant, c, kind=c["kind"])
        return Built(plant=plant, law=law, reference=S.reference(spec), initial=S.initial_state(spec))

    def _make_baselines(self):
        from . import gain_rule as _rule
        from .kanayama import KanayamaTracking
        from .samson import SamsonTracking

        return {
            "geometric_smc": None,
            "kanayama": lambda S, a, b, tau_max, ctx: KanayamaTracking(
                S, _rule.kanayama_gains(a, b, ctx["nu_bar"], ctx["k_1"], tau_max)),
            "samson": lambda S, a, b, tau_max, ctx: SamsonTracking(
                S, _rule.samson_gains(a, b, ctx["nu_bar"], ctx["k_1"], tau_max)),
        }

    def robustness_kwargs(self, plant, model, h, **inputs):
        from .twin import unicycle_robustness

        return unicycle_robustness(plant, model, h, **inputs)

    def build_law(self, model, gains, tau_max=0.0, kind="geometric_smc"):
        """The Thm 4.2 law on the SE(2) kinematic controller of controller kind ``kind`` (the paper's, or
        smooth_smc) with the spec-named ``gains`` and the torque limit ``tau_max`` (N m): the only place the kit
        constructs it (``build``, the twin, the paper run, compare)."""
        from ...control import SlidingModeGains, SlidingModeTracking

        return SlidingModeTracking(model, self._schema().kinematic_controller(kind, gains),
                                   SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def compare_law(self, model, geometric, tau_max, scenario):
        """α, β = λ, k_s; the baselines' ctx: the reference's RMS speed over the run and the law's k₁."""
        from . import gain_rule as rule

        geo = self.build_law(model, geometric, tau_max)
        ctx = {"nu_bar": rule.reference_rms_speed(scenario.reference, scenario.t_end), "k_1": geometric["k_1"]}
        return geo, geometric["lambda"], geometric["k_s"], ctx

    @property
    def matching_rule(self):
        from .gain_rule import RULE

        return RULE

    def linear_field(self, law, nu):
        """Every nonholonomic law (the unicycle's chart: ``linear``, along a straight line at speed ``nu``)."""
        if not law.system.constrained:
            return None
        from .linear import field

        return field(law, nu)

    def linearization_speed(self, scenario):
        """The reference's RMS speed over the run (m/s): the baselines are linearized along a line at it."""
        from .gain_rule import reference_rms_speed

        return reference_rms_speed(scenario.reference, scenario.t_end)

    def peak_window(self, t_end):
        return min(t_end, 10.0)  # the first seconds: the initial transient, before the chattering floor

    def simulate_continuous(self, spec):
        """The paper's run with the continuous law (adaptive solver), on the built-in spec only."""
        from .scenario import paper_unicycle
        from ..kit import KitError

        if spec.to_dict()["overrides"] or spec.source != "builtin:unicycle":
            raise KitError("--sample-time 0 (continuous law) is available for the unicycle only on the built-in spec")
        res = paper_unicycle(t_end=spec["run"]["t_end"], sample_time=None, n_out=spec["run"]["n_out"])
        res.meta["spec"] = spec.to_dict()
        return res

    def analysis_case(self, spec, quick=True, progress=False):
        """Not linearizable at the identity (README, "Where the paper is wrong" 6): the directional test and the
        empirical local rates of geosmc.analysis.cases.analyze_unicycle."""
        from ...analysis.cases import analyze_unicycle

        S, c = self._schema(), spec["controller"]
        p = S.plant_parameters(spec)  # the physical parameters only (not tau_max, the sensor noise)
        if c["kind"] == "smooth_smc":  # geosmc.kinematic.SE2SmoothController (README, "A smooth unicycle controller")
            gains = {"lambda": c["lambda"], "k_s": c["k_s"], **{arg: c[key] for key, arg in S.SMOOTH_ARGS.items()}}
            case = analyze_unicycle(dict(p), gains, quick=quick, progress=progress, kind="smooth_smc")
        else:
            gains = {k: c[k] for k in ("lambda", "k_s", "k_b", "k_1", "k_2")}
            case = analyze_unicycle(dict(p), gains, quick=quick, progress=progress)
        case["label"] = spec.name
        return case

    # -- compare's FMU backend (geosmc.compare.fmu_backend) -------------------------------------------------------
    def controller_fmu_of(self, law):
        """(controller FMU, parameters) implementing ``law`` with the same gains."""
        from ...control import SlidingModeTracking
        from .kanayama import KanayamaTracking
        from .samson import SamsonTracking

        base = law.system.params()
        if isinstance(law, SlidingModeTracking):
            if law.gains.tau_max > 0:
                raise ValueError("fmu backend: UnicycleSMC has no torque clip (plant.tau_max must be 0)")
            kin = law.kin
            return "UnicycleSMC", dict(base, **{"lambda": law.gains.lambda_, "k_s": law.gains.k_s, "k_b": kin.k_b,
                                                "k_1": kin.k_1, "k_2": kin.k_2})
        g = law.gains
        inner = {"k_s": g.k_s_inner, "c_V": g.c_V, "tau_max": g.tau_max}
        if isinstance(law, KanayamaTracking):
            return "UnicycleKanayama", dict(base, K_x=g.K_x, K_y=g.K_y, K_theta=g.K_theta, **inner)
        if isinstance(law, SamsonTracking):
            return "UnicycleSamson", dict(base, zeta=g.zeta, b=g.b, **inner)
        raise ValueError(f"fmu backend: no controller FMU for {type(law).__name__} on {self.name}")

    # -- the FMU loop ---------------------------------------------------------------------------------------------
    sensor_keys = ("pose_noise", "heading_noise")

    def fmu_connections(self, controller=None, sensor=False):
        from .fmu import unicycle_connections

        return unicycle_connections(controller or self.controller_fmu, sensor)

    def fmu_parameters(self, spec, complete=False):
        """The map unicycle_fmu builds (the sensor's parameters when its noise is on, the kinematic controller's
        kind); ``complete``: sigma0, sigma_dot0 always in the set (an exported parameter set; the runner sets them
        only when nonzero); a baseline controller.kind's controller FMU in UnicycleSMC's place (the FMU backend's
        map)."""
        from .fmu import unicycle_parameters
        from .problem import UnicycleProblem

        problem = UnicycleProblem.from_spec(spec)
        P = self.baseline_parameters(unicycle_parameters(spec["run"]["h"], problem=problem), spec)
        if complete:
            P.setdefault("Unicycle.sigma0", list(problem.sigma0))
            P.setdefault("Unicycle.sigma_dot0", list(problem.sigma_dot0))
        return P

    def cosim(self, fmu_dir, controller=None, sensor=False, loop="auto"):
        from .fmu import unicycle_cosim

        return unicycle_cosim(fmu_dir, loop, sensor=sensor, **({"controller": controller} if controller else {}))

    def figures(self, res, out, name, reference=None):
        """path.png: the x–y path against the reference."""
        from ...scenarios import plots

        plots.xy_path(res, out / "path.png", title=name, reference=reference)

    # -- the named-signal python-control loop (geosmc.analysis.iosys.loop_from_spec) ------------------------------
    def iosys_loop(self, spec, **kw):
        """(unicycle_loop of the spec's plant and gains, its equilibrium): constant ξ_d = (ν, 0, ω), ν = 0.1 m/s,
        ω = 0 unless ``xi_d`` is given."""
        import numpy as np

        from ...analysis.iosys import unicycle_equilibrium, unicycle_loop
        from .plant import Unicycle

        c, p = spec["controller"], spec["plant"]
        uni = Unicycle(**{k: p[k] for k in ("mu", "J_R", "J_sigma", "rho", "d")})
        kind = "smooth_smc" if c.get("kind") == "smooth_smc" else "paper"
        names = ("k_1", "k_2", "k_12", "c_nu", "c_omega") if kind == "smooth_smc" else ("k_b", "k_1", "k_2")
        xi_d = kw.pop("xi_d", (0.1, 0.0, 0.0))
        loop = unicycle_loop(uni, c["lambda"], c["k_s"], kind=kind, kin_params={k: c[k] for k in names if k in c},
                             xi_d=xi_d, **kw)
        return loop, np.concatenate([unicycle_equilibrium(uni, xi_d), np.zeros(loop.nstates - 5)])


KIT = UnicycleKit()
