"""Side-by-side comparison of the geometric SMC and the baselines on one scenario spec, nominal and robust."""
from .metrics import metrics, settling_time
from .run import compare, run_one, table_markdown, write_csv
from .scenario import Scenario, build_scenario, load_spec, make_controllers

__all__ = ["compare", "run_one", "table_markdown", "write_csv", "metrics", "settling_time", "Scenario",
           "build_scenario", "load_spec", "make_controllers"]
