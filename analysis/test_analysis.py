#!/usr/bin/python3
"""Tests of the analysis scripts on a smoke campaign written by the C++ side.

    UAVSEC_CLI=build/apps/uavsec /usr/bin/python3 analysis/test_analysis.py

Every expected figure exists and is a valid PNG/PDF; the data behind each figure, extracted by the
same functions the plots use, equals the HDF5 contents read directly with h5py. No pixel tests.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import figures  # noqa: E402
import uavsec_reader as reader  # noqa: E402

SOURCE = os.path.dirname(HERE)
CLI = os.environ.get("UAVSEC_CLI", os.path.join(SOURCE, "build", "apps", "uavsec"))


class Analysis(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="uavsec_analysis_")
        run_dir = os.path.join(cls.tmp, "smoke")
        cls.results = os.path.join(cls.tmp, "smoke.h5")
        smoke = os.path.join(SOURCE, "data", "campaigns", "smoke.ini")
        subprocess.run([CLI, "campaign", "run", smoke, "--out", run_dir, "--threads", "2", "--quiet"], check=True)
        subprocess.run([CLI, "campaign", "merge", run_dir, "--out", cls.results, "--quiet"], check=True)
        cls.figures = os.path.join(cls.tmp, "figures")
        cls.made = subprocess.run([sys.executable, os.path.join(HERE, "make_figures.py"), cls.results,
                                   "--out", cls.figures], check=True, capture_output=True, text=True)
        cls.campaign = reader.read_campaign(cls.results)
        cls.raw = h5py.File(cls.results, "r")

    @classmethod
    def tearDownClass(cls):
        cls.raw.close()
        cls.campaign["file"].close()
        shutil.rmtree(cls.tmp)

    def raw_job(self, algorithm, t_s, replication=0):
        s = self.raw["summary"]
        for i in range(len(s["job_id"])):
            if (s["algorithm"][i].decode() == algorithm and s["t_s"][i] == t_s and s["replication"][i] == replication):
                return self.raw["jobs"][f"job-{int(s['job_id'][i]):06d}"]
        raise KeyError((algorithm, t_s))

    def test_every_figure_is_a_valid_png_and_pdf(self):
        names = ["fig2_trajectories", "fig3a_energy", "fig3b_speed", "fig3c_ee_versus_t", "powers",
                 "jensen_tightness", "gain_versus_t"]
        for name in names:
            with open(os.path.join(self.figures, name + ".png"), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            with open(os.path.join(self.figures, name + ".pdf"), "rb") as f:
                head = f.read()
                self.assertTrue(head.startswith(b"%PDF-"), name)
                self.assertIn(b"%%EOF", head[-64:], name)
            self.assertGreater(os.path.getsize(os.path.join(self.figures, name + ".png")), 10_000)
        self.assertEqual(len(self.made.stdout.split()), 2 * len(names))

    def test_trajectory_data_is_the_designs_q(self):
        data, lil = figures.trajectories_data(self.campaign)
        self.assertEqual(set(data), {"P&T", "NJ/T", "NP/T"})
        for algorithm, by_t in data.items():
            self.assertEqual(sorted(by_t), [12.0, 20.0])
            for t, q in by_t.items():
                np.testing.assert_array_equal(q, self.raw_job(algorithm, t)["q_m"][()])
                self.assertEqual(q.shape, (int(t / 0.5) + 1, 2))

    def test_per_slot_data_matches_the_datasets(self):
        for field, group in [("energy_j", None), ("speed_mps", None), ("p_s_w", None), ("p_u_w", None),
                             ("gap_u", "evaluation"), ("gap_e", "evaluation")]:
            data, t_s, _ = figures.per_slot_data(self.campaign, field)
            self.assertEqual(t_s, 20.0)  # the largest T when 160 s is absent
            self.assertEqual(set(data), {"P&T", "NJ/T", "NP/T", "P/BET"})
            for algorithm, (t, values) in data.items():
                job = self.raw_job(algorithm, 20.0)
                expected = (job[group] if group else job)[field][()]
                np.testing.assert_array_equal(values, expected, err_msg=f"{field} {algorithm}")
                np.testing.assert_array_equal(t, 0.5 * np.arange(1, len(expected) + 1))

    def test_reference_speeds_come_from_the_cpp_model(self):
        speeds = figures.reference_speeds(self.campaign)
        self.assertAlmostEqual(speeds["minimum power"], 10.21, delta=0.01)  # Zeng et al. (2019)
        self.assertAlmostEqual(speeds["maximum range"], 18.30, delta=0.01)

    def test_ee_versus_t_data_matches_the_summary_and_the_jobs(self):
        data = figures.ee_versus_t_data(self.campaign)
        self.assertEqual({a for (_, a) in data}, {"P&T", "NJ/T", "NP/T", "P/BET"})
        for (_, algorithm), d in data.items():
            np.testing.assert_array_equal(d["t_s"], [12.0, 20.0])
            for i, t in enumerate(d["t_s"]):
                job = self.raw_job(algorithm, t)
                self.assertEqual(d["ee_bound"][i], job.attrs["ee_bound_bits_per_j"])
                self.assertEqual(d["ee_ergodic"][i], job["evaluation"].attrs["ee_ergodic_bits_per_j"])
                self.assertEqual(d["ci95"][i], 1.96 * job["evaluation"].attrs["ee_ergodic_stderr"])

    def test_gain_data_matches_the_comparison_table(self):
        data = figures.gain_data(self.campaign)
        c = self.raw["comparison"]
        rows = [i for i in range(len(c["point"])) if c["reference"][i].decode() == "P&T"]
        self.assertEqual(sum(len(d["t_s"]) for d in data.values()), len(rows))
        for i in rows:
            d = next(v for (_, b), v in data.items() if b == c["benchmark"][i].decode())
            j = list(d["t_s"]).index(c["t_s"][i])
            self.assertEqual(d["gain"][j], c["gain_rel"][i])
            self.assertEqual(d["ci95"][j], c["gain_rel_ci95"][i])

    def test_reader_refuses_foreign_and_newer_files(self):
        other = os.path.join(self.tmp, "other.h5")
        with h5py.File(other, "w") as f:
            f.attrs["format"] = "not-uavsec"
        with self.assertRaisesRegex(reader.FormatError, "not a uavsec format"):
            reader.open_file(other)
        newer = os.path.join(self.tmp, "newer.h5")
        with h5py.File(newer, "w") as f:
            f.attrs["format"] = "uavsec-design"
            f.attrs["format_version"] = 99
        with self.assertRaisesRegex(reader.FormatError, "version 99"):
            reader.open_file(newer)
        text = os.path.join(self.tmp, "text.h5")
        with open(text, "w") as f:
            f.write("hello")
        with self.assertRaisesRegex(reader.FormatError, "not an HDF5 file"):
            reader.open_file(text)
        with self.assertRaisesRegex(reader.FormatError, "expected"):
            reader.read_campaign(os.path.join(self.tmp, "smoke", "jobs", "job-000000.h5"))
        bad = subprocess.run([sys.executable, os.path.join(HERE, "make_figures.py"), other], capture_output=True,
                             text=True)
        self.assertEqual(bad.returncode, 3)
        self.assertIn("not a uavsec format", bad.stderr)

    def test_reader_reads_design_and_job_files(self):
        design = reader.read_design(reader.open_file(os.path.join(self.tmp, "smoke", "jobs", "job-000001.h5")))
        self.assertEqual(design["algorithm"], "NJ/T")
        self.assertEqual(design["q_m"].shape[1], 2)
        self.assertIn("rate_u_mc", design["evaluation"])
        np.testing.assert_array_equal(design["p_u_w"], 0.0)  # NJ/T never jams


if __name__ == "__main__":
    unittest.main(verbosity=2)
