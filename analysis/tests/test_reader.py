"""The reader on the committed fixture (tiny.h5) and on copies of it rewritten the ways the C++
writer may change: fixed-length strings, format_version 2, extra datasets and attributes.
Expected values are read directly with h5py."""
import shutil

import h5py
import numpy as np
import pandas as pd
import pytest

from conftest import FIXTURE
from uavsec_analysis import figures, reader, seal


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def test_campaign_columns_are_the_files_with_str_strings():
    campaign = reader.read_campaign(FIXTURE)
    try:
        with h5py.File(FIXTURE, "r") as f:
            assert set(campaign["summary"]) == set(f["summary"])
            for name, col in campaign["summary"].items():
                raw = f["summary"][name][()]
                if raw.dtype.kind in "OS":
                    assert all(type(x) is str for x in col.tolist()), name
                    assert col.tolist() == [x.decode() for x in raw]
                else:
                    np.testing.assert_array_equal(col, raw)
            assert campaign["sweep_keys"] == ["sigma_rsi2_dbm", "t_s"]
            assert campaign["attrs"]["campaign_name"] == "tiny"
    finally:
        campaign["file"].close()


def test_summary_frame_is_a_dataframe_of_every_job():
    df = reader.summary_frame(FIXTURE)
    assert isinstance(df, pd.DataFrame)
    with h5py.File(FIXTURE, "r") as f:
        assert len(df) == len(f["jobs"]) == 16
        for _, row in df.iterrows():
            job = f["jobs"][f"job-{int(row['job_id']):06d}"]
            assert row["algorithm"] == text(job.attrs["algorithm"])
            assert type(row["algorithm"]) is str and type(row["status"]) is str
            assert row["t_s"] == job.attrs["t_s"]
            assert row["sigma_rsi2_dbm"] == job.attrs["sigma_rsi2_dbm"]
            assert row["ee_ergodic_bits_per_j"] == job["evaluation"].attrs["ee_ergodic_bits_per_j"]
    pivot = df.pivot_table(index="algorithm", columns="t_s", values="ee_ergodic_bits_per_j", aggfunc="count")
    assert (pivot == 2).all().all()  # two LIL values per algorithm and T
    comparison = reader.comparison_frame(FIXTURE)
    assert set(comparison["reference"]) <= {"P&T"} and len(comparison) == 4 * 3


def _copy(tmp_path, name="copy.h5"):
    path = str(tmp_path / name)
    shutil.copy(FIXTURE, path)
    return path


def _to_fixed_length(group, name, pad=h5py.h5t.STR_NULLPAD):
    """Rewrites a string dataset with fixed-length strings, as h5py returns them: bytes."""
    strings = [text(x) for x in group[name][()]]
    size = max(len(s.encode()) for s in strings) + 3
    tid = h5py.h5t.TypeID.copy(h5py.h5t.C_S1)
    tid.set_size(size)
    tid.set_strpad(pad)
    del group[name]
    space = h5py.h5s.create_simple((len(strings),))
    dset = h5py.h5d.create(group.id, name.encode(), tid, space)
    filler = b" " if pad == h5py.h5t.STR_SPACEPAD else b"\0"
    dset.write(h5py.h5s.ALL, h5py.h5s.ALL, np.array([s.encode().ljust(size, filler) for s in strings],
                                                    dtype=f"S{size}"))


@pytest.mark.parametrize("pad", [h5py.h5t.STR_NULLPAD, h5py.h5t.STR_NULLTERM, h5py.h5t.STR_SPACEPAD])
def test_fixed_length_strings_read_as_str(tmp_path, pad):
    path = _copy(tmp_path)
    with h5py.File(path, "r+") as f:
        for group, names in [(f["summary"], ["algorithm", "status"]), (f["comparison"], ["reference", "benchmark"]),
                             (f, ["sweep_keys"])]:
            for name in names:
                _to_fixed_length(group, name, pad)
        assert f["summary"]["algorithm"].dtype.kind == "S"
        for g in [f, *f["jobs"].values()]:
            for k, v in list(g.attrs.items()):
                if isinstance(v, str):
                    g.attrs[k] = np.bytes_(v.encode())  # a fixed-length string attribute
        assert isinstance(f.attrs["format"], bytes)
        seal.seal(f)  # the same contents as uavsec would seal them
    fixed, original = reader.read_campaign(path), reader.read_campaign(FIXTURE)
    try:
        for table in ("summary", "comparison"):
            for name, col in original[table].items():
                assert fixed[table][name].tolist() == col.tolist(), name
        assert fixed["sweep_keys"] == original["sweep_keys"]
        assert fixed["attrs"]["campaign_name"] == "tiny"
        design = reader.job(fixed, 1)
        assert design["algorithm"] == "NJ/T" and design["status"] == "ok"
        assert figures.ee_versus_data(fixed, "t_s")[0][0] == {"sigma_rsi2_dbm": -80.0}
    finally:
        fixed["file"].close()
        original["file"].close()
    df = reader.summary_frame(path)
    assert all(type(x) is str for x in df["algorithm"]) and set(df["status"]) == {"ok"}


