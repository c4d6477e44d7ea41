"""Shared fixtures: the committed fixture file and campaigns run once per session by the C++ CLI.

    UAVSEC_CLI=build/apps/uavsec /usr/bin/python3 -m pytest analysis/tests -q -p no:cacheprovider

Campaigns use a short hop around S (or one paper-geometry flight for the zoom), 65536 samples per
slot and no flight sampling, so that each runs in a few seconds.
"""
import os
import subprocess
import sys

import h5py
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ANALYSIS = os.path.dirname(HERE)
SOURCE = os.path.dirname(ANALYSIS)
sys.path.insert(0, ANALYSIS)

CLI = os.environ.get("UAVSEC_CLI", os.path.join(SOURCE, "build", "apps", "uavsec"))
FIXTURE = os.path.join(HERE, "data", "tiny.h5")  # from data/tiny.ini by data/regenerate.sh
SCENARIO = os.path.join(SOURCE, "data", "scenarios", "paper.ini")

TINY_HOP = """q0_x_m = 50
q0_y_m = -200
qf_x_m = 50
qf_y_m = 200
"""


def campaign_ini(name, sweep, scenario=TINY_HOP, algorithms="P&T NJ/T NP/T P/BET"):
    return (f"[campaign]\nname = {name}\nscenario = {SCENARIO}\nalgorithms = {algorithms}\nseed = 5\n"
            f"samples_per_slot = 65536\nflights = 0\n\n[scenario]\n{scenario}\n[sweep]\n{sweep}\n")


def run_campaign(tmp_path_factory, name, ini_text=None, ini_path=None):
    """Runs and merges a campaign; returns (merged file, run directory)."""
    tmp = tmp_path_factory.mktemp(name)
    if ini_path is None:
        ini_path = str(tmp / f"{name}.ini")
        with open(ini_path, "w") as f:
            f.write(ini_text)
    run_dir, results = str(tmp / "run"), str(tmp / f"{name}.h5")
    subprocess.run([CLI, "campaign", "run", ini_path, "--out", run_dir, "--threads", "2", "--quiet"], check=True)
    subprocess.run([CLI, "campaign", "merge", run_dir, "--out", results, "--quiet"], check=True)
    return results, run_dir


def ee_ci95(evaluation):
    """Independent recomputation of an evaluation's ee_ergodic CI half-width: scipy's Student t on
    the fewest samples of a slot - 1 degrees of freedom, times the stderr."""
    import scipy.stats

    dof = evaluation["samples"][()].min() - 1
    return scipy.stats.t.ppf(0.975, dof) * evaluation.attrs["ee_ergodic_stderr"]


def positions_mean_ci95(evaluation):
    """Independent recomputation of evaluation/eve_ee_mean_ci95's half-width: the spread of the EE
    over E's P positions / P, scipy's Student t on P - 1 dof. In files whose EEs at the positions
    were drawn (without eve_ee_worst_bits_per_j) plus the Monte Carlo variance they share
    (ee_ergodic_stderr^2 on the fewest samples of a slot - 1 dof), at the Welch-Satterthwaite dof."""
    import numpy as np
    import scipy.stats

    ee = evaluation["eve_ee_bits_per_j"][()]
    spread = np.var(ee, ddof=1) / len(ee)
    if "eve_ee_worst_bits_per_j" in evaluation.attrs:
        return scipy.stats.t.ppf(0.975, len(ee) - 1) * np.sqrt(spread)
    mc = evaluation.attrs["ee_ergodic_stderr"] ** 2
    mc_dof = evaluation["samples"][()].min() - 1
    dof = (spread + mc) ** 2 / (spread ** 2 / (len(ee) - 1) + mc ** 2 / mc_dof)
    return scipy.stats.t.ppf(0.975, dof) * np.sqrt(spread + mc)


@pytest.fixture(scope="session")
def smoke(tmp_path_factory):
    """data/campaigns/smoke.ini (T sweep, 2 replications, flight sampling) written by this build."""
    return run_campaign(tmp_path_factory, "smoke", ini_path=os.path.join(SOURCE, "data", "campaigns", "smoke.ini"))


@pytest.fixture(scope="session")
def kappa_shaped(tmp_path_factory):
    """Shaped like data/campaigns/kappa.ini: kappa x LIL, T fixed."""
    return run_campaign(tmp_path_factory, "kappa", campaign_ini("kappa-shaped", "kappa = 2 3\nsigma_rsi2_dbm = -80 -70",
                                                                TINY_HOP + "t_s = 12\n"))[0]


@pytest.fixture(scope="session")
def three_keys(tmp_path_factory):
    """T x LIL x kappa, 2 x 2 x 2 points."""
    return run_campaign(tmp_path_factory, "three", campaign_ini(
        "three-keys", "t_s = 12 20\nsigma_rsi2_dbm = -80 -70\nkappa = 2 3"))[0]


@pytest.fixture(scope="session")
def paper_geometry(tmp_path_factory):
    """The paper's 1.6 km path at T = 60 s, no sweep: what Fig. 2's zoom is for."""
    return run_campaign(tmp_path_factory, "geometry", campaign_ini("paper-geometry", "", "t_s = 60\n",
                                                                   "P&T NJ/T NP/T"))[0]


@pytest.fixture(scope="session")
def truth_sweep(tmp_path_factory):
    """Shaped like data/campaigns/robustness.ini, tiny: P&T and NJ/T at T = 12 s, 4096 samples per
    slot, evaluated under S-U K in {LoS, 0} dB, E radius in {0, 25} m and truth_kappa in {2, 3}
    (truth_sweep = union: 6 truth models, 12 jobs)."""
    text = campaign_ini("truth-sweep", "truth_su_k_db = LoS 0\ntruth_eve_radius_m = 0 25\ntruth_kappa = 2 3",
                        TINY_HOP + "t_s = 12\n", "P&T NJ/T")
    text = text.replace("samples_per_slot = 65536", "samples_per_slot = 4096\ntruth_sweep = union")
    return run_campaign(tmp_path_factory, "truth", text)[0]


@pytest.fixture(scope="session")
def truth_product(tmp_path_factory):
    """A product truth sweep with a key fixed in [truth]: NJ/T at T = 12 s under S-U K in
    {LoS, 0} dB x truth_kappa in {2, 3}, every job with loop-interference K = 10 dB (4 jobs)."""
    text = campaign_ini("truth-product", "truth_su_k_db = LoS 0\ntruth_kappa = 2 3",
                        TINY_HOP + "t_s = 12\n\n[truth]\ntruth_rsi_k_db = 10\n", "NJ/T")
    return run_campaign(tmp_path_factory, "truth-product", text.replace("samples_per_slot = 65536",
                                                                        "samples_per_slot = 4096"))[0]


@pytest.fixture(scope="session")
def scenario_and_eve(tmp_path_factory):
    """A scenario key and an uncertain E swept together: NJ/T at T = 12 s, LIL in {-80, -70} dBm x
    E radius in {0, 50} m (4 jobs)."""
    text = campaign_ini("scenario-and-eve", "sigma_rsi2_dbm = -80 -70\ntruth_eve_radius_m = 0 50",
                        TINY_HOP + "t_s = 12\n", "NJ/T")
    return run_campaign(tmp_path_factory, "scenario-and-eve", text.replace("samples_per_slot = 65536",
                                                                           "samples_per_slot = 4096"))[0]


@pytest.fixture
def raw():
    """Opens HDF5 files directly with h5py (the independent side of every comparison)."""
    opened = []

    def open_raw(path):
        opened.append(h5py.File(path, "r"))
        return opened[-1]

    yield open_raw
    for f in opened:
        f.close()
