"""A system kit of another package ships its own FMU sources (``SystemKit.fmu_source_dirs``): a toy kit registered
in-process, whose folder (in the test's tmp folder) holds ``ToyAngleReference`` (geosmc's AngleReference under a new
name) and ``FirstOrderLag`` (T y' = u − y), is built by the user-cache build (``geosmc.fmus.ensure_built``, with
``fmu_src/build.py --model-dir``), exported by ``geosmc fmus`` and loads in fmpy with the values its math predicts.

To keep it to seconds, the geosmc sources ensure_built sees are a copy of fmu_src with one of its models
(AngleReference: build.py, tools/ and common/ as shipped); the key and the clash tests read the real sources.
"""
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from geosmc.systems import kit as registry

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "fmu_src"

LAG_JSON = {
    "name": "FirstOrderLag",
    "description": "First-order lag T y' = u - y (a toy plant of a kit's own FMU sources)",
    "stopTime": 5.0,
    "stepSize": 0.01,
    "variables": [
        {"name": "u", "causality": "input", "start": 1.0, "description": "input"},
        {"name": "y", "causality": "output", "state": True, "description": "output", "depends": ["y"],
         "der_depends": ["u", "y", "T"], "init": ["y0"]},
        {"name": "T", "causality": "parameter", "unit": "s", "start": 0.5, "description": "time constant (> 0)",
         "min": 1e-09, "max": 1e9},
        {"name": "y0", "causality": "parameter", "start": 0.0, "description": "initial output", "min": -1e6,
         "max": 1e6},
        {"name": "h_int", "causality": "parameter", "unit": "s", "start": 0.01,
         "description": "maximum internal RK4 step in Co-Simulation (> 0)", "min": 1e-09, "max": 1e6},
    ],
}
LAG_C = r"""/* FirstOrderLag -- T y' = u - y, y(0) = y0. */
#include "model.h"

int model_check_parameters(ModelInstance *M) {
    if (!(M->r[VR_T] > 0.0)) { LOG_ERROR(M, "parameter T must be > 0 (got %g)", M->r[VR_T]); return 1; }
    return 0;
}

void model_initialize(ModelInstance *M) { M->r[VR_y] = M->r[VR_y0]; }

int model_evaluate(ModelInstance *M) {
    M->r[VR_der_y] = (M->r[VR_u] - M->r[VR_y]) / M->r[VR_T];
    return 0;
}

void model_project(ModelInstance *M) { (void)M; }
"""


def kit_folder(where: Path, models=("ToyAngleReference", "FirstOrderLag")) -> Path:
    """A folder of model folders as a kit ships it: a renamed copy of AngleReference and the first-order lag."""
    where.mkdir(parents=True)
    for m in models:
        (where / m).mkdir()
        if m == "FirstOrderLag":
            (where / m / "variables.json").write_text(json.dumps(LAG_JSON, indent=2))
            (where / m / "model.c").write_text(LAG_C)
        else:  # geosmc's AngleReference under the name m
            shutil.copyfile(SRC / "AngleReference" / "model.c", where / m / "model.c")
            decl = json.loads((SRC / "AngleReference" / "variables.json").read_text())
            decl["name"] = m
            (where / m / "variables.json").write_text(json.dumps(decl, indent=2))
    return where


def toy_kit(name, folder):
    return type("ToyKit", (registry.SystemKit,), {"name": name, "title": "a kit with FMU sources of its own",
                                                  "fmu_source_dirs": (folder,)})()


@pytest.fixture
def registered():
    """Register kits for one test, unregister them after it."""
    names = []

    def _register(k):
        registry.register(k)
        names.append(k.name)
        return k

    yield _register
    for n in names:
        registry.unregister(n)


