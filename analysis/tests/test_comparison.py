"""The comparison's gain CI on campaigns this build runs, recomputed from the merged file's per-job
data with numpy and scipy: the delta method for EE_ref / EE_bench - 1 over the paired batches
(one replication) or the paired replications, never the difference's CI over EE_bench."""
import numpy as np
import pytest
import scipy.stats

from conftest import TINY_HOP, campaign_ini, run_campaign


def as_str(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def delta_method_gain_ci95(x, y, w, dof):
    """Half-width of the 95% CI of g = mean_w(x) / mean_w(y) - 1 (ratio estimator, first-order
    Taylor expansion): Var(g) ~= Var(mean of z) / mean(y)^2 with z = x - R y, R = mean(x) / mean(y),
    Var(mean of z) = sum w (z - mean z)^2 / ((n - 1) sum w)."""
    x, y, w = (np.asarray(v, dtype=float) for v in (x, y, w))
    x_mean, y_mean = np.average(x, weights=w), np.average(y, weights=w)
    z = x - x_mean / y_mean * y
    var_mean = np.sum(w * (z - np.average(z, weights=w)) ** 2) / ((len(z) - 1) * np.sum(w))
    return x_mean / y_mean - 1, scipy.stats.t.ppf(0.975, dof) * np.sqrt(var_mean) / y_mean


@pytest.mark.parametrize("replications", [1, 3])
def test_the_gain_ci_is_the_delta_method_of_the_pairs(tmp_path_factory, raw, replications):
    text = campaign_ini(f"gain-{replications}", "", TINY_HOP + "t_s = 12\n")
    text = text.replace("seed = 5\n", f"seed = 5\nreplications = {replications}\n")
    merged, _ = run_campaign(tmp_path_factory, f"gain{replications}", text)
    f = raw(merged)
    jobs = {}
    for job in f["jobs"].values():
        ev = job["evaluation"]
        key = (int(job.attrs["replication"]), as_str(job.attrs["algorithm"]))
        jobs[key] = (ev.attrs["ee_ergodic_bits_per_j"], ev["ee_batch_bits_per_j"][()],
                     ev["batch_samples"][()])
    c = f["comparison"]
    assert len(c["gain_rel_ci95"]) == 3  # P&T against NJ/T, NP/T, P/BET
    for i in range(len(c["gain_rel_ci95"])):
        ref, bench = as_str(c["reference"][i]), as_str(c["benchmark"][i])
        dof = c["diff_dof"][i]
        if replications == 1:
            assert as_str(c["diff_method"][i]) == "batch means"
            (_, xb, w), (_, yb, _) = jobs[(0, ref)], jobs[(0, bench)]
            assert dof == len(xb) - 1
            gain, ci = delta_method_gain_ci95(xb, yb, w, dof)
        else:
            assert as_str(c["diff_method"][i]) == "replications" and dof == replications - 1
            x = [jobs[(r, ref)][0] for r in range(replications)]
            y = [jobs[(r, bench)][0] for r in range(replications)]
            gain, ci = delta_method_gain_ci95(x, y, np.ones(replications), dof)
        assert c["gain_rel"][i] == pytest.approx(gain, rel=1e-6, abs=1e-12)
        assert c["gain_rel_ci95"][i] == pytest.approx(ci, rel=1e-6), (ref, bench)
