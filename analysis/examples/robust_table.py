#!/usr/bin/python3
"""What robust planning costs and buys, from a merged data/campaigns/robust.ini file
(usage: robust_table.py results/robust.h5): for each algorithm, the designs planned for E in discs
of each radius evaluated with E in each true disc (bit/J: the EE at E's nominal position, the mean
and 5% quantile over E's positions with their 95% CIs, and E's worst position), then each robust
design minus the nominal one, paired (uavsec_analysis.robust)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from uavsec_analysis import reader, tables  # noqa: E402


def main(path):
    campaign = reader.read_campaign(path)
    try:
        for algorithm in tables._robustness_algorithms(campaign):
            print(f"{algorithm}:\n\n{tables.robust_designs_table(campaign, algorithm)}\n")
        print(f"Robust minus nominal design, paired:\n\n{tables.robust_pairs_table(campaign)}")
    except ValueError as e:
        print(f"robust_table: {path}: {e}", file=sys.stderr)
        return 2
    finally:
        campaign["file"].close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
