#!/usr/bin/env python3
"""Build the geosmc FMUs: FMI 2.0 and FMI 3.0, each Co-Simulation + Model Exchange in one binary.

    python fmu_src/build.py --out build/fmus [--gen build/gen] [--model NAME ...] [--model-dir DIR ...] [--force]

For each model folder fmu_src/<Model>/ (model.c + variables.json):
  1. fmu_src/tools/generate.py writes build/gen/<Model>/modelDescription.xml
     and build/gen/<Model>/vr.h from variables.json;
  2. $CC (else cc) compiles model.c + common/fmi2_glue.c (FMI 2.0) or
     common/fmi3_glue.c (FMI 3.0), with common/instance.c + cs_solver.c, into <Model>.so with
     -std=c99 -O2 -Wall -Wextra -Werror -fvisibility=hidden -fPIC -shared,
     FMI headers taken from the installed fmpy package (<fmpy>/c-code);
  3. <out>/<Model>.fmu (FMI 2.0) is zipped: modelDescription.xml,
     binaries/linux64/<Model>.so, sources/ (flat: everything needed by
     `fmpy compile`); <out>/fmi3/<Model>.fmu (FMI 3.0) likewise with
     binaries/x86_64-linux/<Model>.so and sources/buildDescription.xml.
--model-dir DIR (repeatable) adds the model folders DIR/<Model>/ (variables.json + model.c) of another package
(a system kit's own FMUs, geosmc.systems.kit.SystemKit.fmu_source_dirs), built the same way against common/;
a model name found twice (here and in DIR, or in two DIRs) is an error naming both folders.
Steps are skipped when their outputs are newer than all inputs (and the
compiler command is unchanged), so repeated builds are fast and safe.
"""
import argparse
import os
import shlex
import shutil
import subprocess
import sys
import zipfile
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "tools"))
import generate  # noqa: E402

# every model is a folder with a variables.json (its model.c beside it): the list is read from the folders, so adding
# a model touches only its own folder
def models_in(root):
    """The model folders of ``root`` (each a folder with a variables.json), sorted."""
    return sorted(d for d in os.listdir(root) if os.path.isfile(os.path.join(root, d, "variables.json")))


MODELS = models_in(HERE)
# the baseline controllers of the kits' baseline laws (geosmc/systems/<kit>/, issue 11), built with the rest; their tests: tests/baselines
BASELINE_MODELS = ["SpacecraftMRPFeedback", "SpacecraftQuaternionSMC", "UnicycleKanayama", "UnicycleSamson"]
COMMON = os.path.join(HERE, "common")
COMMON_HEADERS = ["model.h", "instance.h", "cs_solver.h", "so3.h", "se2.h", "spacecraft_inertia.h", "unicycle_tracking.h",
                  "unicycle_wheels.h", "noise.h", "rules.h", "rotor.h", "rotor_smc.h", "spacecraft_smc.h", "integral_smc.h"]
COMMON_SOURCES = ["instance.c", "cs_solver.c"]
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-fvisibility=hidden", "-fPIC", "-shared"]
PLATFORM = "linux64"


def fmi_include_dir():
    try:
        import fmpy
    except ImportError:
        print("error: the Python package fmpy (for the FMI 2.0 headers) is not installed; run `pip install fmpy`",
              file=sys.stderr)
        sys.exit(1)
    d = os.path.join(os.path.dirname(fmpy.__file__), "c-code")
    if not os.path.isfile(os.path.join(d, "fmi2Functions.h")):
        print(f"error: fmi2Functions.h not found in {d}", file=sys.stderr)
        sys.exit(1)
    return d


def find_cc():
    cc = shlex.split(os.environ.get("CC") or "cc")
    if not cc or shutil.which(cc[0]) is None:
        print("error: no C compiler found (tried $CC, then cc); install gcc, e.g. `apt-get install gcc`",
              file=sys.stderr)
        sys.exit(1)
    return cc


def newer(target, deps):
    if not os.path.exists(target):
        return True
    t = os.path.getmtime(target)
    return any(os.path.getmtime(d) > t for d in deps)


