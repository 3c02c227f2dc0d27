"""The arm testbed's system kit (Python only): schema, build and the built-in spec ``arm_testbed`` in this folder.

Tables and keys (SI units):

- ``[plant]`` ``a``, ``b``, ``c`` (kg m², > 0, a c − c² − b² > 0), ``I_lock`` (2, kg), ``A`` (2×2, m/rad, invertible)
- ``[controller]`` ``kind = "geometric_smc"``: ``lambda``, ``k_s`` (1/s, > 0); the kinematic controller is ξ_u = x
- ``[reference]`` ``kind = "hold"`` (``x``, 2, m) | ``"line"`` (``x``, 2, m; ``v``, 2, m/s: x_d = x + v t)
- ``[initial]`` ``x0`` (2, m), ``r0`` (2, rad), ``r_dot0`` (2, rad/s), ``p0`` (2, kg m/s)
- ``[run]`` as every system; ``backend`` must be ``"python"``
"""
from __future__ import annotations

from importlib import resources

import numpy as np

from ..kit import Built
from ..kit_schema import TableSchemaKit

SPEC = "arm_testbed"


class HeldPosition:
    """x_d(t) = x + v t on (R², +): ξ_d = v, ξ̇_d = 0 (a hold when v = 0)."""

    def __init__(self, group, x, v=(0.0, 0.0)):
        self.group, self.x, self.v = group, np.asarray(x, float), np.asarray(v, float)

    def __call__(self, t):
        from ...control import Reference

        return Reference(self.group.from_vector(self.x + self.v * t), self.v.copy(), np.zeros_like(self.v))


class ArmTestbedKit(TableSchemaKit):
    name = "arm_testbed"
    moved = {"geosmc.systems": "geosmc.systems.arm_testbed"}  # ArmTestbed, as before the kit
    title = "two-link arm on a translating base, (R², +) with a shape-dependent metric (testbed, not in the paper)"
    builtin_specs = (SPEC,)
    fmu_roles = {}
    constrained = False
    shape_rate_label = "joint"  # ṙ: the joint rates (rad/s)
    body_velocity_units = "m/s"  # ξ: the base's velocity in the plane
    spec_dir = resources.files(__package__)
    default_spec = SPEC

    def schema_tables(self) -> dict:
        """[plant], [controller] by kind, [reference] by kind and [initial] of an arm_testbed spec, the defaults those
        of the built-in spec ``arm_testbed``."""
        from ...spec.fields import array, positive, real

        d = self.spec_defaults()
        vec2 = array((2,), real())
        plant = {"a": (positive(), d["plant"]["a"]), "b": (positive(), d["plant"]["b"]),
                 "c": (positive(), d["plant"]["c"]), "I_lock": (array((2,), positive()), d["plant"]["I_lock"]),
                 "A": (array((2, 2), real()), d["plant"]["A"])}
        controllers = {"geometric_smc": {"lambda": (positive(), d["controller"]["lambda"]),
                                         "k_s": (positive(), d["controller"]["k_s"])}}
        references = {"hold": {"x": (vec2, d["reference"]["x"])},
                      "line": {"x": (vec2, d["reference"]["x"]), "v": (vec2, [0.0, 0.0])}}
        initial = {k: (vec2, d["initial"][k]) for k in ("x0", "r0", "r_dot0", "p0")}
        return {"plant": plant, "controller": controllers, "reference": references, "initial": initial}

    def check_plant(self, plant):
        """The metric positive definite for every shape (a c − c² − b² > 0) and the connection A invertible."""
        from ...spec.fields import SpecError

        if plant["a"] * plant["c"] - plant["c"] ** 2 - plant["b"] ** 2 <= 0:
            raise SpecError("plant.b: the metric must be positive definite for every shape: need a c − c² − b² > 0, "
                            f"got {plant['a'] * plant['c'] - plant['c'] ** 2 - plant['b'] ** 2:g}")
        if abs(np.linalg.det(np.asarray(plant["A"], float))) < 1e-12:
            raise SpecError("plant.A: the connection must be invertible (det A = 0)")

    def build(self, spec) -> Built:
        """Plant ``ArmTestbed(a, b, c, I_lock, A)``, the Thm 3.3 law with ξ_u = x, the held or moving base target."""
        from ...simulate.simulator import InitialState
        from .plant import ArmTestbed

        p, c, r, ini = spec["plant"], spec["controller"], spec["reference"], spec["initial"]
        plant = ArmTestbed(p["a"], p["b"], p["c"], p["I_lock"], p["A"])
        law = self.build_law(plant, c)
        ref = HeldPosition(plant.group, r["x"], r.get("v", (0.0, 0.0)))
        x0 = InitialState(plant.group.from_vector(ini["x0"]), np.asarray(ini["r0"], float),
                          np.asarray(ini["r_dot0"], float), np.asarray(ini["p0"], float))
        return Built(plant=plant, law=law, reference=ref, initial=x0)

    def build_law(self, model, gains, tau_max=0.0):
        """The Thm 3.3 law with ξ_u = x on ``model``: the only place the kit constructs it (``build``, compare)."""
        from ...control import SlidingModeGains, SlidingModeTracking
        from ...kinematic import RnLinearController

        return SlidingModeTracking(model, RnLinearController(2), SlidingModeGains(gains["lambda"], gains["k_s"], tau_max))

    def simulate_python(self, spec, **kw):
        kw.setdefault("plant_integrator", "rk4")
        return super().simulate_python(spec, **kw)


KIT = ArmTestbedKit()
