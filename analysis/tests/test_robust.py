"""Robust against nominal designs on the committed fixture data/robust.h5: P&T, NP/T and P/BET
planned for E in discs of 0 and 20 m, evaluated with E known and in a disc of 20 m, and on small
campaigns this build runs. Points that differ only
in the planning radius share their stream; the paired differences of uavsec_analysis.robust agree
with `campaign compare`'s (an independent implementation) on the pairs compare makes; the tables
hold the files' numbers."""
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import ANALYSIS, SCENARIO, run_campaign
from uavsec_analysis import reader, robust, tables

SCRIPT = os.path.join(ANALYSIS, "examples", "robust_table.py")


# The committed fixture (data/robust.ini, rewritten by data/regenerate.sh).
ROBUST_FIXTURE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "robust.h5")


@pytest.fixture(scope="module")
def campaign_file():
    return ROBUST_FIXTURE


@pytest.fixture
def campaign(campaign_file):
    c = reader.read_campaign(campaign_file)
    yield c
    c["file"].close()


def _evaluation(campaign, algorithm, plan_r, truth_r):
    s = campaign["summary"]
    rows = np.flatnonzero((s["algorithm"] == algorithm) & (s["eve_radius_m"] == plan_r) &
                          (s["truth_eve_radius_m"] == truth_r))
    assert len(rows) == 1
    return campaign["file"]["jobs"][f"job-{int(s['job_id'][rows[0]]):06d}"]["evaluation"]


def test_designs_planned_for_other_radii_draw_the_same_fading_and_positions(campaign):
    """P/BET plans for the nominal E whatever the radius: its two designs are one, and on a shared
    stream their evaluations are the same bit for bit. Robust and nominal P&T see the same E."""
    for truth_r in (0.0, 20.0):
        a, b = _evaluation(campaign, "P/BET", 0.0, truth_r), _evaluation(campaign, "P/BET", 20.0, truth_r)
        assert a.attrs["stream"] == b.attrs["stream"]
        for name in a:
            assert np.array_equal(a[name][()], b[name][()]), name
    x, y = _evaluation(campaign, "P&T", 20.0, 20.0), _evaluation(campaign, "P&T", 0.0, 20.0)
    assert np.array_equal(x["eve_x_m"][()], y["eve_x_m"][()])
    assert np.array_equal(x["eve_y_m"][()], y["eve_y_m"][()])
    assert not np.array_equal(x["eve_ee_bits_per_j"][()], y["eve_ee_bits_per_j"][()])


def test_paired_differences_are_those_of_campaign_compare(campaign):
    """P&T against NP/T of one point: at E's nominal position compare pairs by batch means, over
    E's positions by positions plus their shared Monte Carlo error; the module's functions give
    its numbers."""
    c = campaign["comparison"]
    checked = 0
    for truth_r in (0.0, 20.0):
        x = robust._job(campaign, _evaluation(campaign, "P&T", 0.0, truth_r).parent.attrs["job_id"])
        y = robust._job(campaign, _evaluation(campaign, "NP/T", 0.0, truth_r).parent.attrs["job_id"])
        row = np.flatnonzero((c["reference"] == "P&T") & (c["benchmark"] == "NP/T") &
                             (c["eve_radius_m"] == 0.0) & (c["truth_eve_radius_m"] == truth_r))
        assert len(row) == 1
        diff, half = robust.nominal_difference(x, y) if truth_r == 0 else robust.mean_difference(x, y)
        assert c["diff_method"][row[0]] == ("batch means" if truth_r == 0 else "positions")
        assert np.isclose(diff, c["diff_bits_per_j"][row[0]], rtol=1e-12)
        assert np.isclose(half, c["diff_ci95"][row[0]], rtol=1e-9)
        checked += 1
    assert checked == 2


def test_the_tail_difference_is_the_quantiles_difference_and_a_shift_has_only_monte_carlo_error(campaign):
    x = robust._job(campaign, _evaluation(campaign, "P&T", 20.0, 20.0).parent.attrs["job_id"])
    y = robust._job(campaign, _evaluation(campaign, "P&T", 0.0, 20.0).parent.attrs["job_id"])
    diff, half = robust.tail_difference(x, y)
    ax, ay = _evaluation(campaign, "P&T", 20.0, 20.0).attrs, _evaluation(campaign, "P&T", 0.0, 20.0).attrs
    assert diff == ax["eve_ee_q05_bits_per_j"] - ay["eve_ee_q05_bits_per_j"]
    assert half > 0
    shifted = dict(x, eve_ee=x["eve_ee"] - 7.0, batches=x["batches"] - 7.0)
    d, h = robust.tail_difference(x, shifted)
    assert np.isclose(d, 7.0, rtol=1e-12)
    assert h == pytest.approx(0.0, abs=1e-9)  # no spread: the batches shift too


