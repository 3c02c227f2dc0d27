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
