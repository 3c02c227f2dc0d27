"""A fully actuated rigid body on SO(3) with direct body torques, as a geosmc system kit (kind ``rigid_body``).

The example of docs/extending.md, "Adding a system": ``plant.py`` (the reduced system),
``kit.py`` (the spec schema, ``build``, the law, compare's hooks; registered through the ``geosmc.systems`` entry
point of ``pyproject.toml``), ``pd.py`` (a baseline for ``geosmc compare``), ``rigid_body_slew.toml`` (the built-in
spec, package data), and the kit's own FMUs: ``fmu_src/RigidBody``, ``fmu_src/RigidBodySMC`` (C sources, package data,
``SystemKit.fmu_source_dirs``) and ``fmu.py`` (their loop with geosmc's AttitudeReference, ``run.backend = "fmu"``).
"""
from .plant import RigidBody

__all__ = ["RigidBody"]