def test_unpaired_jobs_are_refused(campaign):
    x = robust._job(campaign, _evaluation(campaign, "P&T", 20.0, 20.0).parent.attrs["job_id"])
    other = dict(x, batch_samples=x["batch_samples"][:-1], batches=x["batches"][:-1])
    with pytest.raises(ValueError, match="not paired"):
        robust.nominal_difference(x, other)
    one = dict(x, batch_samples=x["batch_samples"][:1], batches=x["batches"][:1])
    with pytest.raises(ValueError, match="2 batches"):
        robust.nominal_difference(one, one)


def test_the_pairs_table_holds_the_paired_differences(campaign):
    lines = tables.robust_pairs_table(campaign).splitlines()
    assert lines[0].startswith("| T (s) | algorithm | planned for r (m) | at nominal E | 5% quantile, E in 20 m")
    body = lines[2:]
    assert [line.split(" | ")[1] for line in body] == ["P&T", "NP/T", "P/BET"]
    for line in body:
        algorithm = line.split(" | ")[1]
        x = robust._job(campaign, _evaluation(campaign, algorithm, 20.0, 20.0).parent.attrs["job_id"])
        y = robust._job(campaign, _evaluation(campaign, algorithm, 0.0, 20.0).parent.attrs["job_id"])
        price = "{:+.0f} ± {:.1f}".format(*robust.nominal_difference(x, y))
        tail = "{:+.0f} ± {:.1f}".format(*robust.tail_difference(x, y))
        assert line == f"| 12 | {algorithm} | 20 | {price} | {tail} | {x['worst'] - y['worst']:+.0f} |"
    # P/BET's designs are one design: no price, no gain.
    assert body[2] == "| 12 | P/BET | 20 | +0 ± 0.0 | +0 ± 0.0 | +0 |"


def test_the_designs_table_holds_each_jobs_numbers(campaign_file):
    out = subprocess.run([sys.executable, SCRIPT, campaign_file], check=True, capture_output=True, text=True).stdout
    with h5py.File(campaign_file, "r") as f:
        for name in f["jobs"]:
            job = f["jobs"][name]
            if job.attrs["algorithm"] not in ("P&T", b"P&T") or job["evaluation"].attrs.get("truth_eve_radius_m", 0) == 0:
                continue
            a = job["evaluation"].attrs
            row = (f"| 12 | {float(job.attrs.get('eve_radius_m', 0.0)):.0f} | 20 | "
                   f"{a['ee_ergodic_bits_per_j']:.0f} ± ")
            matches = [line for line in out.splitlines() if line.startswith(row)]
            assert len(matches) == 1, (row, out)
            assert matches[0].endswith(f"| {a['eve_ee_worst_bits_per_j']:.0f} |")


def test_the_worst_position_is_no_higher_than_any_drawn_one(campaign_file):
    with h5py.File(campaign_file, "r") as f:
        for name in f["jobs"]:
            e = f["jobs"][name]["evaluation"]
            if "eve_ee_bits_per_j" not in e:
                continue
            ee = e["eve_ee_bits_per_j"][()]
            a = e.attrs
            assert a["eve_ee_worst_bits_per_j"] <= ee.min()
            assert np.isclose(a["eve_ee_mean_bits_per_j"], ee.mean(), rtol=1e-12)
            assert ee.min() <= a["eve_ee_q05_bits_per_j"] <= a["eve_ee_q50_bits_per_j"] <= ee.max()
            # The worst position lies in the disc around E's estimate.
            x, y = a["eve_ee_worst_x_m"], a["eve_ee_worst_y_m"]
            assert np.hypot(x - 200.0, y - 0.0) <= 20.0 + 1e-9


