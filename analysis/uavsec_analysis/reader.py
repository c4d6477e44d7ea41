"""Reads uavsec's HDF5 files (design, job and merged campaign files) into numpy arrays and pandas.

Every file starts with a `format` and a `format_version` attribute; `open_file` refuses unknown
formats and newer versions with a clear message, and a file whose content seal (docs/formats.md)
does not match: one edited after uavsec wrote it. Strings always come back as `str`, whether the
file stores them as variable- or fixed-length HDF5 strings (h5py returns the latter as bytes).
Datasets and attributes this reader does not know are kept (designs) or ignored (tables), so that
files with more content than it expects still read.
"""
import json
import os

import h5py
import numpy as np

from . import seal

# Every file kind's declared objects (`uavsec info --formats --json`, generated from
# src/uavsec/io/formats.cc; a test keeps the copy in sync): {"format_version": V, "files":
# {format: [{"path", "kind", "shape", "type", "units", "description", "required"}, ...]}}.
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "formats.json")) as _f:
    DECLARED = json.load(_f)

# The registries, in the same file (generated with the formats, in registry order): every
# algorithm {"name", "description", "role", "compared_with", "in_default_campaign"}
# (src/uavsec/plan/algorithm.cc) and every truth key {"name", "unit", "min", "max", "step",
# "description", "absent", "part"} (src/uavsec/model/truth.cc).
ALGORITHMS = DECLARED["algorithms"]
TRUTH_KEYS = DECLARED["truth_keys"]

# The newest version of each format this reader understands (the declared one); every version
# from 1 up to it reads.
KNOWN_FORMATS = {fmt: DECLARED["format_version"] for fmt in DECLARED["files"]}

# What read_campaign needs of a merged file (declared required: test_reader checks it).
CAMPAIGN_MEMBERS = ("sweep_keys", "summary", "jobs")


def declared(fmt, path):
    """The declared entry of `path` in a file of `fmt` (placeholders such as {sweep key} are
    not expanded), or None."""
    return next((e for e in DECLARED["files"].get(fmt, []) if e["path"] == path), None)



class FormatError(ValueError):
    """The file is not a uavsec file of a format and version this reader knows."""


def text(value):
    """A string attribute or element as str (fixed-length HDF5 strings arrive as bytes, NUL-padded)."""
    if isinstance(value, bytes):
        return value.decode("utf-8").rstrip("\x00")
    return str(value)


def value(v):
    """An attribute value as str, a Python scalar, a list of str or a numpy array."""
    if isinstance(v, (bytes, str)):
        return text(v)
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "OSU":
            return [text(x) for x in v.ravel()]
        return v.item() if v.size == 1 and v.ndim == 0 else v
    return v.item() if hasattr(v, "item") else v


def _strings_or_array(dataset):
    """A dataset's contents; string datasets (fixed or variable length) as a numpy array of str."""
    data = dataset[()]
    if h5py.check_string_dtype(dataset.dtype) is not None or data.dtype.kind in "OS":
        pad_spaces = (dataset.id.get_type().get_strpad() == h5py.h5t.STR_SPACEPAD
                      if dataset.dtype.kind == "S" else False)
        strings = [text(x) for x in np.ravel(data)]
        if pad_spaces:
            strings = [s.rstrip(" ") for s in strings]
        return np.array(strings, dtype=str).reshape(np.shape(data))
    return np.asarray(data)


def open_file(path, expect=None):
    """Opens a uavsec file read-only after checking its format (and `expect`, if given)."""
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise FormatError(f"{path}: not an HDF5 file ({e})") from e
    fmt = text(f.attrs.get("format", ""))
    if fmt not in KNOWN_FORMATS:
        f.close()
        raise FormatError(f"{path}: format '{fmt}' is not a uavsec format {sorted(KNOWN_FORMATS)}")
    version = int(f.attrs.get("format_version", -1))
    if version < 1 or version > KNOWN_FORMATS[fmt]:
        f.close()
        raise FormatError(f"{path}: {fmt} version {version}; this reader knows versions 1 to {KNOWN_FORMATS[fmt]}")
    if expect is not None and fmt not in ((expect,) if isinstance(expect, str) else tuple(expect)):
        f.close()
        raise FormatError(f"{path}: a '{fmt}' file, expected {expect}")
    try:
        seal.verify(f, shown_as=path)
    except seal.SealError as e:
        f.close()
        raise FormatError(str(e)) from e
    return f