@pytest.fixture
def small_geosmc(tmp_path, monkeypatch):
    """geosmc's sources as ensure_built sees them, with one model (AngleReference), and an empty user cache."""
    import geosmc.fmus.build as fbuild
    import geosmc.fmus.sources as sources

    if shutil.which(os.environ.get("CC", "cc").split()[0]) is None:
        pytest.skip("no C compiler (install gcc)")
    src = tmp_path / "geosmc_fmu_src"
    src.mkdir()
    shutil.copyfile(SRC / "build.py", src / "build.py")
    for d in ("tools", "common", "AngleReference"):
        shutil.copytree(SRC / d, src / d, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(sources, "source_dir", lambda: src)
    monkeypatch.setattr(fbuild, "source_dir", lambda: src)
    monkeypatch.setattr(sources, "MODELS", ("AngleReference",))
    monkeypatch.setenv("GEOSMC_CACHE_DIR", str(tmp_path / "cache"))
    return src


def test_a_kits_fmus_are_built_into_the_cache_exported_and_run_in_fmpy(tmp_path, small_geosmc, registered,
                                                                         monkeypatch):
    from fmpy import read_model_description, simulate_fmu

    from geosmc.fmus import build as fbuild
    from geosmc.fmus import export as fexport
    from geosmc.fmus.sources import kit_models, models

    registered(toy_kit("toy_fmu_kit", kit_folder(tmp_path / "kit_fmus")))
    assert set(kit_models()) == {"ToyAngleReference", "FirstOrderLag"}
    assert models() == ("AngleReference", "FirstOrderLag", "ToyAngleReference")
    d = fbuild.ensure_built()
    assert str(d).startswith(str(tmp_path / "cache"))
    for m in models():
        for fmu in (d / f"{m}.fmu", d / "fmi3" / f"{m}.fmu"):
            md = read_model_description(str(fmu))
            assert md.modelName == m and md.coSimulation and md.modelExchange
    assert fbuild.ensure_built() == d  # cached: complete, same key

    # the renamed copy gives AngleReference's values bit for bit: the same default run (_ref.csv, geosmc's master)
    # and the same fmpy run at other parameters
    assert (d / "ToyAngleReference_ref.csv").read_text() == (d / "AngleReference_ref.csv").read_text()
    start = {"angle": 0.7, "t0": 0.5, "T": 2.0}
    a = simulate_fmu(str(d / "AngleReference.fmu"), stop_time=3.0, step_size=0.01, start_values=start)
    b = simulate_fmu(str(d / "ToyAngleReference.fmu"), stop_time=3.0, step_size=0.01, start_values=start)
    assert a.dtype.names == b.dtype.names and len(a) == 301
    for n in a.dtype.names:
        assert np.array_equal(a[n], b[n]), n
    assert np.max(b["omega_d"]) > 0.5  # the slew ran

    # the first-order lag's step response: RK4 at h = h_int gives y_n = 1 − R(z)^n, R(z) = Σ_{k≤4} z^k/k!, z = −h/T
    # (to rounding), which is 1 − e^{−t/T} within RK4's global error max_n n|z|^5/120 e^{−n|z|} = (h/T)^4/(120 e)
    h, T = 0.01, 0.5
    for fmu in (d / "FirstOrderLag.fmu", d / "fmi3" / "FirstOrderLag.fmu"):
        r = simulate_fmu(str(fmu), stop_time=5.0, step_size=h, output_interval=h, start_values={"T": T})
        t, y = r["time"], r["y"]
        z = -h / T
        R = 1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24
        assert len(t) == 501
        assert np.max(np.abs(y - (1 - R ** np.arange(len(t))))) <= 1e-14
        assert np.max(np.abs(y - (1 - np.exp(-t / T)))) <= 1.05 * (h / T) ** 4 / (120 * math.e)

    # geosmc fmus --out DIR: the kit's FMUs with geosmc's (the built-in scenarios' SSPs need the FMUs this copy of the
    # sources leaves out)
    monkeypatch.setattr(fexport, "builtin_scenarios", lambda: ())
    written = fexport.export(tmp_path / "export")
    for sub in ("fmi2", "fmi3"):
        assert sorted(p.name for p in written[sub]) == [f"{m}.fmu" for m in models()]
        for m in ("ToyAngleReference", "FirstOrderLag"):
            assert (tmp_path / "export" / sub / f"{m}.fmu").is_file()
            assert (tmp_path / "export" / sub / f"{m}_ref.csv").is_file()


def test_editing_a_kits_model_source_changes_the_cache_key(tmp_path, registered):
    from geosmc.fmus import build as fbuild
    from geosmc.fmus.sources import MODELS, kit_models

    cc = fbuild._compiler()
    without = fbuild._key(cc)
    folder = kit_folder(tmp_path / "kit_fmus", ("FirstOrderLag",))
    registered(toy_kit("toy_fmu_kit", folder))
    assert kit_models()["FirstOrderLag"][1] == folder.resolve() and "FirstOrderLag" not in MODELS
    with_kit = fbuild._key(cc)
    c = folder / "FirstOrderLag" / "model.c"
    c.write_text(c.read_text().replace("return 0;\n}\n\nvoid model_project", "return 0; /* edited */\n}\n\nvoid model_project"))
    edited = fbuild._key(cc)
    assert len({without, with_kit, edited}) == 3
    registry.unregister("toy_fmu_kit")
    assert fbuild._key(cc) == without  # no kit's sources: the key of geosmc's own sources alone, as before


def test_a_model_name_clash_is_refused_naming_both(tmp_path, registered):
    from geosmc.fmus.sources import kit_models, source_dir

    registered(toy_kit("toy_fmu_kit", kit_folder(tmp_path / "a", ("FirstOrderLag",))))
    registered(toy_kit("toy_fmu_kit_2", kit_folder(tmp_path / "b", ("FirstOrderLag",))))
    with pytest.raises(registry.KitError, match="'toy_fmu_kit_2'.*clashes with the model 'FirstOrderLag' of system "
                                                "'toy_fmu_kit'") as e:
        kit_models()
    assert str(tmp_path / "a") in str(e.value) and str(tmp_path / "b") in str(e.value)
    registry.unregister("toy_fmu_kit_2")
    registered(toy_kit("toy_fmu_kit_3", kit_folder(tmp_path / "c", ("AngleReference",))))
    with pytest.raises(registry.KitError, match="'AngleReference' of system 'toy_fmu_kit_3'.*clashes with geosmc's "
                                                "own model 'AngleReference'") as e:
        kit_models()
    assert str(source_dir() / "AngleReference") in str(e.value)
    # build.py refuses it too, naming both folders
    r = subprocess.run([sys.executable, str(SRC / "build.py"), "--model-dir", str(tmp_path / "c"), "--out",
                        str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 2
    assert f"model 'AngleReference' of {tmp_path / 'c'} clashes" in r.stderr and str(SRC) in r.stderr


def test_build_script_builds_a_model_dir_without_importing_geosmc(tmp_path):
    """fmu_src/build.py --model-dir DIR --model NAME, standalone (geosmc not importable)."""
    if shutil.which(os.environ.get("CC", "cc").split()[0]) is None:
        pytest.skip("no C compiler (install gcc)")
    folder = kit_folder(tmp_path / "kit_fmus", ("FirstOrderLag",))
    code = ("import runpy, sys; sys.modules['geosmc'] = None; sys.argv = sys.argv[1:]; "
            "runpy.run_path(sys.argv[0], run_name='__main__')")
    r = subprocess.run([sys.executable, "-c", code, str(SRC / "build.py"), "--model-dir", str(folder), "--model",
                        "FirstOrderLag", "--out", str(tmp_path / "out" / "fmus"), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "out" / "fmus").rglob("*.fmu")) == ["FirstOrderLag.fmu"] * 2
    from fmpy import read_model_description

    md = read_model_description(str(tmp_path / "out" / "fmus" / "FirstOrderLag.fmu"))
    assert [v.name for v in md.modelVariables][:2] == ["u", "y"]


def test_a_kits_model_header_ships_in_the_fmus_sources_which_compile_alone(tmp_path):
    """A kit model's own header (beside its model.c) is in the FMU's flat sources/, so that the FMU builds from its
    sources alone (what `fmpy compile` and other importers do): the sources' .c files compiled with only sources/ and
    the FMI headers on the include path give a library exporting the FMI functions; a header named like a shared
    one is refused."""
    cc = shutil.which(os.environ.get("CC", "cc").split()[0])
    if cc is None:
        pytest.skip("no C compiler (install gcc)")
    import zipfile

    folder = kit_folder(tmp_path / "kit_fmus", ("FirstOrderLag",))
    lag = folder / "FirstOrderLag"
    (lag / "lag_rate.h").write_text("static inline double lag_rate(double u, double y, double T) "
                                    "{ return (u - y) / T; }\n")
    (lag / "model.c").write_text(LAG_C.replace('#include "model.h"', '#include "model.h"\n#include "lag_rate.h"')
                                 .replace("(M->r[VR_u] - M->r[VR_y]) / M->r[VR_T]",
                                          "lag_rate(M->r[VR_u], M->r[VR_y], M->r[VR_T])"))
    out = tmp_path / "out" / "fmus"
    r = subprocess.run([sys.executable, str(SRC / "build.py"), "--model-dir", str(folder), "--model", "FirstOrderLag",
                        "--out", str(out), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import fmpy

    fmi_inc = Path(fmpy.__file__).parent / "c-code"
    src = tmp_path / "sources"
    with zipfile.ZipFile(out / "FirstOrderLag.fmu") as z:
        names = [n for n in z.namelist() if n.startswith("sources/")]
        assert "sources/lag_rate.h" in names
        for n in names:
            (src / Path(n).name).parent.mkdir(parents=True, exist_ok=True)
            (src / Path(n).name).write_bytes(z.read(n))
    c_files = sorted(str(p) for p in src.glob("*.c"))
    so = tmp_path / "lag.so"
    r = subprocess.run([cc, "-shared", "-fPIC", "-O1", "-I", str(src), "-I", str(fmi_inc), *c_files, "-o", str(so),
                        "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    nm = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True).stdout
    assert "fmi2DoStep" in nm and "fmi2Instantiate" in nm
    (lag / "rules.h").write_text("/* a name of fmu_src/common */\n")
    r = subprocess.run([sys.executable, str(SRC / "build.py"), "--model-dir", str(folder), "--model", "FirstOrderLag",
                        "--out", str(tmp_path / "out2"), "-q", "--force"], capture_output=True, text=True)
    assert r.returncode != 0 and "header rules.h" in (r.stdout + r.stderr) and "shared header" in (r.stdout + r.stderr)


def test_the_fmu_backend_takes_the_cache_when_the_checkouts_build_lacks_a_kits_fmus(tmp_path, registered, monkeypatch):
    """default_fmu_dir: the checkout's build/fmus (``make fmus``: geosmc's models only) while no kit ships its own
    FMUs, else the user cache, which ensure_built fills with geosmc's and the kits' (not built here)."""
    import geosmc.fmus.build as fbuild
    from geosmc.fmus.location import default_fmu_dir

    checkout = ROOT / "build" / "fmus"
    if not checkout.is_dir():
        pytest.skip("no build/fmus in this checkout")
    monkeypatch.delenv("GEOSMC_FMU_DIR", raising=False)
    monkeypatch.setattr(fbuild, "ensure_built", lambda quiet=True: tmp_path / "cache")
    assert default_fmu_dir() == checkout
    registered(toy_kit("toy_fmu_kit", kit_folder(tmp_path / "kit_fmus", ("FirstOrderLag",))))
    assert default_fmu_dir() == tmp_path / "cache"


def test_model_dir_finds_geosmcs_and_a_kits_model(tmp_path, registered):
    from geosmc.fmus.sources import model_dir, source_dir

    folder = kit_folder(tmp_path / "kit_fmus", ("FirstOrderLag",))
    registered(toy_kit("toy_fmu_kit", folder))
    assert model_dir("AngleReference") == source_dir() / "AngleReference"
    assert model_dir("FirstOrderLag") == folder.resolve() / "FirstOrderLag"
    with pytest.raises(KeyError, match="FirstOrderLag"):
        model_dir("NoSuchModel")
