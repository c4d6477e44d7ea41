#!/usr/bin/python3
"""What robust planning costs and buys: one row per design and truth radius of a merged
data/campaigns/robust.ini file (usage: robust_table.py results/robust.h5), in bit/J: the EE at E's
nominal position with its 95% CI, the mean and the 5% quantile over E's positions with their 95%
CIs, and the worst position's EE (a dense search of the disc)."""
import sys

import h5py


def rows(path):
    with h5py.File(path, "r") as f:
        for name in sorted(f["jobs"]):
            job = f["jobs"][name]
            if job.attrs["status"] != b"ok" and job.attrs["status"] != "ok":
                continue
            e = job["evaluation"]
            a = e.attrs
            text = lambda v: v.decode() if isinstance(v, bytes) else v
            yield {
                "t_s": float(job.attrs["t_s"]),
                "algorithm": text(job.attrs["algorithm"]),
                "plan_r": float(job.attrs.get("eve_radius_m", 0.0)),
                "truth_r": float(a.get("truth_eve_radius_m", 0.0)),
                "nominal": (a["ee_ergodic_bits_per_j"], a["ee_ergodic_ci95_high"] - a["ee_ergodic_bits_per_j"]),
                "mean": (a.get("eve_ee_mean_bits_per_j"), a.get("eve_ee_mean_ci95_low"), a.get("eve_ee_mean_ci95_high")),
                "q05": (a.get("eve_ee_q05_bits_per_j"), a.get("eve_ee_q05_ci95_low"), a.get("eve_ee_q05_ci95_high")),
                "worst": a.get("eve_ee_worst_bits_per_j"),
            }


def cell(triple):
    value, low, high = triple
    return "" if value is None else f"{value:.0f} [{low:.0f}, {high:.0f}]"


def main(path):
    print("| T (s) | algorithm | planned for r (m) | E in a disc of r (m) | EE at nominal E | mean over E (95% CI) | 5% quantile (95% CI) | worst position |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in sorted(rows(path), key=lambda r: (r["t_s"], r["algorithm"], r["truth_r"], r["plan_r"])):
        worst = "" if r["worst"] is None else f"{r['worst']:.0f}"
        print(f"| {r['t_s']:.0f} | {r['algorithm']} | {r['plan_r']:.0f} | {r['truth_r']:.0f} | "
              f"{r['nominal'][0]:.0f} +- {r['nominal'][1]:.0f} | {cell(r['mean'])} | {cell(r['q05'])} | {worst} |")


if __name__ == "__main__":
    main(sys.argv[1])
