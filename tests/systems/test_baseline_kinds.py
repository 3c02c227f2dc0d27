"""The baseline controller kinds are declared by the kits (SystemKit.baseline_kinds); geosmc.spec.baselines is
their union and names no system."""
from pathlib import Path

import geosmc
from geosmc.spec import baselines
from geosmc.systems import kit


def test_every_kits_baseline_kinds_are_its_controller_kinds_with_their_gain_keys():
    for k in kit.kits():
        for name, b in k.baseline_kinds.items():
            assert name in k.controllers, (k.name, name)
            assert set(b.gain_keys) <= set(k.controllers[name]), (k.name, name)
            assert b.fmu and isinstance(b.fmu, str)


def test_the_union_is_every_kits_declaration():
    union = {n: b for k in kit.kits() for n, b in k.baseline_kinds.items()}
    assert baselines.kinds() == union
    assert baselines.FMU == {n: b.fmu for n, b in union.items()}  # (the name kept for existing callers)
    assert all(baselines.is_baseline(n) and baselines.fmu_of(n) == b.fmu for n, b in union.items())
    assert not any(baselines.is_baseline(c) for k in kit.kits() for c in k.controllers if c not in union)


def test_the_generic_module_names_no_system():
    src = (Path(geosmc.__file__).parent / "spec" / "baselines.py").read_text()
    for k in kit.kits():
        assert k.name not in src.lower(), k.name
        for b in k.baseline_kinds.values():
            assert b.fmu not in src, b.fmu


class _Kit(kit.SystemKit):
    def __init__(self, name, own=(), base=None):
        self.name = name
        self._own, self._base = own, base or {}

    @property
    def controllers(self):
        return {n: {} for n in (*self._own, *self._base)}

    @property
    def baseline_kinds(self):
        return self._base


def _with(*extra):
    for k in extra:
        kit.register(k)
    return [k.name for k in extra]


def test_a_kind_declared_twice_differently_or_also_anothers_own_is_refused():
    import pytest

    b1 = baselines.BaselineKind("ToyA", {})
    names = _with(_Kit("toy_bk_a", base={"toy_pd": b1}), _Kit("toy_bk_b", base={"toy_pd": b1}))
    try:
        assert baselines.kinds()["toy_pd"] == b1  # the same declaration twice: one kind
        kit.register(_Kit("toy_bk_b", base={"toy_pd": baselines.BaselineKind("ToyB", {})}), replace=True)
        with pytest.raises(kit.KitError, match="'toy_pd': declared differently by the kits 'toy_bk_a' and 'toy_bk_b'"):
            baselines.kinds()
        kit.register(_Kit("toy_bk_b", own=("toy_pd",)), replace=True)
        with pytest.raises(kit.KitError, match="controller kind of kit 'toy_bk_b' and a baseline kind of kit "
                                               "'toy_bk_a'"):
            baselines.is_baseline("toy_pd")
    finally:
        for n in names:
            kit.unregister(n)
    assert "toy_pd" not in baselines.kinds()


def test_spec_show_names_the_controller_fmu_each_kind_runs():
    """`geosmc spec show`'s kind lines name the FMU that a run of that kind records in summary.json (controller_info,
    the loop's own choice): integral_smc runs SpacecraftISMC / RotorISMC, not the plain law's FMU."""
    from geosmc.spec import load_spec
    from geosmc.spec.common import describe_kinds

    checked = 0
    for k in kit.kits():
        if not k.fmu_models:
            continue
        text = describe_kinds(k)
        base = k.builtin_specs[0]
        for kind in k.controllers:
            spec = load_spec(base, [f"controller.kind={kind}"])
            fmu = k.controller_info(spec)["fmu"]
            assert f"#   {kind} (FMU {fmu}):" in text, (k.name, kind, fmu)
            checked += 1
    assert checked >= 9  # the spacecraft's five kinds, the unicycle's, the rotor's
