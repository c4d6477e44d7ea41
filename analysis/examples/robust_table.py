#!/usr/bin/python3
"""What robust planning costs and buys, from a merged data/campaigns/robust.ini file
(usage: robust_table.py results/robust.h5): for each algorithm, the designs planned for E in discs
of each radius evaluated with E in each true disc (bit/J: the EE at E's nominal position, the mean
and 5% quantile over E's positions with their 95% CIs, and E's worst position), then each robust
design minus the nominal one, paired (uavsec_analysis.robust)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from uavsec_analysis import figures, reader, tables  # noqa: E402


def notes(campaign):
    """What the tables leave out: other replications, and failed or missing jobs."""
    s = campaign["summary"]
    out = []
    replications = int(s["replication"].max()) + 1 if len(s["replication"]) else 0
    if replications > 1:
        out.append(f"replication 0 of {replications} (the others pair alike: uavsec_analysis.robust.pairs)")
    lost = figures.lost_jobs_message(campaign)
    if lost:
        out.append(lost.replace("every figure shows the others and says so in its title",
                                "their rows are absent"))
    return out


def main(path):
    campaign = reader.read_campaign(path)
    try:
        for note in notes(campaign):
            print(f"Note: {note}.\n")
        for algorithm in tables._robustness_algorithms(campaign):
            table = tables.robust_designs_table(campaign, algorithm)
            if len(table.splitlines()) > 2:
                print(f"{algorithm}:\n\n{table}\n")
        if not any(reader.value(v) > 0 for v in campaign["summary"].get("truth_eve_radius_m", [])
                   if v == v):
            print("No job evaluates E in a disc (truth_eve_radius_m > 0): the pairs hold the price at "
                  "E's estimate only.\n")
        print(f"Robust minus nominal design, paired:\n\n{tables.robust_pairs_table(campaign)}")
    except ValueError as e:
        print(f"robust_table: {path}: {e}", file=sys.stderr)
        return 2
    finally:
        campaign["file"].close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