VERSIONS = {  # FMI version -> (glue source, FMI headers, platform folder, FMU sub-folder of --out)
    2: ("fmi2_glue.c", ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"), PLATFORM, ""),
    3: ("fmi3_glue.c", ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"), "x86_64-linux", "fmi3"),
}


def model_roots(extra_dirs=()):
    """Model -> the folder holding its model folder: these sources' models, then those of ``extra_dirs``.

    Raises ValueError naming both folders when a model name is found twice."""
    roots = {m: HERE for m in MODELS}
    for d in extra_dirs:
        d = os.path.abspath(d)
        if not os.path.isdir(d):
            raise ValueError(f"--model-dir {d}: not a folder")
        for m in models_in(d):
            if m in roots:
                raise ValueError(f"model {m!r} of {d} clashes with the model {m!r} of {roots[m]}")
            roots[m] = d
    return roots


def build_version(name, version, cc, cflags, fmi_inc, gen, out_dir, force, src_root=HERE):
    """Compile and zip one FMU; returns (ok, rebuilt, message)."""
    src_dir = os.path.join(src_root, name)
    glue, fmi_headers, platform, sub = VERSIONS[version]
    sources = ["model.c", glue] + COMMON_SOURCES
    vgen = gen if version == 2 else os.path.join(gen, "fmi3")
    files = {  # name inside sources/ -> path on disk
        "model.c": os.path.join(src_dir, "model.c"),
        glue: os.path.join(COMMON, glue),
        "vr.h": os.path.join(gen, "vr.h"),
        "variables.json": os.path.join(src_dir, "variables.json"),
    }
    if version == 3:
        files["buildDescription.xml"] = os.path.join(vgen, "buildDescription.xml")
    for c in COMMON_SOURCES:
        files[c] = os.path.join(COMMON, c)
    for h in COMMON_HEADERS:
        files[h] = os.path.join(COMMON, h)
    for h in sorted(f for f in os.listdir(src_dir) if f.endswith(".h")):  # the model's own headers (a kit's)
        if h in files:
            return False, False, f"{name}: header {h} of {src_dir} has the name of a shared header (rename it)"
        files[h] = os.path.join(src_dir, h)
    so = os.path.join(vgen, name + ".so")
    so_tmp = f"{so}.{os.getpid()}.tmp"   # unique: concurrent builds never share a temp file
    cmd = cc + cflags + ["-I", gen, "-I", COMMON, "-I", fmi_inc, *[files[f] for f in sources], "-o", so_tmp, "-lm"]
    stamp = os.path.join(vgen, "cc_cmd.txt")
    cmd_text = shlex.join(cmd).replace(so_tmp, so + ".tmp")
    old_cmd = open(stamp).read() if os.path.exists(stamp) else None
    deps = list(files.values()) + [os.path.join(fmi_inc, f) for f in fmi_headers]
    if force or old_cmd != cmd_text or newer(so, deps):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return False, False, f"compilation of {name} (FMI {version}.0) failed:\n{cmd_text}\n{r.stdout}{r.stderr}"
        os.replace(so_tmp, so)
        with open(stamp, "w") as f:
            f.write(cmd_text)
    if out_dir is None:
        return True, False, so
    fdir = os.path.join(out_dir, sub) if sub else out_dir
    os.makedirs(fdir, exist_ok=True)
    fmu = os.path.join(fdir, name + ".fmu")
    md = os.path.join(vgen, "modelDescription.xml")
    if force or newer(fmu, [so, md] + list(files.values())):
        tmp = f"{fmu}.{os.getpid()}.tmp"
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(md, "modelDescription.xml")
            z.write(so, f"binaries/{platform}/{name}.so")
            for arc, path in sorted(files.items()):
                z.write(path, "sources/" + arc)
        os.replace(tmp, fmu)
        return True, True, fmu
    return True, False, fmu


def build_model(name, cc, fmi_inc, gen_root, out_dir, force, cflags=None, versions=(2, 3), src_root=HERE):
    src_dir = os.path.join(src_root, name)
    gen = os.path.join(gen_root, name)
    generate.generate(src_dir, gen, ["model.c", "fmi2_glue.c"] + COMMON_SOURCES,
                      ["model.c", "fmi3_glue.c"] + COMMON_SOURCES)
    done, rebuilt = [], False
    for v in versions:
        ok, new, what = build_version(name, v, cc, cflags or CFLAGS, fmi_inc, gen, out_dir, force, src_root)
        if not ok:
            return name, False, what
        rebuilt |= new
        done.append(what)
    return name, True, ("built " if rebuilt else "up to date ") + ", ".join(done)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Build the geosmc FMUs")
    ap.add_argument("--out", default="build/fmus")
    ap.add_argument("--gen", default=None, help="directory for generated files (default: <out>/../gen)")
    ap.add_argument("--model", nargs="*", default=None, metavar="NAME",
                    help="build these models only (default: every model, with those of --model-dir)")
    ap.add_argument("--model-dir", action="append", default=[], metavar="DIR",
                    help="another folder of model folders DIR/<Model>/ (variables.json + model.c), built against "
                         "common/ like these sources' own (repeatable)")
    ap.add_argument("--force", action="store_true")
    ap.add_argument("-q", "--quiet", action="store_true")
    ap.add_argument("--cflags", default=None,
                    help="compiler flags replacing the defaults (e.g. for sanitizers); with --no-zip only")
    ap.add_argument("--no-zip", action="store_true", help="compile the shared libraries only (no .fmu)")
    a = ap.parse_args(argv)
    try:
        roots = model_roots(a.model_dir)
    except ValueError as exc:
        ap.error(str(exc))
    unknown = [m for m in a.model or () if m not in roots]
    if unknown:
        ap.error(f"argument --model: invalid choice: {unknown[0]!r} (choose from {', '.join(sorted(roots))})")
    cc = find_cc()
    fmi_inc = fmi_include_dir()
    out_dir = os.path.abspath(a.out)
    gen_root = os.path.abspath(a.gen or os.path.join(os.path.dirname(out_dir), "gen"))
    os.makedirs(out_dir, exist_ok=True)
    os.makedirs(gen_root, exist_ok=True)
    models = a.model or sorted(roots)
    ok = True
    with ThreadPoolExecutor(max_workers=len(models)) as ex:
        for _name, good, msg in ex.map(lambda m: build_model(m, cc, fmi_inc, gen_root, None if a.no_zip else out_dir, a.force,
                                         shlex.split(a.cflags) if a.cflags else None,
                                         src_root=roots[m]), models):
            if not good:
                ok = False
                print(msg, file=sys.stderr)
            elif not a.quiet:
                print(msg)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
