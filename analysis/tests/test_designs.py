"""Imported designs: `uavsec design import` against an independent computation of the paper's
figures of merit, and round trips through the Python writer.

The bound EE (7)-(9), the exact ergodic EE (closed forms through E1) and the propulsion energy (8)
are computed here from the paper's equations and its Section IV values with numpy and scipy, not
by uavsec's code; the design is the fly-circle-fly heuristic of analysis/examples, not a plan.
The worked example's campaign (analysis/examples/external.ini: P&T, NJ/T and the heuristic as an
external design) runs end to end, with the design written by the Python writer and by GNU Octave.
"""
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
from scipy.special import exp1

from conftest import ANALYSIS, CLI, SCENARIO

sys.path.insert(0, os.path.join(ANALYSIS, "examples"))
from circle_design import circle_design  # noqa: E402
from uavsec_analysis.designs import write_design  # noqa: E402

# The paper's Section IV scenario (data/scenarios/paper.ini), in linear units.
PAPER = dict(h_m=100.0, rho0=1e-6, noise_w=1e-14, rsi_w=1e-11, kappa=2.0, eve=(200.0, 0.0),
             bandwidth_hz=1e6, dt_s=0.5, p0_w=79.856, pi_w=88.628, u_tip_mps=120.0, v0_mps=4.03,
             d0=0.6, rho_kgpm3=1.225, solidity=0.05, rotor_area_m2=0.503)


def g(x):
    """e^x E1(x); the asymptotic series where e^x overflows."""
    x = np.asarray(x, dtype=float)
    small = x < 600
    out = np.empty_like(x)
    out[small] = np.exp(x[small]) * exp1(x[small])
    big = x[~small]
    out[~small] = (1 - 1 / big + 2 / big**2 - 6 / big**3 + 24 / big**4) / big
    return out


def figures_of_merit(q, p_s, p_u, s=PAPER):
    """Bound EE, exact EE (bit/J) and energy (J) of a design, from the paper's equations."""
    q = np.asarray(q)
    d_su2 = s["h_m"] ** 2 + np.sum(q[1:] ** 2, axis=1)               # slot n uses q[n]
    d_ue2 = s["h_m"] ** 2 + np.sum((q[1:] - s["eve"]) ** 2, axis=1)
    h_su, h_ue = s["rho0"] / d_su2, s["rho0"] / d_ue2
    h_se = s["rho0"] * np.hypot(*s["eve"]) ** -s["kappa"]
    a, b, c = p_s * h_su, p_u * s["rsi_w"], s["noise_w"]
    t_e = p_s * h_se / (p_u * h_ue + c)
    # Bounds (5), (6) and the secrecy rate (7).
    bound = np.maximum(np.log2(1 + a / (b + c)) - np.log2(1 + t_e), 0)
    # E log2(1 + a/(bX + c)) and E log2(1 + tZ) for X, Z ~ Exp(1) (docs/model.md).
    with np.errstate(divide="ignore", invalid="ignore"):
        r_u = np.where(b > 0, (np.log((a + c) / c) + g((a + c) / np.where(b > 0, b, 1))
                               - g(c / np.where(b > 0, b, 1))) / math.log(2), np.log2(1 + a / c))
        r_e = np.where(t_e > 0, g(1 / np.where(t_e > 0, t_e, 1)) / math.log(2), 0.0)
    exact = np.maximum(r_u - r_e, 0)
    # Propulsion energy (8) of the segment q[n-1] -> q[n].
    v = np.linalg.norm(np.diff(q, axis=0), axis=1) / s["dt_s"]
    phi = 1 + 3 * v**2 / s["u_tip_mps"] ** 2
    varphi = np.sqrt(1 + v**4 / (4 * s["v0_mps"] ** 4)) - v**2 / (2 * s["v0_mps"] ** 2)
    energy = s["dt_s"] * (s["p0_w"] * phi + s["pi_w"] * np.sqrt(varphi)
                          + 0.5 * s["d0"] * s["rho_kgpm3"] * s["solidity"] * s["rotor_area_m2"] * v**3)
    bits = s["bandwidth_hz"] * s["dt_s"]
    return bits * bound.sum() / energy.sum(), bits * exact.sum() / energy.sum(), energy.sum()


def text(value):
    """A string attribute as uavsec writes it (fixed-length UTF-8 bytes)."""
    return value.decode() if isinstance(value, bytes) else str(value)


