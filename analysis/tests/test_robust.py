"""The robust-design table (analysis/examples/robust_table.py) on a small campaign this build runs:
designs planned for E in discs of 0 and 20 m, evaluated with E in a disc of 20 m. Its rows are the
files' own numbers, and the exact per-position EEs obey what their order says."""
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import ANALYSIS, SCENARIO, run_campaign

SCRIPT = os.path.join(ANALYSIS, "examples", "robust_table.py")


@pytest.fixture(scope="module")
def robust(tmp_path_factory):
    ini = (f"[campaign]\nname = robust-small\nscenario = {SCENARIO}\nalgorithms = P&T NP/T\nseed = 5\n"
           "samples_per_slot = 4096\nflights = 0\n\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\n"
           "qf_x_m = 50\nqf_y_m = 200\nt_s = 12\ndt_s = 1\n\n[sweep]\neve_radius_m = 0 20\n"
           "truth_eve_radius_m = 20\n")
    return run_campaign(tmp_path_factory, "robust", ini)[0]


def test_the_table_holds_each_jobs_numbers(robust):
    out = subprocess.run([sys.executable, SCRIPT, robust], check=True, capture_output=True, text=True).stdout
    lines = out.splitlines()[2:]
    with h5py.File(robust, "r") as f:
        jobs = [f["jobs"][n] for n in sorted(f["jobs"])]
        assert len(lines) == len(jobs) == 4
        for job in jobs:
            e = job["evaluation"].attrs
            radius = float(job.attrs.get("eve_radius_m", 0.0))
            algorithm = job.attrs["algorithm"]
            algorithm = algorithm.decode() if isinstance(algorithm, bytes) else algorithm
            row = f"| 12 | {algorithm} | {radius:.0f} | 20 | {e['ee_ergodic_bits_per_j']:.0f} +- "
            matches = [line for line in lines if line.startswith(row)]
            assert len(matches) == 1, (row, lines)
            assert matches[0].endswith(f"| {e['eve_ee_worst_bits_per_j']:.0f} |")


def test_the_worst_position_is_no_higher_than_any_drawn_one(robust):
    with h5py.File(robust, "r") as f:
        for name in f["jobs"]:
            e = f["jobs"][name]["evaluation"]
            ee = e["eve_ee_bits_per_j"][()]
            a = e.attrs
            assert a["eve_ee_worst_bits_per_j"] <= ee.min()
            assert np.isclose(a["eve_ee_mean_bits_per_j"], ee.mean(), rtol=1e-12)
            assert ee.min() <= a["eve_ee_q05_bits_per_j"] <= a["eve_ee_q50_bits_per_j"] <= ee.max()
            # The worst position lies in the disc around E's estimate.
            x, y = a["eve_ee_worst_x_m"], a["eve_ee_worst_y_m"]
            assert np.hypot(x - 200.0, y - 0.0) <= 20.0 + 1e-9
