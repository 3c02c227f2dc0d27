"""The rigid body's system kit (kind ``rigid_body``): schema, build, the law, compare's hooks, and its own FMUs.

Tables and keys (SI units):

- ``[plant]`` ``J`` (3×3 inertia, kg m², SPD), ``tau_max`` (N m per axis, ≥ 0, 0 = off; the law saturates at it)
- ``[controller]`` ``kind = "geometric_smc"`` (Thm 3.3 with the SO(3) log controller): ``lambda``, ``k_s`` (1/s, > 0)
- ``[reference]`` ``kind = "slew"`` (``axis``, ``angle`` rad, ``t0`` s, ``T`` s > 0; quintic rest-to-rest) |
  ``"hold"`` (``rotvec`` rad: R_d = exp(rotvec))
- ``[initial]`` ``rotvec0`` (rad: R(0) = exp(rotvec0)), ``Omega0`` (body rate, rad/s)
- ``[run]`` as every system; ``backend = "fmu"`` runs the loop AttitudeReference (geosmc's) → RigidBodySMC ⇄
  RigidBody, the kit's own FMUs (``fmu_src/``, built with geosmc's by ``geosmc.fmus.ensure_built``; ``fmu.py``)
"""
from __future__ import annotations

import importlib.resources

import numpy as np

from geosmc.systems.kit import Built
from geosmc.systems.kit_schema import TableSchemaKit

SPEC = "rigid_body_slew"


