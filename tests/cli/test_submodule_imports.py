"""`from geosmc.scenarios import plots` (a submodule) does not walk the kits' moved names: the package's
``__getattr__`` (SystemKit.moved) used to import every kit's moved modules first — scipy.integrate through the
Python simulator, 1.1 s of each `geosmc simulate --backend fmu` and of each figure worker. Moved names still resolve."""
import subprocess
import sys


def test_importing_a_submodule_imports_no_moved_module():
    code = ("import sys; from geosmc.scenarios import plots, output, outdir; "
            "print(sorted(m for m in ('geosmc.simulate.simulator', 'scipy.integrate') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out


def test_moved_names_still_resolve():
    import geosmc.scenarios as sc

    assert callable(sc.paper_unicycle)
    try:
        sc.no_such_name_anywhere  # noqa: B018 (the attribute access is the test)
    except AttributeError as exc:
        assert "no_such_name_anywhere" in str(exc)
    else:
        raise AssertionError("expected AttributeError")
