"""What robust planning costs and buys, paired: each design planned for E anywhere in a disc
(eve_radius_m > 0) against the design of the same algorithm planned for the known E
(eve_radius_m = 0), at the same scenario point otherwise, under the same truth model and
replication. Campaign points that differ only in eve_radius_m share their Monte Carlo stream, so
the two designs see the same fading and the same drawn E positions (docs/campaigns.md), and their
differences pair:

- at E's nominal position: the difference of the EEs by paired batch means (Student t), as
  `campaign compare` pairs two designs of one point;
- mean over E's positions: the mean of the per-position differences, its CI over the positions
  (each position's EE is exact), as `campaign compare` pairs over positions;
- 5% quantile over E's positions: the difference of the two designs' quantiles, its CI by a paired
  bootstrap over the positions;
- E's worst position: each design's lowest EE a dense search of the disc finds (no CI: a search).
"""
import numpy as np
from scipy import stats

from . import reader

TAIL_Q = 0.05
BOOTSTRAP_DRAWS = 4000
BOOTSTRAP_SEED = 20190602


def t95(dof):
    """The 97.5% point of Student's t (normal for an infinite dof)."""
    return float(stats.norm.ppf(0.975)) if not np.isfinite(dof) else float(stats.t.ppf(0.975, dof))


def batch_means(means, weights):
    """(mean, stderr, dof) of weighted batch means (uavsec's BatchMeans)."""
    means, weights = np.asarray(means, float), np.asarray(weights, float)
    mean = float(np.sum(weights * means) / np.sum(weights))
    dof = len(means) - 1
    return mean, float(np.sqrt(np.sum(weights * (means - mean) ** 2) / (dof * np.sum(weights)))), dof


def satterthwaite(a, dof_a, b, dof_b):
    """Welch-Satterthwaite degrees of freedom of the variance sum a + b."""
    denominator = a * a / dof_a + b * b / dof_b
    return (a + b) ** 2 / denominator if denominator > 0 else np.inf


def quantile(values, q=TAIL_Q):
    """The q quantile as uavsec estimates it: the floor(q (n - 1))-th smallest value (0-based)."""
    v = np.sort(np.asarray(values, float), axis=-1)
    return v[..., int(np.floor(q * (v.shape[-1] - 1)))]


def _job(campaign, job_id):
    """The evaluation data of a merged file's job that this pairing reads."""
    g = campaign["file"]["jobs"][f"job-{int(job_id):06d}"]["evaluation"]
    return {"ee": float(g.attrs["ee_ergodic_bits_per_j"]),
            "batches": g["ee_batch_bits_per_j"][()], "batch_samples": g["batch_samples"][()],
            "stream": int(g.attrs["stream"]), "seed": int(g.attrs["seed"]),
            "eve_ee": g["eve_ee_bits_per_j"][()] if "eve_ee_bits_per_j" in g else None,
            "eve_x": g["eve_x_m"][()] if "eve_x_m" in g else None,
            "eve_y": g["eve_y_m"][()] if "eve_y_m" in g else None,
            "worst": float(g.attrs["eve_ee_worst_bits_per_j"]) if "eve_ee_worst_bits_per_j" in g.attrs else None}


def _paired_batches(x, y):
    """(mean, stderr, dof) of x - y at E's nominal position by paired batch means."""
    if not np.array_equal(x["batch_samples"], y["batch_samples"]):
        raise ValueError("the two jobs have different batch layouts: they are not paired")
    if len(x["batches"]) < 2:
        raise ValueError("paired batch means need 2 batches or more: evaluate with more samples per slot")
    return batch_means(x["batches"] - y["batches"], x["batch_samples"])


def _shared_mc(x, y):
    """(variance, dof) of the Monte Carlo error the positions of x - y share: none where both jobs'
    EEs at E's positions are exact (uavsec >= 0.3, which records E's worst position), else that at
    E's nominal position (older files drew them), as `campaign compare` pairs them."""
    if x["worst"] is not None and y["worst"] is not None:
        return 0.0, np.inf
    _, stderr, dof = _paired_batches(x, y)
    return stderr * stderr, dof


def nominal_difference(x, y):
    """(x - y, 95% CI half-width) of the EEs at E's nominal position, by paired batch means."""
    diff, stderr, dof = _paired_batches(x, y)
    return diff, t95(dof) * stderr


def mean_difference(x, y):
    """(mean over E's positions of x(w) - y(w), 95% CI half-width): the positions' spread plus the
    Monte Carlo error they share, at the Welch-Satterthwaite dof."""
    d = x["eve_ee"] - y["eve_ee"]
    over_positions = float(np.var(d, ddof=1) / len(d))
    mc, mc_dof = _shared_mc(x, y)
    return float(np.mean(d)), t95(satterthwaite(over_positions, len(d) - 1, mc, mc_dof)) * np.sqrt(over_positions + mc)


