#!/usr/bin/python3
"""Draws the paper's figures and more from a merged campaign file, as PNG and PDF.

    analysis/make_figures.py results/paper.h5 --out figures/
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import figures  # noqa: E402
import uavsec_reader  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="merged campaign file (uavsec campaign merge)")
    parser.add_argument("--out", default="figures", help="output directory (default: figures)")
    args = parser.parse_args()
    try:
        paths = figures.make_all(args.results, args.out)
    except uavsec_reader.FormatError as e:
        print(f"make_figures: error: {e}", file=sys.stderr)
        return 3
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
