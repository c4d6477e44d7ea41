"""The figures on campaigns of every sweep shape: the data behind each line, extracted by the same
functions the plots use, equals the HDF5 contents read directly with h5py from the job groups (not
the summary table the figures read); no line holds jobs of different values of a swept key, and
every ok job of replication 0 appears exactly once. Files are checked as valid PNG/PDF; no pixel tests.
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

from conftest import ANALYSIS, FIXTURE, ee_ci95, positions_mean_ci95
from uavsec_analysis import figures, reader, seal

MAKE_FIGURES = os.path.join(ANALYSIS, "make_figures.py")


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


_RAW_JOBS = {}


def raw_jobs(f):
    """Every job group with its attributes, read with h5py only (once per open file)."""
    key = (f.filename, f.id.id)
    if key not in _RAW_JOBS:
        _RAW_JOBS[key] = [(g, {k: text(v) if isinstance(v, (bytes, str)) else v for k, v in g.attrs.items()})
                          for g in f["jobs"].values()]
    return _RAW_JOBS[key]


def raw_job(f, algorithm, replication=0, **equal):
    found = [g for g, a in raw_jobs(f) if a["algorithm"] == algorithm and a["replication"] == replication
             and a["status"] == "ok" and all(a[k] == v for k, v in equal.items())]
    assert len(found) == 1, (algorithm, equal, len(found))
    return found[0]


def sweep(f):
    return [text(k) for k in f["sweep_keys"][()]]


def ok_jobs_of_replication_0(f, algorithms=None):
    """Every ok job of replication 0, or only those of `algorithms`."""
    return [a for _, a in raw_jobs(f) if a["status"] == "ok" and a["replication"] == 0
            and (algorithms is None or a["algorithm"] in algorithms)]


def trajectory_algorithms(f):
    """The algorithms the file's registry table marks as optimizing the trajectory (raw h5py)."""
    g = f["algorithms"]
    return [text(n) for n, t in zip(g["name"][()], g["trajectory_block"][()]) if t]


def check_ee_lines(campaign, f, x):
    """Every point of every EE line is the job with that algorithm, x and panel values."""
    data = figures.ee_versus_data(campaign, x)
    others = [k for k in sweep(f) if k != x]
    drawn = 0
    for combo, lines in data:
        assert list(combo) == others
        for algorithm, d in lines.items():
            assert len(np.unique(d["x"])) == len(d["x"]), "a line visits one x twice"
            assert np.all(np.diff(d["x"]) > 0)
            for i, xv in enumerate(d["x"]):
                job = raw_job(f, algorithm, **combo, **{x: xv})
                assert d["ee_bound"][i] == job.attrs["ee_bound_bits_per_j"]
                assert d["ee_ergodic"][i] == job["evaluation"].attrs["ee_ergodic_bits_per_j"]
                assert d["ci95"][i] == pytest.approx(ee_ci95(job["evaluation"]), rel=1e-8)
                drawn += 1
    assert drawn == len(ok_jobs_of_replication_0(f))
    return data


def check_gain_lines(campaign, f, x, reference="P&T"):
    data = figures.gain_data(campaign, x, reference)
    c = f["comparison"]
    others = [k for k in sweep(f) if k != x]
    rows = [i for i in range(len(c["point"])) if text(c["reference"][i]) == reference]
    drawn = 0
    for combo, lines in data:
        assert list(combo) == others
        for benchmark, d in lines.items():
            for j, xv in enumerate(d["x"]):
                match = [i for i in rows if text(c["benchmark"][i]) == benchmark and c[x][i] == xv
                         and all(c[k][i] == v for k, v in combo.items())]
                assert len(match) == 1
                assert d["gain"][j] == c["gain_rel"][match[0]]
                assert d["ci95"][j] == c["gain_rel_ci95"][match[0]]
                drawn += 1
    assert drawn == len(rows)