def check_figures_of_merit(f, q, p_s, p_u):
    """The design of file `f` is (q, p_s, p_u) bit for bit, with the paper's figures of merit;
    returns its exact EE."""
    bound, exact, energy = figures_of_merit(q, p_s, p_u)
    np.testing.assert_array_equal(f["q_m"][()], q)
    np.testing.assert_array_equal(f["p_s_w"][()], p_s)
    np.testing.assert_array_equal(f["p_u_w"][()], p_u)
    assert f.attrs["ee_bound_bits_per_j"] == pytest.approx(bound, rel=1e-12)
    assert f.attrs["ee_exact_bits_per_j"] == pytest.approx(exact, rel=1e-10)
    assert f.attrs["energy_j_total"] == pytest.approx(energy, rel=1e-12)
    return exact


def import_design(tmp_path, source, name="Circle", extra=()):
    out = str(tmp_path / (os.path.basename(source) + ".design.h5"))
    r = subprocess.run([CLI, "design", "import", source, "--name", name, "--scenario", SCENARIO,
                        "--out", out, "-q", *extra], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize("extension", ["csv", "h5"])
def test_imported_figures_of_merit_are_the_papers(tmp_path, extension):
    q, p_s, p_u = circle_design(t_s=100.0)
    source = str(tmp_path / f"circle.{extension}")
    write_design(source, q, p_s, p_u)
    with h5py.File(import_design(tmp_path, source), "r") as f:
        assert text(f.attrs["algorithm"]) == "Circle"
        assert text(f.attrs["origin"]) == "imported"
        assert text(f.attrs["termination"]) == "imported"
        assert f.attrs["converged"] == 0
        assert text(f.attrs["source_sha256"]) == hashlib.sha256(open(source, "rb").read()).hexdigest()
        check_figures_of_merit(f, q, p_s, p_u)


@pytest.mark.parametrize("extension", ["csv", "h5"])
def test_a_planned_design_round_trips_bit_for_bit(tmp_path, extension):
    planned = str(tmp_path / "nj.h5")
    r = subprocess.run([CLI, "plan", "--scenario", SCENARIO, "--algorithm", "NJ/T", "--t_s", "60",
                        "--out", planned, "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with h5py.File(planned, "r") as f:
        q, p_s, p_u = f["q_m"][()], f["p_s_w"][()], f["p_u_w"][()]
        ee = (f.attrs["ee_bound_bits_per_j"], f.attrs["ee_exact_bits_per_j"])
    source = str(tmp_path / f"nj_export.{extension}")
    write_design(source, q.T if extension == "h5" else q, p_s, p_u)  # either orientation
    with h5py.File(import_design(tmp_path, source, "My-NJ", ["--t_s", "60"]), "r") as f:
        np.testing.assert_array_equal(f["q_m"][()], q)
        np.testing.assert_array_equal(f["p_s_w"][()], p_s)
        np.testing.assert_array_equal(f["p_u_w"][()], p_u)
        assert (f.attrs["ee_bound_bits_per_j"], f.attrs["ee_exact_bits_per_j"]) == ee


def test_an_infeasible_design_is_refused_naming_the_constraint_and_slot(tmp_path):
    q, p_s, p_u = circle_design(t_s=100.0)
    p_s[6] = 1.0  # above the 26 dBm (0.398 W) peak
    source = str(tmp_path / "hot.csv")
    write_design(source, q, p_s, p_u)
    r = subprocess.run([CLI, "design", "import", source, "--name", "Hot", "--scenario", SCENARIO,
                        "--out", str(tmp_path / "hot.h5")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "source power (3) peak in slot 7" in r.stderr and "--allow-infeasible" in r.stderr
    assert r.stderr.count("\n") == 1
    assert not os.path.exists(tmp_path / "hot.h5")
    with h5py.File(import_design(tmp_path, source, "Hot", ["--allow-infeasible"]), "r") as f:
        assert "source power (3) peak in slot 7" in text(f.attrs["import_violations"])


EXAMPLE = os.path.join(ANALYSIS, "examples", "external.ini")
EXAMPLE_DESIGN = os.path.join(ANALYSIS, "examples", "designs", "circle_T100.csv")


def run_example(tmp_path, ini):
    """Runs, merges and compares the campaign `ini`: compare's table, its JSON, the Circle job."""
    out = str(tmp_path / "external")
    for args in (["campaign", "run", ini, "--out", out, "--quiet"],
                 ["campaign", "merge", out, "--out", out + ".h5", "--quiet"]):
        r = subprocess.run([CLI, *args], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    table = subprocess.run([CLI, "campaign", "compare", out + ".h5"], capture_output=True, text=True)
    as_json = subprocess.run([CLI, "campaign", "compare", out + ".h5", "--json"],
                             capture_output=True, text=True)
    assert table.returncode == 0 and as_json.returncode == 0, table.stderr + as_json.stderr
    # Jobs 0 P&T, 1 NJ/T, 2 the external design (algorithms first, then [designs]).
    return table.stdout, json.loads(as_json.stdout), os.path.join(out, "jobs", "job-000002.h5")


def check_example(table, comparison, job, q, p_s, p_u):
    """The verdict lines, and the Circle job's figures of merit against the paper's equations."""
    verdicts = [line.split() for line in table.splitlines() if line.split()[1:3] in
                (["P&T", "NJ/T"], ["P&T", "Circle"])]
    assert len(verdicts) == 2, table
    for words in verdicts:
        assert words[-3] in ("better", "worse", "equivalent", "inconclusive"), table
    rows = [r for r in comparison["rows"] if r["benchmark"] == "Circle"]
    assert len(rows) == 1 and rows[0]["reference"] == "P&T" and rows[0]["gain_rel_ci95"] > 0
    with h5py.File(job, "r") as f:
        assert text(f.attrs["algorithm"]) == "Circle" and text(f.attrs["status"]) == "ok"
        exact = check_figures_of_merit(f, q, p_s, p_u)
        # The Monte Carlo estimate of the true ergodic EE is the exact EE, to its 95% CI.
        e = f["evaluation"].attrs
        assert abs(e["ee_ergodic_bits_per_j"] - exact) < 1.96 * e["ee_ergodic_stderr"]
    assert rows[0]["ee_benchmark_bits_per_j"] == pytest.approx(exact, rel=1e-3)
    return rows[0]


def test_the_worked_example_compares_the_circle_with_p_and_t(tmp_path):
    q, p_s, p_u = circle_design(t_s=100.0)
    # The committed design is circle_design.py's, through the Python writer, byte for byte.
    fresh = str(tmp_path / "circle_T100.csv")
    write_design(fresh, q, p_s, p_u)
    assert open(fresh, "rb").read() == open(EXAMPLE_DESIGN, "rb").read()
    check_example(*run_example(tmp_path, EXAMPLE), q, p_s, p_u)


def test_the_worked_example_with_a_design_octave_wrote(tmp_path):
    if shutil.which("octave-cli") is None:
        pytest.skip("GNU Octave is not installed (scripts/install-deps installs it): the worked "
                    "example with a design written by analysis/matlab/uavsec_write_design.m is "
                    "not run")
    q, p_s, p_u = circle_design(t_s=100.0)
    for name, values in (("q", q), ("p_s", p_s), ("p_u", p_u)):
        np.savetxt(tmp_path / f"{name}.txt", np.atleast_2d(values), fmt="%.17g")
    (tmp_path / "designs").mkdir()
    script = (f"addpath('{os.path.join(ANALYSIS, 'matlab')}'); cd('{tmp_path}'); "
              "q = dlmread('q.txt'); p_s = dlmread('p_s.txt'); p_u = dlmread('p_u.txt'); "
              "uavsec_write_design('designs/circle_T100.mat', q, p_s, p_u);")
    r = subprocess.run(["octave-cli", "--no-gui", "--norc", "--quiet", "--eval", script],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    ini = open(EXAMPLE).read().replace("../../data/scenarios/paper.ini", SCENARIO)
    ini = ini.replace("designs/circle_T{t_s}.csv", "designs/circle_T{t_s}.mat")
    (tmp_path / "external.ini").write_text(ini)
    table, comparison, job = run_example(tmp_path, str(tmp_path / "external.ini"))
    with h5py.File(job, "r") as f:
        assert text(f.attrs["source_format"]) == "MAT 5/7"
    row = check_example(table, comparison, job, q, p_s, p_u)
    # The same design from either writer: the same evaluation, bit for bit.
    python_row = check_example(*run_example(tmp_path / "python", EXAMPLE), q, p_s, p_u)
    assert row["ee_benchmark_bits_per_j"] == python_row["ee_benchmark_bits_per_j"]
    assert row["diff_bits_per_j"] == python_row["diff_bits_per_j"]