def read_design(group):
    """A design (a design or job file's root, or a merged file's jobs/job-NNNNNN group) as a dict:
    arrays q_m (N+1 x 2), p_s_w, p_u_w, speed_mps, energy_j, ... and scalar attributes; the
    evaluation, when present, as the dict under 'evaluation'."""
    out = {name: _strings_or_array(group[name]) for name in group if isinstance(group[name], h5py.Dataset)}
    out.update({k: value(v) for k, v in group.attrs.items()})
    out["t_slot_s"] = np.arange(1, len(out["p_s_w"]) + 1) * float(out["dt_s"])
    if "evaluation" in group:
        ev = group["evaluation"]
        out["evaluation"] = {name: _strings_or_array(ev[name]) for name in ev if isinstance(ev[name], h5py.Dataset)}
        out["evaluation"].update({k: value(v) for k, v in ev.attrs.items()})
    return out


def _columns(group):
    """The 1-D datasets of a table group (summary/ or comparison/) of one common length; other
    members (groups, 2-D datasets, datasets of another length) are not columns and are skipped."""
    cols = {}
    for name in group:
        member = group[name]
        if isinstance(member, h5py.Dataset) and member.ndim == 1:
            cols[name] = _strings_or_array(member)
    lengths = {len(c) for c in cols.values()}
    if len(lengths) > 1:
        key = "job_id" if "job_id" in cols else "point" if "point" in cols else next(iter(cols))
        n = len(cols[key])
        cols = {k: v for k, v in cols.items() if len(v) == n}
    return cols


def _algorithm_table(group):
    """The registry uavsec merged the file with: [{'name', 'description', 'role', 'compared_with':
    [names], 'source_power_block', 'jamming_block', 'trajectory_block'}], in registry order."""
    cols = {k: group[k][()] for k in group}
    out = []
    for i in range(len(cols["name"])):
        row = {k: (text(v[i]) if v.dtype.kind in "SOU" else bool(v[i])) for k, v in cols.items()}
        row["compared_with"] = row["compared_with"].split()
        out.append(row)
    return out


def algorithm_names(campaign, **flags):
    """The registry's algorithm names, in its order; flags (e.g. trajectory_block=True) filter."""
    return [a["name"] for a in campaign["algorithms"] if all(a[k] == v for k, v in flags.items())]


def ee_ergodic_ci95(campaign, i):
    """Half-width of the 95% CI of summary row i's true ergodic EE as its evaluation recorded it
    (Student t on samples per slot - 1, the C++ HalfWidth95: the analysis never builds a CI of its
    own): the job's evaluation/ee_ergodic_ci95_high. The summary's column is the same in files
    merged now; older merges wrote it with the normal quantile."""
    s = campaign["summary"]
    attrs = campaign["file"]["jobs"][f"job-{int(s['job_id'][i]):06d}"]["evaluation"].attrs
    return float(attrs["ee_ergodic_ci95_high"] - attrs["ee_ergodic_bits_per_j"])


def read_campaign(path):
    """A merged campaign file: {'algorithms': the registry (see _algorithm_table),
    'summary': {column: array}, 'comparison': {column: array},
    'sweep_keys': [...], 'attrs': {...}, 'file': the open h5py.File (for jobs), 'path'}."""
    f = open_file(path, expect="uavsec-campaign")
    for member in CAMPAIGN_MEMBERS:
        if member not in f:
            f.close()
            raise FormatError(f"{path}: a uavsec-campaign file without '{member}'")
    if "algorithms" not in f:
        f.close()
        raise FormatError(f"{path}: no 'algorithms' table (merged by uavsec < 0.3.0): "
                          "merge its campaign directories again")
    return {
        "algorithms": _algorithm_table(f["algorithms"]),
        "summary": _columns(f["summary"]),
        "comparison": _columns(f["comparison"]) if "comparison" in f else {},
        "sweep_keys": [text(k) for k in np.ravel(f["sweep_keys"][()])],
        "attrs": {k: value(v) for k, v in f.attrs.items()},
        "file": f,
        "path": str(path),
    }


def job(campaign, job_id):
    """The design (with evaluation) of one job of a merged campaign."""
    return read_design(campaign["file"]["jobs"][f"job-{int(job_id):06d}"])


def _frame(path_or_campaign, table):
    import pandas as pd  # only the DataFrame readers need pandas

    if isinstance(path_or_campaign, dict):
        return pd.DataFrame(path_or_campaign[table])
    campaign = read_campaign(path_or_campaign)
    try:
        return pd.DataFrame(campaign[table])
    finally:
        campaign["file"].close()


def summary_frame(path_or_campaign):
    """The summary table (one row per job: algorithm, status, sweep keys, EE columns, ...) of a
    merged campaign file as a pandas DataFrame, strings as str."""
    return _frame(path_or_campaign, "summary")


def comparison_frame(path_or_campaign):
    """The comparison table (one row per point, reference and benchmark: paired gains with 95% CIs)
    of a merged campaign file as a pandas DataFrame, strings as str."""
    return _frame(path_or_campaign, "comparison")