def check_per_slot(campaign, f, field, group=None):
    t_s, data = figures.per_slot_data(campaign, field)
    others = [k for k in sweep(f) if k != "t_s"]
    fixed_t = {"t_s": t_s} if "t_s" in sweep(f) else {}
    for combo, lines in data:
        assert list(combo) == others
        assert set(lines) == {a["algorithm"] for a in ok_jobs_of_replication_0(f)
                              if a["t_s"] == t_s and all(a[k] == v for k, v in combo.items())}
        for algorithm, (t, values) in lines.items():
            job = raw_job(f, algorithm, **combo, **fixed_t)
            assert job.attrs["t_s"] == t_s
            np.testing.assert_array_equal(values, (job[group] if group else job)[field][()])
            np.testing.assert_array_equal(t, job.attrs["dt_s"] * np.arange(1, len(values) + 1))
    assert len(data) == len(figures.combinations(campaign, others))
    return t_s, data


def check_trajectories(campaign, f):
    data = figures.trajectories_data(campaign)
    others = [k for k in sweep(f) if k != "t_s"]
    drawn = 0
    for combo, by_algorithm in data:
        assert list(combo) == others
        for algorithm, by_t in by_algorithm.items():
            for t, q in by_t.items():
                job = raw_job(f, algorithm, **combo, t_s=t)
                np.testing.assert_array_equal(q, job["q_m"][()])
                assert q.shape == (round(t / job.attrs["dt_s"]) + 1, 2)
                drawn += 1
    assert drawn == len(ok_jobs_of_replication_0(f, trajectory_algorithms(f)))


def check_every_line(path, x):
    campaign = reader.read_campaign(path)
    with h5py.File(path, "r") as f:
        try:
            assert figures.x_key(campaign) == x
            check_trajectories(campaign, f)
            for field, group in [("energy_j", None), ("speed_mps", None), ("p_s_w", None), ("p_u_w", None),
                                 ("gap_u", "evaluation"), ("gap_e", "evaluation")]:
                check_per_slot(campaign, f, field, group)
            check_ee_lines(campaign, f, x)
            check_gain_lines(campaign, f, x)
        finally:
            campaign["file"].close()


def assert_valid(paths, formats=("png", "pdf")):
    for p in paths:
        with open(p, "rb") as fh:
            head = fh.read()
        if p.endswith(".png"):
            assert head.startswith(b"\x89PNG\r\n\x1a\n"), p
            assert len(head) > 10_000, p
        else:
            assert head.startswith(b"%PDF-") and b"%%EOF" in head[-64:], p


def run_make_figures(*args):
    return subprocess.run([sys.executable, MAKE_FIGURES, *args], capture_output=True, text=True)


# ---- the smoke campaign (T sweep, replications) through the command ------------------------

SMOKE_FIGURES = ["fig2_trajectories", "fig3a_energy", "fig3b_speed", "fig3c_ee_versus_t", "powers",
                 "jensen_tightness", "gain_versus_t"]


def test_smoke_campaign_every_figure_is_a_valid_png_and_pdf(smoke, tmp_path):
    made = run_make_figures(smoke[0], "--out", str(tmp_path), "--strict")
    assert made.returncode == 0, made.stderr
    assert made.stderr == ""
    expected = [str(tmp_path / f"{n}.{e}") for n in SMOKE_FIGURES for e in ("png", "pdf")]
    assert made.stdout.split() == expected
    assert_valid(expected)


def test_smoke_campaign_lines_are_the_jobs(smoke):
    check_every_line(smoke[0], "t_s")
    campaign = reader.read_campaign(smoke[0])
    try:
        t_s, data = figures.per_slot_data(campaign, "energy_j")
        assert t_s == 20.0  # the largest T when 160 s is absent
        assert [combo for combo, _ in data] == [{}]
    finally:
        campaign["file"].close()


def test_reference_speeds_come_from_the_cpp_model(smoke):
    campaign = reader.read_campaign(smoke[0])
    try:
        speeds = figures.reference_speeds(campaign)
    finally:
        campaign["file"].close()
    assert speeds["minimum power"] == pytest.approx(10.21, abs=0.01)  # Zeng et al. (2019)
    assert speeds["maximum range"] == pytest.approx(18.30, abs=0.01)


def test_reader_reads_design_and_job_files(smoke):
    with reader.open_file(os.path.join(smoke[1], "jobs", "job-000001.h5")) as f:
        design = reader.read_design(f)
    assert design["algorithm"] == "NJ/T"
    assert design["q_m"].shape[1] == 2
    assert "rate_u_mc" in design["evaluation"]
    np.testing.assert_array_equal(design["p_u_w"], 0.0)  # NJ/T never jams


