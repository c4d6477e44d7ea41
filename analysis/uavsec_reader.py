"""Reads uavsec's HDF5 files (design, job and merged campaign files) into plain numpy arrays.

Every file starts with a `format` and a `format_version` attribute; `open_file` refuses unknown
formats and newer major versions with a clear message. Use with /usr/bin/python3 (Debian's h5py).
"""
import h5py
import numpy as np

# The versions of each format this reader understands (see README.md, "Design files").
KNOWN_FORMATS = {"uavsec-design": 2, "uavsec-job": 2, "uavsec-campaign": 2}


class FormatError(ValueError):
    """The file is not a uavsec file of a format and version this reader knows."""


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def open_file(path, expect=None):
    """Opens a uavsec file read-only after checking its format (and `expect`, if given)."""
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise FormatError(f"{path}: not an HDF5 file ({e})") from e
    fmt = _text(f.attrs.get("format", ""))
    if fmt not in KNOWN_FORMATS:
        f.close()
        raise FormatError(f"{path}: format '{fmt}' is not a uavsec format {sorted(KNOWN_FORMATS)}")
    version = int(f.attrs.get("format_version", -1))
    if version < 1 or version > KNOWN_FORMATS[fmt]:
        f.close()
        raise FormatError(f"{path}: {fmt} version {version}; this reader knows up to {KNOWN_FORMATS[fmt]}")
    if expect is not None and fmt not in ((expect,) if isinstance(expect, str) else tuple(expect)):
        f.close()
        raise FormatError(f"{path}: a '{fmt}' file, expected {expect}")
    return f


def read_design(group):
    """A design (a design or job file's root, or a merged file's jobs/job-NNNNNN group) as a dict:
    arrays q_m (N+1 x 2), p_s_w, p_u_w, speed_mps, energy_j, ... and scalar attributes; the
    evaluation, when present, as the dict under 'evaluation'."""
    out = {name: np.asarray(group[name][()]) for name in group if isinstance(group[name], h5py.Dataset)}
    out.update({k: (_text(v) if isinstance(v, (bytes, str)) else v.item() if hasattr(v, "item") else v)
                for k, v in group.attrs.items()})
    out["t_slot_s"] = np.arange(1, len(out["p_s_w"]) + 1) * float(out["dt_s"])
    if "evaluation" in group:
        ev = group["evaluation"]
        out["evaluation"] = {name: np.asarray(ev[name][()]) for name in ev}
        out["evaluation"].update({k: (_text(v) if isinstance(v, (bytes, str)) else v.item())
                                  for k, v in ev.attrs.items()})
    return out


def read_campaign(path):
    """A merged campaign file: {'summary': {column: array}, 'comparison': {column: array},
    'sweep_keys': [...], 'attrs': {...}, 'file': the open h5py.File (for jobs)}."""
    f = open_file(path, expect="uavsec-campaign")

    def columns(group):
        cols = {}
        for name in group:
            data = group[name][()]
            cols[name] = np.array([_text(x) for x in data]) if data.dtype.kind in "OS" else np.asarray(data)
        return cols

    return {
        "summary": columns(f["summary"]),
        "comparison": columns(f["comparison"]),
        "sweep_keys": [_text(k) for k in f["sweep_keys"][()]],
        "attrs": {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()},
        "file": f,
    }


def job(campaign, job_id):
    """The design (with evaluation) of one job of a merged campaign."""
    return read_design(campaign["file"]["jobs"][f"job-{int(job_id):06d}"])
