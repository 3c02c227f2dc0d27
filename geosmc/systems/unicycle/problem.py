"""One unicycle closed loop as data: what both runners (the FMU loop ``fmu.unicycle_fmu`` and its Python twin
``twin.unicycle_python``) take, built from a spec once by :meth:`UnicycleProblem.from_spec`."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass


@dataclass(frozen=True)
class UnicycleProblem:
    """The plant, law, reference, initial state and robustness inputs of one run (SI units; None = the built-in
    ``unicycle`` spec's value, the paper's Table 1).

    Parameters
    ----------
    gains : dict or SlidingModeGains, optional
        Any of lambda, k_s, k_b, k_1, k_2 (geometric_smc) or lambda, k_s, smooth_k_1, smooth_k_2, k_12, c_nu,
        c_omega (smooth_smc); another kind's key is an error.
    x0 : (x, y, θ), optional
        Initial pose (m, m, rad).
    params : dict, optional
        Physical parameters {mu, J_R, J_sigma, rho, d} of plant and controller.
    lemniscate : dict, optional
        The Lemniscate's {a_x, w_x, a_y, w_y}.
    h_int : float, optional
        The plant's internal RK4 step (s); None: min(h, 1e-3) of the run.
    sigma0, sigma_dot0 : (float, float)
        Initial wheel angles (rad) and rates (rad/s).
    controller : {"geometric_smc", "smooth_smc"}
        The kinematic controller (the paper's, or SE2SmoothController).
    tau_max : float
        The plant's wheel torque limit, N m per wheel (0 = off; the controller does not know it).
    sensor : dict, optional
        {seed, sigma_p (m), sigma_theta (rad)}: the controller measures the pose through the PoseSensor.
    """

    gains: object = None
    x0: tuple | None = None
    params: dict | None = None
    lemniscate: dict | None = None
    h_int: float | None = None
    sigma0: tuple = (0.0, 0.0)
    sigma_dot0: tuple = (0.0, 0.0)
    controller: str = "geometric_smc"
    tau_max: float = 0.0
    sensor: dict | None = None

    @classmethod
    def from_spec(cls, spec) -> "UnicycleProblem":
        """The problem of a loaded unicycle spec (its run settings t_end, h, n_out stay in ``spec["run"]``). For a
        baseline controller.kind: the geometric law's loop with its lambda, k_s (the runners swap it in)."""
        from . import schema

        kw = schema.runner_kwargs(spec)
        for k in ("t_end", "h", "n_out"):
            kw.pop(k)
        r = spec["reference"]
        return cls(h_int=spec["run"]["h_int"], lemniscate={k: r[k] for k in ("a_x", "w_x", "a_y", "w_y")}, **kw)

    def with_(self, **fields) -> "UnicycleProblem":
        """A copy with ``fields`` replaced (an unknown name is a TypeError naming it)."""
        return dataclasses.replace(self, **fields) if fields else self


def problem_of(problem: UnicycleProblem | None, fields: dict) -> UnicycleProblem:
    """``problem`` (default ``UnicycleProblem()``) with the keyword ``fields`` a runner was given on top."""
    return (problem or UnicycleProblem()).with_(**fields)