def test_make_figures_refuses_a_job_file(smoke, tmp_path):
    bad = run_make_figures(os.path.join(smoke[1], "jobs", "job-000000.h5"), "--out", str(tmp_path))
    assert bad.returncode == 3
    assert "a 'uavsec-job' file, expected uavsec-campaign" in bad.stderr
    assert not os.listdir(tmp_path)


# ---- the committed fixture (LIL x T, the paper's shape) -------------------------------------

def test_fixture_lines_keep_each_lil_apart():
    check_every_line(FIXTURE, "t_s")
    campaign = reader.read_campaign(FIXTURE)
    try:
        panels = [combo for combo, _ in figures.ee_versus_data(campaign, "t_s")]
    finally:
        campaign["file"].close()
    assert panels == [{"sigma_rsi2_dbm": -80.0}, {"sigma_rsi2_dbm": -70.0}]


# ---- a campaign shaped like kappa.ini (kappa x LIL, T fixed) -------------------------------

def test_kappa_shaped_campaign_draws_ee_and_gain_versus_kappa(kappa_shaped, tmp_path):
    check_every_line(kappa_shaped, "kappa")
    made = run_make_figures(kappa_shaped, "--out", str(tmp_path), "--format", "png")
    assert made.returncode == 0, made.stderr
    names = [os.path.basename(p) for p in made.stdout.split()]
    assert names == ["fig2_trajectories.png", "fig3a_energy.png", "fig3b_speed.png", "ee_versus_kappa.png",
                     "powers.png", "jensen_tightness.png", "gain_versus_kappa.png"]
    assert_valid(made.stdout.split())
    assert made.stderr.strip() == ("make_figures: skipped fig3c_ee_versus_t: the campaign does not sweep t_s "
                                   "(its sweep keys: kappa, sigma_rsi2_dbm); drawing ee_versus_kappa and "
                                   "gain_versus_kappa instead")


def test_kappa_shaped_panels_are_one_per_lil(kappa_shaped):
    campaign = reader.read_campaign(kappa_shaped)
    try:
        ee = figures.ee_versus_data(campaign, "kappa")
        t_s, per_slot = figures.per_slot_data(campaign, "p_s_w")
    finally:
        campaign["file"].close()
    assert [combo for combo, _ in ee] == [{"sigma_rsi2_dbm": -80.0}, {"sigma_rsi2_dbm": -70.0}]
    assert t_s == 12.0
    assert [combo for combo, _ in per_slot] == [{"kappa": k, "sigma_rsi2_dbm": lil}
                                                for k in (2.0, 3.0) for lil in (-80.0, -70.0)]


# ---- a three-key sweep (T x LIL x kappa) ---------------------------------------------------

def test_three_key_sweep_draws_a_panel_per_lil_and_kappa(three_keys, tmp_path):
    check_every_line(three_keys, "t_s")
    campaign = reader.read_campaign(three_keys)
    try:
        panels = [combo for combo, _ in figures.ee_versus_data(campaign, "t_s")]
    finally:
        campaign["file"].close()
    assert panels == [{"sigma_rsi2_dbm": lil, "kappa": k} for lil in (-80.0, -70.0) for k in (2.0, 3.0)]
    paths, messages = figures.make_all(three_keys, str(tmp_path), formats=("png",))
    assert messages == []
    assert [os.path.basename(p) for p in paths] == [f"{n}.png" for n in SMOKE_FIGURES]
    assert_valid(paths, formats=("png",))


def test_too_many_panels_are_refused_naming_the_keys(three_keys):
    campaign = reader.read_campaign(three_keys)
    try:
        with pytest.raises(figures.CannotDraw, match=r"fig2_trajectories: 4 value combinations of "
                                                     r"sigma_rsi2_dbm x kappa would need 4 panels \(at most 2\)"):
            figures._panels(campaign, "fig2_trajectories", ["sigma_rsi2_dbm", "kappa"], limit=2)
    finally:
        campaign["file"].close()


# ---- Fig. 2's zoom -------------------------------------------------------------------------

