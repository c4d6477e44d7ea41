"""Analysis of uavsec's HDF5 files: the reader, the figures and the tables of docs/results.md.

    from uavsec_analysis import reader
    df = reader.summary_frame("results/paper.h5")   # one row per job, as a pandas DataFrame
"""
from .reader import FormatError, comparison_frame, open_file, read_campaign, read_design, summary_frame  # noqa: F401

__version__ = "0.3.0"
