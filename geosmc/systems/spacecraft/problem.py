"""One spacecraft closed loop as data: what both runners (the FMU loop ``fmu.spacecraft_fmu`` and its Python twin
``twin.spacecraft_python``) take, built from a spec once by :meth:`SpacecraftProblem.from_spec`."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .plant import ENVIRONMENT_KEYS, J_DEFAULT, JS_DEFAULT


@dataclass(frozen=True)
class SpacecraftProblem:
    """The plant, law, reference, initial state and robustness inputs of one run (SI units).

    Parameters
    ----------
    mode : {"slew", "track"}
        The AttitudeReference's profile: a rest-to-rest slew (``axis``, ``angle`` rad, ``t0`` s, ``T`` s) or the
        multi-axis profile (``amp`` rad, ``freq`` rad/s).
    lambda_, k_s : float
        The geometric SMC's gains (1/s).
    q0 : sequence of 4 float
        Initial attitude quaternion (scalar first, body → inertial).
    Omega0, phi_dot0 : sequence of 3 float
        Initial body rate and wheel rates (rad/s).
    tau_max : float
        Wheel torque limit (N m, 0 = off): the controller saturates its command at it and the plant clips it.
    phi_dot_max : float
        The plant's wheel-speed limit (rad/s, 0 = off).
    J : (3, 3) array_like or None
        Hub inertia (kg m²); None: the project's HR16 spacecraft ``J_DEFAULT``.
    Js : sequence of 3 float or None
        Wheel spin inertias (kg m²); None: ``JS_DEFAULT``.
    axis, angle, t0, T, amp, freq
        The reference's parameters (see ``mode``).
    h_int : float or None
        The plant's RK4 step (s); None: min(h, 1e-3) of the run.
    environment : dict or None
        The plant's robustness inputs {tau_dist, tau_dist_amp, tau_dist_freq, orbit_rate, friction_coulomb,
        friction_viscous} (``SpacecraftEnvironment``; unset = off).
    J_model : (3, 3) array_like or None
        The controller's hub inertia when it differs from the plant's (a model mismatch).
    sensor : dict or None
        {seed, sigma_R (rad), sigma_Omega (rad/s)}: the controller measures through the AttitudeSensor.
    """

    mode: str = "slew"
    lambda_: float = 0.1
    k_s: float = 0.5
    q0: tuple = (1.0, 0.0, 0.0, 0.0)
    Omega0: tuple = (0.0, 0.0, 0.0)
    tau_max: float = 0.0
    phi_dot_max: float = 0.0
    J: object = None
    Js: object = None
    phi_dot0: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    angle: float = math.pi / 2
    t0: float = 0.0
    T: float = 120.0
    amp: tuple = (0.2, 0.2, 0.2)
    freq: tuple = (0.05, 0.07, 0.03)
    h_int: float | None = None
    environment: dict | None = None
    J_model: object = None
    sensor: dict | None = None

    @classmethod
    def from_spec(cls, spec) -> "SpacecraftProblem":
        """The problem of a loaded spacecraft spec (its run settings t_end, h, n_out stay in ``spec["run"]``)."""
        from . import schema

        kw = schema.runner_kwargs(spec)
        for k in ("t_end", "h", "n_out"):
            kw.pop(k)
        return cls(h_int=spec["run"]["h_int"], **kw)

    def with_(self, **fields) -> "SpacecraftProblem":
        """A copy with ``fields`` replaced (an unknown name is a TypeError naming it)."""
        return dataclasses.replace(self, **fields) if fields else self


def problem_of(problem: SpacecraftProblem | None, fields: dict) -> SpacecraftProblem:
    """``problem`` (default ``SpacecraftProblem()``) with the keyword ``fields`` a runner was given on top."""
    return (problem or SpacecraftProblem()).with_(**fields)


def _defaults(J, Js):
    """(J as an array, Js) with None = the project's HR16 spacecraft (J_DEFAULT, JS_DEFAULT)."""
    return np.asarray(J_DEFAULT if J is None else J, float), (JS_DEFAULT if Js is None else Js)


def _env_key(k: str) -> str:
    if k not in ENVIRONMENT_KEYS:
        raise ValueError(f"environment: unknown key {k!r} (known: {', '.join(ENVIRONMENT_KEYS)})")
    return k
