#!/usr/bin/python3
"""Tests of analysis/tables.py on a tiny campaign shaped like the paper's (LIL x T sweep).

    UAVSEC_CLI=build/apps/uavsec /usr/bin/python3 analysis/test_tables.py

The numbers in every table are checked against the job groups read directly with h5py (not the
summary columns the tables read), and the README round trip: render, --check passes, a changed
number fails --check.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import tables  # noqa: E402
import uavsec_reader as reader  # noqa: E402

SOURCE = os.path.dirname(HERE)
CLI = os.environ.get("UAVSEC_CLI", os.path.join(SOURCE, "build", "apps", "uavsec"))

CAMPAIGN = f"""[campaign]
name = tables-test
scenario = {os.path.join(SOURCE, "data", "scenarios", "paper.ini")}
algorithms = P&T NJ/T NP/T P/BET
seed = 11
samples_per_slot = 65536
flights = 0

[scenario]
q0_x_m = 50
q0_y_m = -200
qf_x_m = 50
qf_y_m = 200

[sweep]
sigma_rsi2_dbm = -80 -70
t_s = 12 20
"""


class Tables(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="uavsec_tables_")
        ini = os.path.join(cls.tmp, "paper.ini")
        with open(ini, "w") as f:
            f.write(CAMPAIGN)
        run_dir = os.path.join(cls.tmp, "run")
        cls.results = os.path.join(cls.tmp, "paper.h5")
        subprocess.run([CLI, "campaign", "run", ini, "--out", run_dir, "--threads", "2", "--quiet"], check=True)
        subprocess.run([CLI, "campaign", "merge", run_dir, "--out", cls.results, "--quiet"], check=True)
        cls.campaign = reader.read_campaign(cls.results)
        cls.raw = h5py.File(cls.results, "r")

    @classmethod
    def tearDownClass(cls):
        cls.raw.close()
        cls.campaign["file"].close()
        shutil.rmtree(cls.tmp)

    def job(self, algorithm, t_s, lil):
        for name, g in self.raw["jobs"].items():
            a = g.attrs["algorithm"]
            a = a.decode() if isinstance(a, bytes) else a
            if a == algorithm and g.attrs["t_s"] == t_s and g.attrs["sigma_rsi2_dbm"] == lil:
                return g
        raise KeyError((algorithm, t_s, lil))

    def test_ee_table_cells_are_the_jobs_true_ergodic_ee(self):
        lines = tables.ee_table(self.campaign).splitlines()
        self.assertEqual(len(lines), 2 + 2 * 4)
        for line in lines[2:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            lil, algorithm = float(cells[0].split()[0]), cells[1]
            for t, cell in zip([12.0, 20.0], cells[2:]):
                ee, ci = (float(x) for x in cell.split("±"))
                ev = self.job(algorithm, t, lil)["evaluation"].attrs
                self.assertAlmostEqual(ee, ev["ee_ergodic_bits_per_j"], delta=0.5)
                self.assertGreater(ci, 0)

    def test_bound_gap_is_one_minus_bound_over_truth(self):
        lines = tables.bound_gap_table(self.campaign).splitlines()
        for line in lines[2:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            for lil, cell in zip([-80.0, -70.0], cells[1:]):
                lo, hi = (float(x) for x in cell.rstrip("%").split("–"))
                left = [1 - self.job(cells[0], t, lil).attrs["ee_bound_bits_per_j"]
                        / self.job(cells[0], t, lil)["evaluation"].attrs["ee_ergodic_bits_per_j"] for t in (12.0, 20.0)]
                self.assertAlmostEqual(lo, 100 * min(left), delta=0.051)
                self.assertAlmostEqual(hi, 100 * max(left), delta=0.051)

    def test_claims_energy_row_is_the_jobs_energy(self):
        row = [r for r in tables.claims_table(self.campaign).splitlines() if r.startswith("| P/BET uses")][0]
        for algorithm in ["P&T", "NJ/T", "NP/T", "P/BET"]:
            kj = float(re.search(re.escape(algorithm) + r" ([0-9.]+) kJ", row).group(1))
            self.assertAlmostEqual(kj, self.job(algorithm, 20.0, -80.0).attrs["energy_j_total"] / 1e3, delta=0.051)
        energies = {a: self.job(a, 20.0, -80.0).attrs["energy_j_total"] for a in ["P&T", "NJ/T", "NP/T", "P/BET"]}
        expected = "holds" if max(energies, key=energies.get) == "P/BET" else "does not hold"
        self.assertTrue(row.rstrip().endswith(f"| {expected} |"), row)

    def test_readme_round_trip_and_check_detects_drift(self):
        readme = os.path.join(self.tmp, "README.md")
        with open(readme, "w") as f:
            f.write("intro\n\n<!-- table: paper-ee -->\n<!-- /table -->\n\ntext\n\n"
                    "<!-- table: paper-bound-gap -->\nstale\n<!-- /table -->\n")
        script = os.path.join(HERE, "tables.py")
        run = lambda *extra: subprocess.run([sys.executable, script, "--results", self.tmp, "--readme", readme, *extra],
                                            capture_output=True, text=True)
        self.assertEqual(run("--check").returncode, 1)
        self.assertEqual(run().returncode, 0)
        self.assertEqual(run("--check").returncode, 0)
        with open(readme) as f:
            text = f.read()
        self.assertNotIn("stale", text)
        self.assertIn(tables.ee_table(self.campaign), text)
        self.assertTrue(text.startswith("intro\n") and "\ntext\n" in text)
        with open(readme, "w") as f:
            f.write(re.sub(r"(\d+) ±", lambda m: f"{int(m.group(1)) + 1} ±", text, count=1))
        self.assertEqual(run("--check").returncode, 1)


if __name__ == "__main__":
    unittest.main()