def test_zoom_box_holds_s_and_e_and_is_much_smaller_than_the_path(paper_geometry):
    campaign = reader.read_campaign(paper_geometry)
    try:
        (combo, by_algorithm), = figures.trajectories_data(campaign)
        design = figures._first_design(campaign)
    finally:
        campaign["file"].close()
    eve = (design["eve_x_m"], design["eve_y_m"])
    qs = [q for by_t in by_algorithm.values() for q in by_t.values()]
    x0, x1, y0, y1 = figures.zoom_box(eve, qs)
    for px, py in [(0.0, 0.0), eve]:
        assert x0 < px < x1 and y0 < py < y1
    path = np.vstack(qs)
    full = max(np.ptp(path[:, 0]), np.ptp(path[:, 1]))
    assert full > 1500  # the paper's 1.6 km path
    assert max(x1 - x0, y1 - y0) < 0.5 * full
    # Every slot within 1.5 |SE| = 300 m of S is inside the box.
    near = path[np.hypot(path[:, 0], path[:, 1]) <= 300]
    assert len(near) > 0
    assert np.all((near[:, 0] > x0) & (near[:, 0] < x1) & (near[:, 1] > y0) & (near[:, 1] < y1))


def test_a_campaign_without_sweep_skips_the_versus_figures(paper_geometry, tmp_path):
    made = run_make_figures(paper_geometry, "--out", str(tmp_path), "--format", "png")
    assert made.returncode == 0, made.stderr
    assert [os.path.basename(p) for p in made.stdout.split()] == [
        "fig2_trajectories.png", "fig3a_energy.png", "fig3b_speed.png", "powers.png", "jensen_tightness.png"]
    skipped = ["make_figures: skipped fig3c_ee_versus_t: the campaign sweeps no key (needs t_s)",
               "make_figures: skipped gain_versus_t: the campaign sweeps no key (needs t_s)"]
    assert made.stderr.splitlines() == skipped
    # --strict on one figure drawn and the two skipped: the same messages, exit 2.
    strict = run_make_figures(paper_geometry, "--out", str(tmp_path / "strict"), "--format", "png", "--strict",
                              "--only", "gain_versus_t", "fig3a_energy", "fig3c_ee_versus_t")
    assert strict.returncode == 2
    assert strict.stderr.splitlines() == skipped + ["make_figures: error: --strict and some figures were skipped"]
    assert strict.stdout.split() == [str(tmp_path / "strict" / "fig3a_energy.png")]  # in the plan's order


def test_only_a_figure_the_campaign_has_not_is_an_error_naming_its_figures(paper_geometry, tmp_path):
    made = run_make_figures(paper_geometry, "--out", str(tmp_path / "out"), "--only", "fig3b_speed", "fig9")
    assert made.returncode == 2
    assert made.stderr.strip() == (
        "make_figures: error: --only: no figure fig9 for this campaign (its figures: fig2_trajectories, "
        "fig3a_energy, fig3b_speed, fig3c_ee_versus_t, powers, jensen_tightness, gain_versus_t)")
    assert not os.path.exists(tmp_path / "out")


# ---- failed jobs ---------------------------------------------------------------------------

def _with_failed_jobs(tmp_path, job_ids):
    path = str(tmp_path / "failed.h5")
    shutil.copy(FIXTURE, path)
    with h5py.File(path, "r+") as f:
        status = f["summary"]["status"]
        for j in job_ids:
            i = int(np.flatnonzero(f["summary"]["job_id"][()] == j)[0])
            status[i] = "failed"
            f["jobs"][f"job-{j:06d}"].attrs["status"] = "failed"
        f.attrs["n_failed"] = len(job_ids)
        seal.seal(f)
    return path


def test_failed_jobs_are_left_out_and_named(tmp_path):
    path = _with_failed_jobs(tmp_path, [1])  # NJ/T at the first point
    check_every_line(path, "t_s")
    campaign = reader.read_campaign(path)
    try:
        assert figures.lost_jobs_message(campaign) == ("1 of 16 jobs failed or are missing; every figure shows "
                                                      "the others and says so in its title")
    finally:
        campaign["file"].close()


