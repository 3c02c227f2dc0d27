"""The campaign workers' malloc settings (geosmc.campaign.malloc): without them a fresh process takes hundreds of
page faults per run (glibc hands a run's freed arrays back to the OS and zero-fills them again on the next run);
with them none after the first runs, and the rows are the same bitwise."""
import json
import subprocess
import sys

import pytest

from geosmc.campaign.malloc import glibc_version

pytestmark = pytest.mark.skipif(glibc_version() is None, reason="mallopt settings are glibc's")

PROBE = r"""
import json, resource, sys
from geosmc.campaign.malloc import tune_malloc
from geosmc.campaign.running import run_batch
from geosmc.spec import load_spec
tuned = tune_malloc() if sys.argv[2] == "tuned" else False
spec = load_spec("spacecraft_almost_global", ["run.t_end=300.0"])
run_batch(spec.data, 99, range(2), sys.argv[1])  # FMUs loaded, arrays allocated once
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
rows = run_batch(spec.data, 0, range(6), sys.argv[1])
f1 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
print(json.dumps({"tuned": tuned, "faults_per_run": (f1 - f0) / 6,
                  "rows": [{k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows]}))
"""


def _probe(fmu_dir, mode):
    out = subprocess.run([sys.executable, "-c", PROBE, str(fmu_dir), mode], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_tuned_malloc_removes_the_page_faults_per_run_and_changes_no_row(fmu_dir):
    plain, tuned = _probe(fmu_dir, "plain"), _probe(fmu_dir, "tuned")
    assert tuned["tuned"] is True and plain["tuned"] is False
    assert plain["faults_per_run"] > 50, plain["faults_per_run"]  # the churn this module removes (413 measured)
    assert tuned["faults_per_run"] < 2, tuned["faults_per_run"]
    assert tuned["rows"] == plain["rows"]  # floats compared by repr: bitwise
