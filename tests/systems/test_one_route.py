"""One route from a spec to a run (issue 21): spec → kit → ``SpacecraftProblem`` / ``UnicycleProblem`` → the FMU
loop or its Python twin. The route gives bitwise the record of the calling convention it replaced (the runner
called with the spec flattened into keyword arguments, ``runner_kwargs``), which still works; the names the runners
had in shared modules resolve to the kits' objects."""
import dataclasses

import numpy as np
import pytest

from geosmc.spec import load_spec, simulate_spec
from geosmc.spec.run import system_kit

# the paper's specs, shortened: (spec, t_end of the FMU run, t_end of the Python run) in s
PAPER = [("unicycle", 5.0, 0.5), ("spacecraft_slew", 200.0, 20.0), ("spacecraft_track", 100.0, 20.0)]


def _same(a, b):
    assert list(a.series) == list(b.series)
    for k in a.series:
        x, y = np.asarray(a.series[k]), np.asarray(b.series[k])
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), k
    assert np.array_equal(a.t, b.t)


def _flat(spec):
    """The spec as the flat keyword arguments the runners were called with before the problem objects."""
    S = system_kit(spec).module
    kw = S.runner_kwargs(spec)
    if spec.kind == "unicycle":
        r = spec["reference"]
        return kw, {"lemniscate": {k: r[k] for k in ("a_x", "w_x", "a_y", "w_y")}}, {"reference": S.reference(spec)}
    return kw, {}, {}


@pytest.mark.parametrize("name, t_fmu, t_py", PAPER)
def test_fmu_route_is_the_flat_call_bitwise(fmu_dir, name, t_fmu, t_py):
    from geosmc import cosim

    spec = load_spec(name, [f"run.t_end={t_fmu!r}", "run.backend=fmu"])
    res = simulate_spec(spec, fmu_dir=fmu_dir)
    kw, fmu_only, _ = _flat(spec)
    runner = getattr(cosim, f"{spec.kind}_fmu")
    old = runner(fmu_dir=str(fmu_dir), h_int=spec["run"]["h_int"], **fmu_only, **kw)
    _same(res, old)


@pytest.mark.parametrize("name, t_fmu, t_py", PAPER)
def test_python_route_is_the_flat_call_bitwise(name, t_fmu, t_py):
    from geosmc.scenarios import twins

    spec = load_spec(name, [f"run.t_end={t_py!r}", "run.backend=python"])
    res = simulate_spec(spec)
    kw, _, py_only = _flat(spec)
    old = getattr(twins, f"{spec.kind}_python")(substep=spec["run"]["h_int"], **py_only, **kw)
    _same(res, old)


def test_problem_from_spec_holds_every_runner_keyword():
    """The problem object carries exactly the spec's non-run keywords (nothing dropped on the way)."""
    for name in ("unicycle", "spacecraft_slew", "spacecraft_robust", "unicycle_robust"):
        spec = load_spec(name)
        k = system_kit(spec)
        mod = __import__(f"geosmc.systems.{k.name}.problem", fromlist=["x"])
        cls = next(v for v in vars(mod).values() if dataclasses.is_dataclass(v))
        p = cls.from_spec(spec)
        kw = k.module.runner_kwargs(spec)
        for key, v in kw.items():
            if key in ("t_end", "h", "n_out"):
                continue
            assert getattr(p, key) == v or np.array_equal(np.asarray(getattr(p, key), dtype=object),
                                                          np.asarray(v, dtype=object)), key
        assert p.h_int == spec["run"]["h_int"]


def test_old_names_resolve_to_the_kits_objects():
    from geosmc import cosim, scenarios
    from geosmc.cosim import scenarios as cs
    from geosmc.scenarios import twins
    from geosmc.spec import defaults, spacecraft, unicycle
    from geosmc.systems.spacecraft import fmu as sfmu, schema as sschema, twin as stwin
    from geosmc.systems.unicycle import defaults as udef, fmu as ufmu, scenario as uscen, twin as utwin

    assert cosim.unicycle_fmu is ufmu.unicycle_fmu and cosim.spacecraft_fmu is sfmu.spacecraft_fmu
    assert cs.unicycle_parameters is ufmu.unicycle_parameters and cs.spacecraft_cosim is sfmu.spacecraft_cosim
    assert twins.unicycle_python is utwin.unicycle_python and twins.spacecraft_python is stwin.spacecraft_python
    assert scenarios.paper_unicycle is uscen.paper_unicycle
    assert defaults.paper_defaults is udef.paper_defaults
    assert spacecraft.CONTROLLERS is sschema.CONTROLLERS and unicycle.runner_kwargs.__module__.endswith("schema")
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        cosim.nothing_here  # noqa: B018
    with pytest.raises(AttributeError):
        cs._strip  # noqa: B018  (private names did not move)


def test_a_problem_refuses_an_unknown_field():
    from geosmc.systems.spacecraft.problem import SpacecraftProblem
    from geosmc.systems.unicycle.problem import UnicycleProblem

    with pytest.raises(TypeError, match="lambda_x"):
        SpacecraftProblem().with_(lambda_x=1.0)
    with pytest.raises(TypeError, match="gainz"):
        UnicycleProblem().with_(gainz={})
