"""The reader of uavsec's HDF5 files under its former module name; see uavsec_analysis.reader."""
from uavsec_analysis.reader import *  # noqa: F401,F403
from uavsec_analysis.reader import FormatError, job, open_file, read_campaign, read_design  # noqa: F401