class RigidBodyKit(TableSchemaKit):
    name = "rigid_body"  # = the entry point's name = system.kind of its specs
    title = "rigid body on SO(3) driven directly by body torques, no wheels (examples/own_system)"
    builtin_specs = (SPEC,)
    spec_dir = importlib.resources.files(__package__)  # rigid_body_slew.toml beside this file (package data)
    default_spec = SPEC  # its tables are the defaults, its kinds the default kinds
    # the kit's own FMU sources (package data), built against geosmc's fmu_src/common; the loop reuses geosmc's
    # AttitudeReference (its mode 1 runs both reference kinds, fmu.reference_parameters)
    fmu_source_dirs = (importlib.resources.files(__package__) / "fmu_src",)
    fmu_roles = {"reference": "AttitudeReference", "controller": "RigidBodySMC", "plant": "RigidBody"}
    # result.csv: the same columns in this order on both backends (the FMU loop records every series of the run)
    result_series = ("pose_error_fro", "xi_e_norm", "varsigma_norm", "tau_norm", "V_G", "W", "dW_dt_theory", "tau",
                     "xi_e", "varsigma", "xi_aux", "R", "Omega", "R_d", "Omega_d", "Omega_d_dot")
    constrained = False  # Thm 3.3
    shape_rate_series = "Omega"  # the series of ṙ (here Ω) that compare plots and campaigns read

    # -- spec schema: {key: (check, default)}; controller and reference tables by kind ---------------------------
    def schema_tables(self) -> dict:
        from geosmc.spec.fields import array, nonnegative, nonzero_vector, positive, real, spd3

        d = self.spec_defaults()
        vec3 = array((3,), real())
        plant = {"J": (spd3(), d["plant"]["J"]), "tau_max": (nonnegative(), d["plant"]["tau_max"])}
        controllers = {"geometric_smc": {"lambda": (positive(), d["controller"]["lambda"]),
                                         "k_s": (positive(), d["controller"]["k_s"])}}
        r = d["reference"]
        references = {"slew": {"axis": (nonzero_vector(3), r["axis"]), "angle": (real(), r["angle"]),
                               "t0": (nonnegative(), r["t0"]), "T": (positive(), r["T"])},
                      "hold": {"rotvec": (vec3, [0.0, 0.0, 0.0])}}
        initial = {"rotvec0": (vec3, d["initial"]["rotvec0"]), "Omega0": (vec3, d["initial"]["Omega0"])}
        return {"plant": plant, "controller": controllers, "reference": references, "initial": initial}

    # -- building and running ------------------------------------------------------------------------------------
    def build(self, spec) -> Built:
        """Plant ``RigidBody(J)``, the law, the reference, the initial state (r(0) = 0: the virtual shape's origin is
        arbitrary, nothing depends on r) and the torque limit."""
        from geosmc.lie import SO3
        from geosmc.references.attitude import ConstantAttitude, RestToRestSlew
        from geosmc.simulate.simulator import InitialState

        from .plant import RigidBody

        p, c, r, ini = spec["plant"], spec["controller"], spec["reference"], spec["initial"]
        plant = RigidBody(p["J"])
        law = self.build_law(plant, c, p["tau_max"])
        if r["kind"] == "slew":
            ref = RestToRestSlew(tuple(r["axis"]), r["angle"], r["t0"], r["T"])
        else:
            ref = ConstantAttitude(SO3.exp(np.asarray(r["rotvec"], float)))
        x0 = InitialState(SO3.exp(np.asarray(ini["rotvec0"], float)), np.zeros(3),
                          np.asarray(ini["Omega0"], float), np.zeros(0))
        return Built(plant=plant, law=law, reference=ref, initial=x0, actuator=self.actuator_of(p["tau_max"]))

    def build_law(self, model, gains, tau_max=0.0):
        """The Thm 3.3 law on ``model`` (the plant, or compare's model of it) with the [controller] table ``gains``:
        the one place the kit constructs it (``build`` and compare call it)."""
        from geosmc.control import SlidingModeGains, SlidingModeTracking
        from geosmc.kinematic import SO3LogController

        return SlidingModeTracking(model, SO3LogController(), SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def simulate_python(self, spec, **kw):
        """The default runner (law held over run.h, plant RK4 at run.h_int: the FMUs' scheme) with the reference's
        series R_d, Ω_d, Ω̇_d the FMU run records too."""
        res = super().simulate_python(spec, **kw)
        ref = self.build(spec).reference
        refs = [ref(t) for t in res.t]
        res.series.update({"R_d": np.array([np.asarray(r.g_d, float).reshape(9) for r in refs]),
                           "Omega_d": np.array([np.asarray(r.xi_d, float) for r in refs]),
                           "Omega_d_dot": np.array([np.asarray(r.xi_d_dot, float) for r in refs])})
        return res

    # -- the FMU loop: AttitudeReference → RigidBodySMC ⇄ RigidBody (fmu.py) -------------------------------------
    def simulate_fmu(self, spec, fmu_dir, **kw):
        """The loop co-simulated at run.h (geosmc.cosim.loops.loop_cosimulation), wired by port name, the result
        named as the Python run's."""
        from geosmc.systems.kit import KitError

        from .fmu import simulate_fmu

        extra = set(kw) - {"sim", "n_out", "stride"}
        if extra:
            raise KitError(f"system 'rigid_body': simulate_fmu takes sim, n_out, stride only, got "
                           f"{', '.join(sorted(extra))}")
        return simulate_fmu(spec, fmu_dir, **kw)

    def cosim(self, fmu_dir, controller=None, sensor=False, loop="auto"):
        """AttitudeReference → RigidBodySMC ⇄ RigidBody as a not yet opened CoSimulation (no sensor FMU)."""
        from .fmu import MODELS, cosimulation

        self._one_loop(controller, sensor)
        return cosimulation(fmu_dir, loop, MODELS)

    def fmu_connections(self, controller=None, sensor=False) -> list:
        """The loop's connections [("Src.var", "Dst.var"), …], derived from the models' port names."""
        from .fmu import connections

        self._one_loop(controller, sensor)
        return connections()

    def fmu_parameters(self, spec, complete=False) -> dict:
        """The spec as the loop's FMU parameters {"Model.var": value} (instances named as their models)."""
        from .fmu import parameters

        return parameters(spec)

    def _one_loop(self, controller, sensor):
        from geosmc.systems.kit import KitError

        if controller not in (None, self.controller_fmu) or sensor:
            raise KitError("system 'rigid_body': one FMU loop only (AttitudeReference → RigidBodySMC ⇄ RigidBody, "
                           "no sensor)")

    # -- geosmc compare ------------------------------------------------------------------------------------------
    def _make_baselines(self):
        """The geometric law (None: built by ``build_law`` with the spec's gains) and the PD of ``pd.py``, its gains
        matched to the rates (α, β) of ``compare_law``."""
        from .pd import RigidBodyPD, RigidBodyPDGains

        return {"geometric_smc": None,
                "pd": lambda S, a, b, tau_max, ctx: RigidBodyPD(S, RigidBodyPDGains.matched(a, b, tau_max))}


KIT = RigidBodyKit()
