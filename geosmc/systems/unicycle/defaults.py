"""The unicycle runners' defaults and gain handling (the FMU loop ``fmu.unicycle_fmu`` and its Python twin
``twin.unicycle_python``): read from the built-in ``unicycle`` spec, never copied."""
from __future__ import annotations

__all__ = ["paper_defaults", "merge_gains", "unicycle_gains", "kinematic_keys"]

import functools


def _paper():
    """The built-in ``unicycle`` spec (the paper's Table 1 run): the one source of the defaults below."""
    from ...spec.load import load_spec

    return load_spec("unicycle")


@functools.lru_cache(maxsize=1)
def _paper_defaults_cached() -> tuple:
    s = _paper()
    gains = {k: s["controller"][k] for k in ("lambda", "k_s", "k_b", "k_1", "k_2")}
    x0 = (s["initial"]["x0"], s["initial"]["y0"], s["initial"]["theta0"])
    lem = {k: s["reference"][k] for k in ("a_x", "w_x", "a_y", "w_y")}
    from .schema import PHYSICAL

    return gains, {k: s["plant"][k] for k in PHYSICAL}, x0, lem


def paper_defaults() -> tuple:
    """(gains, plant, x0, lemniscate) of the built-in spec — loaded once per process (loading and validating the
    spec takes ~20 ms, more than a whole 20 s run on reused FMUs); copies, so callers may change them."""
    gains, plant, x0, lem = _paper_defaults_cached()  # values are numbers: copying the dicts is enough
    return dict(gains), dict(plant), tuple(x0), dict(lem)


def merge_gains(defaults: dict, gains, controller: str | None = None) -> dict:
    """``defaults`` updated with ``gains`` (a dict or a SlidingModeGains). With ``controller`` (a unicycle controller
    kind) a key of another kind's parameters is an error, not silently ignored."""
    g = dict(defaults)
    if gains is None:
        return g
    if hasattr(gains, "lambda_"):  # a SlidingModeGains
        g["lambda"], g["k_s"] = gains.lambda_, gains.k_s
        if getattr(gains, "tau_max", 0.0):
            g["tau_max"] = gains.tau_max
        return g
    for k, v in dict(gains).items():
        k = "lambda" if k == "lambda_" else k
        if controller is not None and k not in defaults and k != "tau_max":
            from .schema import CONTROLLERS

            owners = [kind for kind, table in CONTROLLERS.items() if k in table]
            raise ValueError(f"gains: {k!r} is not a parameter of controller {controller!r}"
                             + (f" (it is one of {', '.join(repr(o) for o in owners)})" if owners else "")
                             + f"; its parameters: {', '.join(defaults)}")
        g[k] = v
    return g


def unicycle_gains(controller: str, gains) -> dict:
    """The full parameter set of unicycle controller kind ``controller`` ("geometric_smc": the paper's;
    "smooth_smc": geosmc.kinematic.SE2SmoothController) with ``gains`` on top: defaults from the built-in spec
    (lambda, k_s and the paper's k_b, k_1, k_2) and the spec's smooth_smc table (SE2SmoothController's defaults)."""
    from .schema import CONTROLLERS

    if controller not in CONTROLLERS:
        raise ValueError(f"controller: must be one of {', '.join(repr(k) for k in CONTROLLERS)}, got {controller!r}")
    g0 = paper_defaults()[0]
    if controller != "geometric_smc":
        g0 = {k: g0[k] if k in g0 else default for k, (_, default) in CONTROLLERS[controller].items()}
    return merge_gains(g0, gains, controller)


def kinematic_keys(controller: str) -> tuple:
    from .schema import CONTROLLERS

    return tuple(k for k in CONTROLLERS[controller] if k not in ("lambda", "k_s"))