def test_no_figure_drawn_exits_2(tmp_path):
    path = _with_failed_jobs(tmp_path, list(range(16)))
    with h5py.File(path, "r+") as f:  # no ok job, so nothing to compare either
        for name in list(f["comparison"]):
            dtype = f["comparison"][name].dtype
            del f["comparison"][name]
            f["comparison"].create_dataset(name, shape=(0,), dtype=dtype)
        seal.seal(f)
    made = run_make_figures(path, "--out", str(tmp_path / "figures"), "--format", "png")
    assert made.returncode == 2
    assert made.stdout == ""
    assert f"make_figures: error: no figure could be drawn from {path}" in made.stderr
    assert "skipped fig2_trajectories: the campaign has no ok P&T, NJ/T or NP/T job" in made.stderr


# ---- robustness: true EE versus each truth key (a union truth sweep) ------------------------

TRUTH_KEYS = ["truth_su_k_db", "truth_kappa", "truth_eve_radius_m"]  # kTruthKeys' order


def test_truth_sweep_plans_a_figure_per_truth_key(truth_sweep):
    campaign = reader.read_campaign(truth_sweep)
    try:
        names = [n for n, _ in figures.figure_plan(campaign)]
    finally:
        campaign["file"].close()
    assert [n for n in names if n.startswith("ee_versus_")] == [f"ee_versus_{k}" for k in TRUTH_KEYS]
    assert "gain_versus_truth_su_k_db" not in names  # it would join truth models of other sweeps


def test_truth_figure_lines_are_the_jobs_of_each_truth_sweep(truth_sweep, raw):
    """Each line, read independently from the job groups: the jobs whose other truth keys are
    absent (the job root carries a truth key only when its model sets it), x the key's value (the
    paper's model: LoS right of the largest K, radius 0, the scenario's kappa 2; the explicit paper
    value wins over the absent key), the true EE (under an uncertain E the mean over positions and
    the 5% quantile, recomputed from eve_ee_bits_per_j), the bound EE and the finding counts."""
    f = raw(truth_sweep)
    campaign = reader.read_campaign(truth_sweep)
    try:
        for key in TRUTH_KEYS:
            data = figures.truth_ee_data(campaign, key)
            assert sorted(data) == ["NJ/T", "P&T"]
            for algorithm, d in data.items():
                jobs = [(g, a) for g, a in raw_jobs(f) if a["algorithm"] == algorithm and a["status"] == "ok"
                        and all(k not in a for k in TRUTH_KEYS if k != key)]
                expected = {}
                for g, a in jobs:
                    if key in a:
                        expected[float(a[key])] = g
                    else:
                        absent = {"truth_su_k_db": 0.0 + 0.25 * 10.0, "truth_eve_radius_m": 0.0,
                                  "truth_kappa": 2.0}[key]
                        expected.setdefault(absent, g)
                xs = sorted(expected)
                assert d["x"].tolist() == xs
                if key == "truth_su_k_db":
                    assert d["x_label"] == ["0", "LoS"] and xs == [0.0, 2.5]
                for i, x in enumerate(xs):
                    g = expected[x]
                    ev = g["evaluation"]
                    assert d["ee_bound"][i] == g.attrs["ee_bound_bits_per_j"]
                    for n in ("finding_slots_u", "finding_slots_e"):
                        assert d[n][i] == (len(ev[n]) if n in ev else 0)
                    if "eve_ee_bits_per_j" in ev:
                        assert key == "truth_eve_radius_m" and x == 25.0
                        ee = ev["eve_ee_bits_per_j"][()]
                        assert len(ee) == 100
                        assert d["ee"][i] == pytest.approx(np.mean(ee), rel=1e-12)
                        half = positions_mean_ci95(ev)
                        assert d["ci_high"][i] - d["ee"][i] == pytest.approx(half, rel=1e-8)
                        assert d["q05"][i] == np.sort(ee)[int(np.floor(0.05 * 99))]
                        assert d["q05_low"][i] <= d["q05"][i] <= d["q05_high"][i]
                        assert d["eve_uncertain"][i]
                    else:
                        mc = ev.attrs["ee_ergodic_bits_per_j"]
                        assert d["ee"][i] == mc
                        assert d["ci_high"][i] - mc == pytest.approx(ee_ci95(ev), rel=1e-8)
                        assert np.isnan(d["q05"][i]) and not d["eve_uncertain"][i]
        # The paper's model is the same numbers wherever it sits (one seed and stream).
        k = figures.truth_ee_data(campaign, "truth_su_k_db")["P&T"]
        r = figures.truth_ee_data(campaign, "truth_eve_radius_m")["P&T"]
        assert k["ee"][-1] == r["ee"][0]
        # Jensen: under S-U Rician K = 0 dB bound (5) is above the true UAV rate somewhere.
        assert k["finding_slots_u"][0] > 0 and k["finding_slots_u"][-1] == 0
    finally:
        campaign["file"].close()