def test_the_figure_draws_the_paired_differences(campaign, tmp_path):
    from uavsec_analysis import figures

    data = figures.robust_data(campaign)
    assert sorted(data) == [((12.0,), "NP/T"), ((12.0,), "P&T"), ((12.0,), "P/BET")]
    x = robust._job(campaign, _evaluation(campaign, "P&T", 20.0, 20.0).parent.attrs["job_id"])
    y = robust._job(campaign, _evaluation(campaign, "P&T", 0.0, 20.0).parent.attrs["job_id"])
    x0 = robust._job(campaign, _evaluation(campaign, "P&T", 20.0, 0.0).parent.attrs["job_id"])
    y0 = robust._job(campaign, _evaluation(campaign, "P&T", 0.0, 0.0).parent.attrs["job_id"])
    radii, diffs, halves = data[((12.0,), "P&T")][20.0]
    assert radii.tolist() == [0.0, 20.0]
    assert (diffs[0], halves[0]) == robust.nominal_difference(x0, y0)
    assert (diffs[1], halves[1]) == robust.tail_difference(x, y)
    assert [os.path.basename(p) for p in figures.plot_robust(campaign, str(tmp_path))] == \
        ["robust_versus_truth_eve_radius_m.png", "robust_versus_truth_eve_radius_m.pdf"]


def _small(tmp_path_factory, name, sweep, extra=""):
    ini = (f"[campaign]\nname = {name}\nscenario = {SCENARIO}\nalgorithms = P&T\nseed = 5\n"
           f"samples_per_slot = 131072\nflights = 0\n{extra}\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\n"
           f"qf_x_m = 50\nqf_y_m = 200\nt_s = 12\ndt_s = 1\n\n[sweep]\n{sweep}")
    return run_campaign(tmp_path_factory, name, ini)[0]


def test_each_other_sweep_value_pairs_within_itself(tmp_path_factory):
    """A second scenario sweep (LIL) and no truth key: each LIL's robust design pairs with its own
    nominal twin, in its own row; no row needs E's positions."""
    path = _small(tmp_path_factory, "robust-lil", "sigma_rsi2_dbm = -80 -70\neve_radius_m = 0 20\n")
    c = reader.read_campaign(path)
    try:
        s = c["summary"]
        lines = tables.robust_pairs_table(c).splitlines()
        assert lines[0] == "| T (s) | sigma_rsi2_dbm | algorithm | planned for r (m) | at nominal E |"
        assert len(lines) == 4
        def job(lil, radius):
            (i,) = np.flatnonzero((s["sigma_rsi2_dbm"] == lil) & (s["eve_radius_m"] == radius))
            return robust._job(c, s["job_id"][i])

        for lil, line in zip((-80.0, -70.0), lines[2:]):
            price = "{:+.0f} ± {:.1f}".format(*robust.nominal_difference(job(lil, 20.0), job(lil, 0.0)))
            assert line == f"| 12 | {lil:g} | P&T | 20 | {price} |"
        assert len(tables.robust_designs_table(c).splitlines()) == 2  # E known: no row
    finally:
        c["file"].close()


def test_a_truth_model_without_a_radius_is_its_own_group(tmp_path_factory):
    """A union truth sweep: the model with truth_kappa = 2.5 (E known, radius absent) is paired within
    itself at E's nominal position, never drawn as the E-in-a-disc model's price."""
    path = _small(tmp_path_factory, "robust-union", "eve_radius_m = 0 20\ntruth_eve_radius_m = 20\n"
                  "truth_kappa = 2.5\n", "truth_sweep = union\n")
    c = reader.read_campaign(path)
    try:
        from uavsec_analysis import figures

        data = figures.robust_data(c)
        assert sorted(data, key=str) == sorted([((12.0, None), "P&T"), ((12.0, 2.5), "P&T")], key=str)
        assert data[((12.0, None), "P&T")][20.0][0].tolist() == [20.0]
        assert data[((12.0, 2.5), "P&T")][20.0][0].tolist() == [0.0]
        assert len(tables.robust_designs_table(c).splitlines()) == 4  # 2 designs under E in 20 m
    finally:
        c["file"].close()


def test_files_that_cannot_pair_are_refused_by_name():
    from uavsec_analysis import figures

    def campaign(radii):
        return {"sweep_keys": ["eve_radius_m"], "summary": {"eve_radius_m": np.array(radii),
                                                            "status": np.array(["ok"] * len(radii))}}
    with pytest.raises(ValueError, match="merged by a uavsec whose planning radii did not share streams"):
        robust.pairs(campaign([np.nan, 20.0]))
    with pytest.raises(ValueError, match="needs eve_radius_m = 0 and a radius > 0"):
        robust.pairs(campaign([10.0, 20.0]))
    with pytest.raises(figures.CannotDraw, match="robust_versus_truth_eve_radius_m: .*did not share streams"):
        figures.robust_data(campaign([np.nan, 20.0]))
