"""Tests of the tables of docs/results.md (uavsec_analysis.tables) on the committed fixture, a tiny
campaign shaped like the paper's (LIL x T sweep; data/tiny.ini).

The numbers in every table are checked against the job groups read directly with h5py (not the
summary columns the tables read), and the page round trip: render, --check passes, a changed
number fails --check.
"""
import os
import re
import shutil
import subprocess
import sys

import h5py
import pytest

from conftest import ANALYSIS, FIXTURE, SOURCE, ee_ci95, positions_mean_ci95
from uavsec_analysis import reader, seal, tables


class TestTables:
    @pytest.fixture(autouse=True, scope="class")
    def campaign(self, request, tmp_path_factory):
        cls = request.cls
        cls.tmp = str(tmp_path_factory.mktemp("tables"))
        cls.results = os.path.join(cls.tmp, "paper.h5")
        shutil.copy(FIXTURE, cls.results)  # the paper tables read results/paper.h5
        cls.campaign = reader.read_campaign(cls.results)
        cls.raw = h5py.File(cls.results, "r")
        yield
        cls.raw.close()
        cls.campaign["file"].close()

    def job(self, algorithm, t_s, lil):
        for name, g in self.raw["jobs"].items():
            a = g.attrs["algorithm"]
            a = a.decode() if isinstance(a, bytes) else a
            if a == algorithm and g.attrs["t_s"] == t_s and g.attrs["sigma_rsi2_dbm"] == lil:
                return g
        raise KeyError((algorithm, t_s, lil))

    def test_ee_table_cells_are_the_jobs_true_ergodic_ee(self):
        lines = tables.ee_table(self.campaign).splitlines()
        assert len(lines) == 2 + 2 * 4
        for line in lines[2:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            lil, algorithm = float(cells[0].split()[0]), cells[1]
            for t, cell in zip([12.0, 20.0], cells[2:]):
                ee, ci = (float(x) for x in cell.split("±"))
                ev = self.job(algorithm, t, lil)["evaluation"]
                assert ee == pytest.approx(ev.attrs["ee_ergodic_bits_per_j"], abs=0.5)
                assert ci == pytest.approx(ee_ci95(ev), abs=0.05)

    def test_bound_gap_is_one_minus_bound_over_truth(self):
        lines = tables.bound_gap_table(self.campaign).splitlines()
        for line in lines[2:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            for lil, cell in zip([-80.0, -70.0], cells[1:]):
                lo, hi = (float(x) for x in cell.rstrip("%").split("–"))
                left = [1 - self.job(cells[0], t, lil).attrs["ee_bound_bits_per_j"]
                        / self.job(cells[0], t, lil)["evaluation"].attrs["ee_ergodic_bits_per_j"] for t in (12.0, 20.0)]
                assert lo == pytest.approx(100 * min(left), abs=0.051)
                assert hi == pytest.approx(100 * max(left), abs=0.051)

    def test_claims_energy_row_is_the_jobs_energy(self):
        row = [r for r in tables.claims_table(self.campaign).splitlines() if r.startswith("| P/BET uses")][0]
        for algorithm in ["P&T", "NJ/T", "NP/T", "P/BET"]:
            kj = float(re.search(re.escape(algorithm) + r" ([0-9.]+) kJ", row).group(1))
            assert kj == pytest.approx(self.job(algorithm, 20.0, -80.0).attrs["energy_j_total"] / 1e3, abs=0.051)
        energies = {a: self.job(a, 20.0, -80.0).attrs["energy_j_total"] for a in ["P&T", "NJ/T", "NP/T", "P/BET"]}
        expected = "holds" if max(energies, key=energies.get) == "P/BET" else "does not hold"
        assert row.rstrip().endswith(f"| {expected} |"), row

    def test_readme_round_trip_and_check_detects_drift(self):
        readme = os.path.join(self.tmp, "README.md")
        with open(readme, "w") as f:
            f.write("intro\n\n<!-- table: paper-ee -->\n<!-- /table -->\n\ntext\n\n"
                    "<!-- table: paper-bound-gap -->\nstale\n<!-- /table -->\n")
        script = os.path.join(ANALYSIS, "tables.py")
        run = lambda *extra: subprocess.run([sys.executable, script, "--results", self.tmp, "--readme", readme, *extra],
                                            capture_output=True, text=True)
        assert run("--check").returncode == 1
        assert run().returncode == 0
        assert run("--check").returncode == 0
        with open(readme) as f:
            text = f.read()
        assert "stale" not in text
        assert tables.ee_table(self.campaign) in text
        assert text.startswith("intro\n") and "\ntext\n" in text
        with open(readme, "w") as f:
            f.write(re.sub(r"(\d+) ±", lambda m: f"{int(m.group(1)) + 1} ±", text, count=1))
        assert run("--check").returncode == 1


    def test_own_starts_table_is_the_jobs_best_own_start_over_the_kept_design(self):
        lines = tables.own_starts_table(self.campaign).splitlines()
        assert len(lines) == 2 + 2  # header + LIL -80, -70
        for line in lines[2:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            lil = float(cells[0].split()[0])
            for t, cell in zip([12.0, 20.0], cells[1:]):
                ratio, kind = cell.split()
                g = self.job("P&T", t, lil)
                expected = g.attrs["own_best_ee_bound_bits_per_j"] / g.attrs["ee_bound_bits_per_j"]
                assert float(ratio) == pytest.approx(expected, abs=5e-6)
                won = g.attrs["winning_start_kind"]
                assert kind == "(" + (won.decode() if isinstance(won, bytes) else won) + ")"


def test_robustness_tables_are_the_jobs_of_each_truth_sweep(truth_sweep, raw):
    """Each cell of the robustness tables, recomputed from the job groups with h5py: the true EE
    (under an uncertain E the mean and 5% quantile of eve_ee_bits_per_j), * where finding slots
    exist, and the bound-EE excess with its CI and the finding slot counts."""
    import numpy as np

    f = raw(truth_sweep)
    campaign = reader.read_campaign(truth_sweep)
    try:
        ee_lines = tables.robustness_ee_table(campaign).splitlines()
        bound_lines = tables.robustness_bound_table(campaign).splitlines()
    finally:
        campaign["file"].close()
    assert ee_lines[0] == "| truth model | P&T | NJ/T |"
    keys = {"S-U K": "truth_su_k_db", "E radius": "truth_eve_radius_m", "truth_kappa": "truth_kappa"}

    def jobs(label, algorithm):
        """The job of the row's truth model: its own key at the value, every other key absent."""
        name = next(n for n in keys if label.startswith(n))
        key, value = keys[name], label[len(name) + 1:].split()[0]
        found = []
        for g in f["jobs"].values():
            a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
            if a["algorithm"] != algorithm or any(k in a for k in keys.values() if k != key):
                continue
            if (key not in a) if value == "LoS" else (key in a and a[key] == float(value)):
                found.append(g)
        assert len(found) == 1, (label, algorithm)
        return found[0]

    labels = [line.split(" | ")[0][2:] for line in ee_lines[2:]]
    assert labels == ["S-U K 0 dB", "S-U K LoS", "truth_kappa 2", "truth_kappa 3", "E radius 0 m", "E radius 25 m"]
    for ee_line, bound_line, label in zip(ee_lines[2:], bound_lines[2:], labels):
        for col, algorithm in enumerate(["P&T", "NJ/T"]):
            ev = jobs(label, algorithm)["evaluation"]
            slots = [len(ev[n]) if n in ev else 0 for n in ("finding_slots_u", "finding_slots_e")]
            if "eve_ee_bits_per_j" in ev:
                ee = ev["eve_ee_bits_per_j"][()]
                half = positions_mean_ci95(ev)
                want = f"{np.mean(ee):.0f} ± {half:.0f} (5%: {np.sort(ee)[4]:.0f})"
            else:
                mc = ev.attrs["ee_ergodic_bits_per_j"]
                want = f"{mc:.0f} ± {ee_ci95(ev):.0f}"
            if sum(slots) > 0:
                want += " *"
            if "eve_ee_bits_per_j" in ev:
                bound = jobs(label, algorithm).attrs["ee_bound_bits_per_j"]
                shared = 0.0 if "eve_ee_worst_bits_per_j" in ev.attrs else ev.attrs["ee_ergodic_stderr"]
                if np.any(bound - ev["eve_ee_bits_per_j"][()] > 5 * shared):
                    want += " †"
            assert ee_line.strip("| ").split(" | ")[1 + col] == want, label
            bound = jobs(label, algorithm).attrs["ee_bound_bits_per_j"]
            excess = bound - ev.attrs["ee_ergodic_bits_per_j"]  # at E's nominal position
            cell = bound_line.strip("| ").split(" | ")[1 + col]
            assert cell.startswith(f"{excess:+.0f} ± ") and cell.endswith(f" [{slots[0]}/{slots[1]}]"), label
    assert "*" in ee_lines[2]  # K = 0 dB: bound (5) fails somewhere (Jensen turned around)


def test_robustness_table_cells_stay_with_their_truth_model_when_a_job_is_missing(truth_sweep):
    """A failed job (here marked failed in the read summary) is a dash in its own cell; the
    algorithm's other cells keep their truth models."""
    campaign = reader.read_campaign(truth_sweep)
    try:
        whole = tables.robustness_ee_table(campaign).splitlines()
        s = campaign["summary"]
        victim = next(i for i in range(len(s["job_id"])) if s["algorithm"][i] == "NJ/T"
                      and s["truth_su_k_db"][i] == 0.0)
        s["status"] = s["status"].copy()
        s["status"][victim] = "failed"
        holed = tables.robustness_ee_table(campaign).splitlines()
    finally:
        campaign["file"].close()
    assert holed[2] == whole[2].rsplit(" | ", 1)[0] + " | – |"  # S-U K 0 dB: NJ/T is the last column
    assert holed[3:] == whole[3:]


def test_robustness_rows_of_a_product_sweep_name_the_truth_keys_they_hold(truth_product, raw):
    campaign = reader.read_campaign(truth_product)
    try:
        lines = tables.robustness_ee_table(campaign).splitlines()[2:]
    finally:
        campaign["file"].close()
    labels = [line.split(" | ")[0][2:] for line in lines]
    # The off-axis cell is its own job's (K = 0 dB, kappa = 3), recomputed with h5py.
    job = next(g for g in raw(truth_product)["jobs"].values()
               if g.attrs.get("truth_su_k_db") == 0.0 and g.attrs.get("truth_kappa") == 3.0)
    ev = job["evaluation"]
    assert lines[-1].split(" | ")[1].startswith(f"{ev.attrs['ee_ergodic_bits_per_j']:.0f} ± {ee_ci95(ev):.0f}")
    assert labels == ["S-U K 0 dB (truth_rsi_k_db = 10, truth_kappa = 2)",
                      "S-U K LoS (truth_rsi_k_db = 10, truth_kappa = 2)",
                      "truth_kappa 2 (truth_rsi_k_db = 10)", "truth_kappa 3 (truth_rsi_k_db = 10)",
                      # the product's model on neither key's line
                      "S-U K 0 dB, truth_kappa 3 (truth_rsi_k_db = 10)"]


def test_robustness_tables_of_a_campaign_without_truth_keys_are_an_error(tmp_path):
    """Not header-only tables with exit 0: exit 3 naming why."""
    shutil.copy(FIXTURE, tmp_path / "robustness.h5")
    readme = tmp_path / "README.md"
    readme.write_text("<!-- table: robustness-ee -->\n<!-- /table -->\n")
    r = subprocess.run([sys.executable, os.path.join(ANALYSIS, "tables.py"), "--results", str(tmp_path),
                        "--readme", str(readme)], capture_output=True, text=True)
    assert r.returncode == 3
    assert "sweeps no truth key" in r.stderr
    assert readme.read_text() == "<!-- table: robustness-ee -->\n<!-- /table -->\n"


def test_results_page_holds_every_table(tmp_path):
    """docs/results.md is the page tables.py rewrites by default, and it marks every table the tool
    makes: run where only a copy of the page exists, without campaign files, the tool leaves each
    table as it is and names it."""
    (tmp_path / "docs").mkdir()
    shutil.copy(os.path.join(SOURCE, "docs", "results.md"), tmp_path / "docs")
    r = subprocess.run([sys.executable, os.path.join(ANALYSIS, "tables.py"), "--results", str(tmp_path / "none"),
                        "--check"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(re.findall(r"^tables: left as is: ([\w-]+) ", r.stderr, re.M)) == sorted(tables.TABLES)


def test_robustness_table_marks_positions_below_the_bound_ee(truth_sweep, tmp_path):
    """† where the EE at some of E's positions falls below the bound EE (9) by more than 5
    standard errors: none in the fixture, then one position edited down to 0 bit/J."""
    path = tmp_path / "robustness.h5"
    shutil.copy(truth_sweep, path)
    campaign = reader.read_campaign(str(path))
    try:
        assert "†" not in tables.robustness_ee_table(campaign)
    finally:
        campaign["file"].close()
    with h5py.File(path, "r+") as f:
        job = next(g for g in f["jobs"].values() if "eve_ee_bits_per_j" in g["evaluation"]
                   and g.attrs["algorithm"] in ("P&T", b"P&T"))
        job["evaluation"]["eve_ee_bits_per_j"][3] = 0.0
        seal.seal(f)
    campaign = reader.read_campaign(str(path))
    try:
        lines = tables.robustness_ee_table(campaign).splitlines()
    finally:
        campaign["file"].close()
    marked = [line for line in lines if "†" in line]
    assert len(marked) == 1 and marked[0].startswith("| E radius 25 m | ")
    assert marked[0].split(" | ")[1].endswith(" †")  # the P&T cell, the first algorithm