def tail_difference(x, y, q=TAIL_Q):
    """(q quantile over E's positions of x minus that of y, 95% CI half-width): a paired bootstrap
    over the positions (the same resampled positions for both designs, a fixed seed), its variance
    plus the shared Monte Carlo error's, normal quantile."""
    diff = float(quantile(x["eve_ee"], q) - quantile(y["eve_ee"], q))
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, len(x["eve_ee"]), size=(BOOTSTRAP_DRAWS, len(x["eve_ee"])))
    boot = quantile(x["eve_ee"][idx], q) - quantile(y["eve_ee"][idx], q)
    mc, _ = _shared_mc(x, y)
    return diff, t95(np.inf) * float(np.sqrt(np.var(boot, ddof=1) + mc))


def other_keys(campaign):
    """The sweep keys besides T, the planning and the true radius: each of their combinations (with T)
    is a group of its own in every robust table and figure."""
    return [k for k in campaign["sweep_keys"] if k not in ("t_s", "eve_radius_m", "truth_eve_radius_m")]


def _canonical(v):
    """A sweep value as a dictionary key: NaN (a truth key its model leaves absent) is None."""
    v = float(v)
    return None if np.isnan(v) else v


def group_order(group):
    """Sort key of a group (group_of): an absent truth key (None) first."""
    return tuple(-np.inf if v is None else v for v in group)


def group_of(campaign, i):
    """(t_s, value of each of other_keys) of summary row i: what a robust design and its twin share."""
    s = campaign["summary"]
    t_s = float(campaign["file"]["jobs"][f"job-{int(s['job_id'][i]):06d}"].attrs["t_s"])
    return (t_s,) + tuple(_canonical(s[k][i]) for k in other_keys(campaign))


def truth_radius(campaign, i):
    """E's true radius of summary row i: 0 where its truth model leaves E known (absent key or NaN)."""
    s = campaign["summary"]
    r = float(s["truth_eve_radius_m"][i]) if "truth_eve_radius_m" in s else 0.0
    return 0.0 if np.isnan(r) else r


def pairs(campaign):
    """Each ok job planned for eve_radius_m > 0 with its nominal twin (eve_radius_m = 0, the same
    group_of, true radius, algorithm and replication): [(key, robust job, nominal job)], key =
    {"group", "t_s", "algorithm", "replication", "eve_radius_m", "truth_eve_radius_m"}. Raises
    ValueError when the campaign sweeps no eve_radius_m > 0 or no 0, when a radius 0 is recorded as
    NaN (merged by a uavsec < 0.3 that did not pair planning radii: merge again), or when a twin was
    evaluated on another stream or at other E positions."""
    s = campaign["summary"]
    if "eve_radius_m" not in campaign["sweep_keys"]:
        raise ValueError("the campaign does not sweep eve_radius_m: there are no robust designs to pair")
    radii = s["eve_radius_m"].astype(float)
    if np.isnan(radii).any():
        raise ValueError("eve_radius_m is NaN in summary/: the file was merged by a uavsec whose planning "
                         "radii did not share streams; run and merge the campaign again")
    if not (radii == 0).any() or not (radii > 0).any():
        raise ValueError("pairing robust with nominal designs needs eve_radius_m = 0 and a radius > 0 in the "
                         f"sweep (it has {sorted(set(radii.tolist()))})")
    ok = np.flatnonzero(s["status"] == "ok")
    index = {}
    for j in ok:
        if radii[j] == 0.0:
            index[(group_of(campaign, j), truth_radius(campaign, j), str(s["algorithm"][j]),
                   int(s["replication"][j]))] = j
    out = []
    for i in ok:
        if radii[i] == 0.0:
            continue
        group, truth_r = group_of(campaign, i), truth_radius(campaign, i)
        algorithm, replication = str(s["algorithm"][i]), int(s["replication"][i])
        j = index.get((group, truth_r, algorithm, replication))
        if j is None:
            continue
        x, y = _job(campaign, s["job_id"][i]), _job(campaign, s["job_id"][j])
        if x["stream"] != y["stream"] or x["seed"] != y["seed"]:
            raise ValueError(f"jobs {s['job_id'][i]} and {s['job_id'][j]} were evaluated on different "
                             "streams or seeds: merged by a uavsec that did not pair planning radii")
        if x["eve_ee"] is not None and not (np.array_equal(x["eve_x"], y["eve_x"]) and
                                            np.array_equal(x["eve_y"], y["eve_y"])):
            raise ValueError(f"jobs {s['job_id'][i]} and {s['job_id'][j]} drew E's positions differently")
        key = {"group": group, "t_s": group[0], "algorithm": algorithm, "replication": replication,
               "eve_radius_m": float(radii[i]), "truth_eve_radius_m": truth_r}
        out.append((key, x, y))
    return out