@pytest.mark.parametrize("fmt", ["uavsec-design", "uavsec-job", "uavsec-campaign"])
def test_versions_1_to_3_of_every_format_open_and_4_is_refused(tmp_path, fmt):
    path = str(tmp_path / "f.h5")
    for version in (1, 2, 3):
        with h5py.File(path, "w") as f:
            f.attrs["format"] = fmt
            f.attrs["format_version"] = version
            if version == 3:
                seal.seal(f)
        with reader.open_file(path) as f:
            assert int(f.attrs["format_version"]) == version
    with h5py.File(path, "r+") as f:  # a version 3 file must be sealed; 1 and 2 need not be
        del f.attrs[seal.SEAL_ATTRIBUTE]
    with pytest.raises(reader.FormatError, match="group '/' has no content_sha256"):
        reader.open_file(path)
    for version in (4, 0):
        with h5py.File(path, "w") as f:
            f.attrs["format"] = fmt
            f.attrs["format_version"] = version
        with pytest.raises(reader.FormatError, match=f"{fmt} version {version}; this reader knows versions 1 to 3"):
            reader.open_file(path)


def test_a_version_2_campaign_with_extra_content_reads(tmp_path):
    path = _copy(tmp_path)
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 2
        f.attrs["new_attribute"] = np.array([1.0, 2.0])
        f["summary"]["new_column"] = np.arange(16.0)
        f["summary"]["new_matrix"] = np.zeros((16, 3))
        f["summary"].create_group("new_group")
        f["comparison"]["new_column"] = np.arange(12)
        f.create_group("new_top_level_group")
        job = f["jobs"]["job-000000"]
        job.attrs["format_version"] = 2
        job["new_dataset"] = np.arange(5)
        job["evaluation"].create_group("new_evaluation_group")
        seal.seal(f)
    campaign = reader.read_campaign(path)
    try:
        np.testing.assert_array_equal(campaign["summary"]["new_column"], np.arange(16.0))
        assert "new_matrix" not in campaign["summary"] and "new_group" not in campaign["summary"]
        np.testing.assert_array_equal(campaign["attrs"]["new_attribute"], [1.0, 2.0])
        design = reader.job(campaign, 0)
        np.testing.assert_array_equal(design["new_dataset"], np.arange(5))
        assert "new_evaluation_group" not in design["evaluation"]
        assert figures.trajectories_data(campaign)[0][0] == {"sigma_rsi2_dbm": -80.0}
    finally:
        campaign["file"].close()
    assert "new_column" in reader.summary_frame(path)


def test_foreign_and_broken_files_are_refused(tmp_path):
    other = str(tmp_path / "other.h5")
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "not-uavsec"
    with pytest.raises(reader.FormatError, match="format 'not-uavsec' is not a uavsec format"):
        reader.open_file(other)
    plain = str(tmp_path / "text.h5")
    with open(plain, "w") as f:
        f.write("hello")
    with pytest.raises(reader.FormatError, match="not an HDF5 file"):
        reader.open_file(plain)
    design = str(tmp_path / "design.h5")
    with h5py.File(design, "w") as f:
        f.attrs["format"] = "uavsec-design"
        f.attrs["format_version"] = 1
    with pytest.raises(reader.FormatError, match="a 'uavsec-design' file, expected uavsec-campaign"):
        reader.read_campaign(design)
    headless = str(tmp_path / "headless.h5")
    with h5py.File(headless, "w") as f:
        f.attrs["format"] = "uavsec-campaign"
        f.attrs["format_version"] = 1
    with pytest.raises(reader.FormatError, match="a uavsec-campaign file without 'sweep_keys'"):
        reader.read_campaign(headless)


def test_the_reader_follows_the_declared_formats():
    # The formats and version it accepts, and what it needs of a merged file, are declared ones.
    assert set(reader.KNOWN_FORMATS) == {"uavsec-design", "uavsec-job", "uavsec-campaign"}
    assert set(reader.KNOWN_FORMATS.values()) == {reader.DECLARED["format_version"]}
    for member in reader.CAMPAIGN_MEMBERS:
        entry = reader.declared("uavsec-campaign", member)
        assert entry is not None and entry["required"] and entry["kind"] != "attribute", member
    # The summary columns the tables and figures read are declared, with their units.
    for column in ("ee_ergodic_bits_per_j", "ee_ergodic_stderr", "ee_bound_bits_per_j"):
        assert reader.declared("uavsec-campaign", "summary/" + column)["units"] == "bit/J"
    assert reader.declared("uavsec-design", "q_m")["shape"] == "N+1 x 2"
    assert reader.declared("uavsec-design", "no_such_object") is None
