#!/usr/bin/python3
"""Draws the paper's figures and more from a merged campaign file, as PNG and PDF.

    analysis/make_figures.py results/paper.h5 --out figures/

The command of the uavsec_analysis package (installed: `uavsec-figures`), runnable from a checkout.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from uavsec_analysis.figures import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