def test_truth_figure_is_drawn(truth_sweep, tmp_path):
    campaign = reader.read_campaign(truth_sweep)
    try:
        paths = figures.plot_truth_ee(campaign, figures.Output(str(tmp_path), ("png",)), "truth_eve_radius_m")
    finally:
        campaign["file"].close()
    assert paths == [str(tmp_path / "ee_versus_truth_eve_radius_m.png")]
    assert_valid(paths, formats=("png",))


def test_truth_sweep_per_design_figures_draw_the_paper_model_jobs(truth_sweep, raw):
    """The designs are the same under every truth model: the trajectory and per-slot figures draw
    one panel, from the jobs evaluated under the paper's model (every truth key absent), read here
    with h5py from the job groups."""
    f = raw(truth_sweep)
    paper = [(g, a) for g, a in raw_jobs(f) if a["status"] == "ok" and a["replication"] == 0
             and not any(k.startswith("truth_") and k != "truth_model" for k in g["evaluation"].attrs)]
    assert paper, "the campaign has paper-model jobs"
    campaign = reader.read_campaign(truth_sweep)
    try:
        (combo, by_algorithm), = figures.trajectories_data(campaign)
        t_s, per_slot = figures.per_slot_data(campaign, "p_u_w")
        truth = figures.design_truth(campaign)
    finally:
        campaign["file"].close()
    assert combo == {}
    assert all(v != v for v in truth.values()) and set(truth) == set(sweep(f))  # all absent (NaN)
    for g, a in paper:
        if a["algorithm"] in by_algorithm:
            np.testing.assert_array_equal(list(by_algorithm[a["algorithm"]].values())[0], g["q_m"][()])
    (panel, lines), = per_slot
    assert panel == {}
    for g, a in paper:
        np.testing.assert_array_equal(lines[a["algorithm"]][1], g["p_u_w"][()])
    plan = [n for n, _ in figures.figure_plan(reader.read_campaign(truth_sweep))]
    assert plan[:3] == ["fig2_trajectories", "fig3a_energy", "fig3b_speed"]


def test_the_paper_model_has_its_own_place_on_every_truth_axis():
    """Absent K of a LoS link: right of the largest K; of a Rayleigh link: left of the smallest;
    Nakagami m absent is m = 1 (Rayleigh) and radius absent is 0."""
    assert figures._absent_x(None, "truth_su_k_db", [0.0, 5.0, 10.0, 20.0]) == (25.0, "LoS")
    assert figures._absent_x(None, "truth_ue_k_db", [3.0]) == (5.5, "LoS")
    assert figures._absent_x(None, "truth_rsi_k_db", [0.0, 10.0]) == (-2.5, "Rayleigh")
    assert figures._absent_x(None, "truth_se_k_db", [0.0, 10.0]) == (-2.5, "Rayleigh")
    assert figures._absent_x(None, "truth_se_m", [2.0, 4.0]) == (1.0, None)
    assert figures._absent_x(None, "truth_eve_radius_m", [25.0]) == (0.0, None)
    # Every registered truth key (formats.json, from the registry) is drawn, with its unit.
    assert list(figures.TRUTH_FIGURE_KEYS) == [k["name"] for k in reader.TRUTH_KEYS]
    assert figures.TRUTH_FIGURE_KEYS["truth_su_k_db"][0] == "S-U Rician K-factor (dB)"
    assert figures.TRUTH_FIGURE_KEYS["truth_se_m"][0] == "S-E Nakagami m"


