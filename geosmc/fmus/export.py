"""``geosmc fmus --out DIR``: the FMUs and the SSP files of the closed loops, for other tools.

DIR/fmi2/<Model>.fmu + <Model>_ref.csv, DIR/fmi3/<Model>.fmu + <Model>_ref.csv (geosmc's models and the registered
kits' own, ``geosmc.fmus.sources.models``), DIR/ssp/<scenario>.ssp for every built-in scenario and every extra spec.
Written into a temporary folder renamed into place (complete or absent).
"""
from __future__ import annotations

import shutil
from pathlib import Path

from .sources import models



def builtin_scenarios() -> tuple:
    """The built-in specs exported as .ssp: each kit with FMUs, its ``export_specs`` (default its demo specs)."""
    from ..systems import kit

    return tuple(n for k in kit.kits() if k.fmu_roles
                 for n in (k.export_specs if k.export_specs is not None else k.demo_specs))


def __getattr__(name):
    if name == "BUILTIN_SCENARIOS":  # kept for existing callers
        return builtin_scenarios()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def export(out, specs=(), quiet: bool = True) -> dict:
    """Write the export into ``out``; specs: extra spec sources (paths or names). Returns {'fmi2': [...], ...}."""
    from ..scenarios.outdir import OutputFolder
    from ..spec import SpecError, load_spec
    from .build import ensure_built
    from .ssp import write_ssp

    loaded = [load_spec(n) for n in builtin_scenarios()]
    for s in specs:
        spec = load_spec(s, ["run.backend=fmu"])  # a reference or controller without an FMU is a SpecError here
        if spec.name in [x.name for x in loaded]:
            raise SpecError(f"--spec {s}: its name {spec.name!r} is already an exported scenario; rename the file")
        loaded.append(spec)
    folder = OutputFolder(out)
    written = {"fmi2": [], "fmi3": [], "ssp": []}
    try:
        src = ensure_built(quiet=quiet)
        with folder as tmp:
            for sub, d in (("fmi2", src), ("fmi3", src / "fmi3")):
                (tmp / sub).mkdir()
                for m in models():
                    for f in (f"{m}.fmu", f"{m}_ref.csv"):
                        shutil.copyfile(d / f, tmp / sub / f)
                    written[sub].append(Path(out) / sub / f"{m}.fmu")
            (tmp / "ssp").mkdir()
            for spec in loaded:
                write_ssp(spec, src, tmp / "ssp" / f"{spec.name}.ssp")
                written["ssp"].append(Path(out) / "ssp" / f"{spec.name}.ssp")
    except BaseException:
        folder.discard()
        raise
    return written
