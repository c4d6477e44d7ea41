#!/usr/bin/python3
"""The result tables of docs/results.md from merged campaign files.

    analysis/tables.py --results results/ --doc docs/results.md          # rewrite the tables in place
    analysis/tables.py --results results/ --doc docs/results.md --check  # exit 1 if any table differs

The command of the uavsec_analysis package (installed: `uavsec-tables`), runnable from a checkout.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from uavsec_analysis.tables import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