def test_truth_figure_of_a_product_sweep_holds_the_other_truth_keys_at_their_first_value(truth_product, raw):
    """Without the paper's model in a sweep (product sweep, a key fixed in [truth]), each truth
    key's line holds the other truth keys at their first value, says so, and is those jobs."""
    f = raw(truth_product)
    campaign = reader.read_campaign(truth_product)
    try:
        k_line = figures.truth_ee_data(campaign, "truth_su_k_db")["NJ/T"]
        kappa_line = figures.truth_ee_data(campaign, "truth_kappa")["NJ/T"]
    finally:
        campaign["file"].close()
    assert k_line["fixed"] == {"truth_rsi_k_db": 10.0, "truth_kappa": 2.0}
    assert kappa_line["fixed"] == {"truth_rsi_k_db": 10.0}
    # The kappa line: S-U K absent (LoS, the paper's model, is in its sweep).
    for line, key, held in ((k_line, "truth_su_k_db", {"truth_kappa": 2.0}),
                            (kappa_line, "truth_kappa", {"truth_su_k_db": None})):
        want = []
        for g in f["jobs"].values():
            a = g.attrs
            if a["truth_rsi_k_db"] == 10.0 and all((k not in a) if v is None else (a[k] == v)
                                                   for k, v in held.items()):
                want.append((a[key] if key in a else np.inf, int(a["job_id"])))
        assert [j for _, j in sorted(want)] == line["job_id"].tolist(), key
    assert k_line["x_label"][-1] == "LoS"
    # The key fixed in [truth] is a column of one model: no figure of its own.
    campaign = reader.read_campaign(truth_product)
    try:
        assert figures.truth_figure_keys(campaign) == ["truth_su_k_db", "truth_kappa"]
    finally:
        campaign["file"].close()


def test_ee_figure_under_an_uncertain_eve_draws_the_mean_over_its_positions(scenario_and_eve, raw):
    """The per-x EE figure's panel of an uncertain E draws what compare reports, the mean over E's
    positions (evaluation/eve_ee_mean_bits_per_j) with its CI, not the EE at E's nominal position."""
    f = raw(scenario_and_eve)
    campaign = reader.read_campaign(scenario_and_eve)
    try:
        data = figures.ee_versus_data(campaign, "sigma_rsi2_dbm")
    finally:
        campaign["file"].close()
    assert [combo for combo, _ in data] == [{"truth_eve_radius_m": 0.0}, {"truth_eve_radius_m": 50.0}]
    for combo, lines in data:
        d = lines["NJ/T"]
        for i, lil in enumerate(d["x"]):
            job = next(g for g in f["jobs"].values() if g.attrs["sigma_rsi2_dbm"] == lil
                       and g.attrs.get("truth_eve_radius_m", 0.0) == combo["truth_eve_radius_m"])
            ev = job["evaluation"].attrs
            if combo["truth_eve_radius_m"] > 0:
                assert d["eve_uncertain"][i]
                assert d["ee_ergodic"][i] == ev["eve_ee_mean_bits_per_j"]
                assert d["ci95"][i] == pytest.approx(ev["eve_ee_mean_ci95_high"] - ev["eve_ee_mean_bits_per_j"],
                                                     rel=1e-12)
                assert d["ee_ergodic"][i] != ev["ee_ergodic_bits_per_j"]
            else:
                assert not d["eve_uncertain"][i]
                assert d["ee_ergodic"][i] == ev["ee_ergodic_bits_per_j"]
    # A truth key a panel leaves absent is named so, never "nan".
    assert figures.combo_text({"truth_su_k_db": np.nan}) == "truth_su_k_db absent (the paper's model)"


def test_a_truth_key_fixed_in_truth_is_no_x_axis():
    """A campaign whose only sweep-key column is a truth key fixed in [truth] (one model) has no
    x axis: no one-point 'EE versus' figure; a key with two models is one."""
    fixed = {"sweep_keys": ["truth_eve_radius_m"], "summary": {"truth_eve_radius_m": np.array([50.0, 50.0])}}
    assert figures.x_key(fixed) is None
    assert figures.truth_figure_keys(fixed) == []
    swept = {"sweep_keys": ["truth_eve_radius_m"], "summary": {"truth_eve_radius_m": np.array([np.nan, 50.0])}}
    assert figures.x_key(swept) == "truth_eve_radius_m"
