"""The optional ``[campaign]`` table of a scenario spec: what a Monte-Carlo campaign (``geosmc campaign``) samples.

A spec without a ``[campaign]`` table (or with an empty one) resolves to ``campaign = {}``; as soon as one key is
given, every key of the system's schema below is filled in with its default and checked like any other table
(unknown keys are errors naming the key). Ranges are ``[lo, hi]`` (uniform, lo ≤ hi) or ``[]`` = the spec's own
value, never sampled.

Spacecraft:

- ``attitude`` = ``"uniform"`` (Haar-uniform on SO(3): a uniform unit quaternion, attitudes near ϑ = π included) |
  ``"fixed"`` (``initial.q0`` / ``initial.rotvec0``)
- ``Omega0_max`` (rad/s, ≥ 0): Ω₀ uniform in the ball of that radius (0 = ``initial.Omega0``)
- ``J_dispersion`` (relative, [0, 1)): the plant's J → D J D with D = diag(√(1 + uᵢ)), uᵢ ~ U[−x, x] (diagonal
  entries ± x, SPD kept); the controller keeps the nominal J (``controller.J``): a model mismatch
- ``lambda``, ``k_s`` (ranges, 1/s, > 0)
- disturbance magnitudes (each on its own random stream; a sampled value replaces the ``[plant]`` key of the same
  quantity, and its components are the row's input columns ``tau_dist_*``, ``tau_dist_amp_*``,
  ``friction_coulomb_*``):

  - ``tau_dist_max`` (N m, ≥ 0; 0 = ``plant.tau_dist``): the constant body torque ``plant.tau_dist`` uniform in the
    ball of that radius
  - ``tau_dist_amp_max`` (N m, ≥ 0; 0 = ``plant.tau_dist_amp``): the harmonic amplitude of each axis uniform in
    [0, max] (``plant.tau_dist_amp``; the frequencies stay ``plant.tau_dist_freq``, which must not be all 0)
  - ``friction_coulomb`` (range, N m, ≥ 0; ``[]`` = ``plant.friction_coulomb``): each wheel's Coulomb bearing
    friction uniform in [lo, hi], independently

Unicycle:

- ``region`` = ``"box"`` (``x0``, ``y0`` ranges, m; ``[]`` = ``initial.x0`` / ``initial.y0``) | ``"disc"``
  (uniform on the disc of ``radius`` m about ``center``, ``[]`` = the reference's start (x_d(0), y_d(0))) |
  ``"fixed"``
- ``theta0`` (range, rad; ``[]`` = ``initial.theta0``)
- ``lambda``, ``k_s``, ``k_b`` (> 2), ``k_1``, ``k_2`` (ranges)
- ``plant_dispersion`` (relative, [0, 1)): μ, J_R, J_σ each × (1 + u), u ~ U[−x, x]

Both: ``converged_tol`` (a run converged when its final ‖I − g_e‖_F is below it, default 1e-3), ``run_timeout``
(wall seconds per run, 0 = none; a run past it is recorded as failed, ``timeout``).
"""
from __future__ import annotations


from .fields import SpecError, array, nonnegative, positive, real
from .load import check_table


def value_range(elem=None):
    """``[]`` (not sampled) or ``[lo, hi]`` with lo ≤ hi, each endpoint checked by ``elem``."""
    elem = elem or real()

    def check(key, v):
        if not isinstance(v, list) or len(v) not in (0, 2):
            raise SpecError(f"{key}: expected [] (not sampled) or [lo, hi], got {v!r}")
        if not v:
            return []
        lo, hi = elem(f"{key}[1]", v[0]), elem(f"{key}[2]", v[1])
        if lo > hi:
            raise SpecError(f"{key}: lo must be ≤ hi, got [{lo:g}, {hi:g}]")
        return [lo, hi]

    check.doc = "[] | [lo, hi]"
    return check


def point_or_empty(key, v):
    if v == []:
        return []
    return array((2,), real())(key, v)


_COMMON = {
    "converged_tol": (positive(), 1e-3),
    "run_timeout": (nonnegative(), 600.0),
}
COMMON = _COMMON  # the [campaign] keys every system shares
DISPERSION = real(0.0, 1.0, hi_open=True)  # a relative dispersion in [0, 1)

def validate(kind: str, given: dict, plant: dict | None = None) -> dict:
    """The resolved [campaign] table of a ``kind`` spec ({} when none is given); ``plant``: the resolved [plant]
    table. The keys are the system kit's ``campaign_schema`` (plus the shared ``converged_tol``, ``run_timeout``),
    its own cross-key rules its ``check_campaign``."""
    from ..systems import kit as _kit

    if not given:
        return {}
    k = _kit.get(kind)
    if k.campaign_schema is None:
        raise SpecError(f"campaign: system {kind!r} has no campaign sampler")
    out = check_table("campaign", given, {**k.campaign_schema, **_COMMON}, context=f" for system.kind = {kind!r}")
    k.check_campaign(out, given, plant)
    return out
