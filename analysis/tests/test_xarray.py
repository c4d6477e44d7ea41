"""xarray (Debian python3-xarray with python3-h5netcdf) opens summary/ and comparison/ of a merged
file without options, through the dimension scales uavsec writes; its variables, dimension and
units agree with summary_frame / comparison_frame (h5py) and with the declared format tables."""
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from conftest import CLI, FIXTURE
from uavsec_analysis import reader, seal

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")

# The dimension of each table group: its scale dataset.
TABLES = {"summary": ("job_id", reader.summary_frame), "comparison": ("row", reader.comparison_frame)}

# Units of the sweep keys of these campaigns (kScenarioKeys, docs/model.md's scenario table).
SWEEP_UNITS = {"t_s": "s", "sigma_rsi2_dbm": "dBm"}


def _check_group(path, group):
    dim, frame_of = TABLES[group]
    df = frame_of(path)
    n = len(df)
    assert n > 0
    with xr.open_dataset(path, group=group, engine="h5netcdf") as ds:
        assert dict(ds.sizes) == {dim: n}
        assert set(ds.variables) == set(df.columns)
        for name in df.columns:
            var = ds[name]
            assert var.dims == (dim,), name
            values = var.values
            if df[name].dtype == object:  # strings: bytes in xarray (fixed-length), str in the frame
                assert values.dtype.kind == "S", name
                assert [v.decode() for v in values] == df[name].tolist(), name
                assert all(type(v) is str for v in df[name]), name
            else:
                np.testing.assert_array_equal(values, df[name].to_numpy(), err_msg=name)
            entry = reader.declared("uavsec-campaign", f"{group}/{name}")
            expected = SWEEP_UNITS[name] if entry is None else entry["units"]
            assert entry is not None or name in SWEEP_UNITS, name
            assert var.attrs.get("units", "") == expected, name
        # The dimension's own values: job ids in job-id order, row numbers 0, 1, ...
        if dim == "job_id":
            ids = ds["job_id"].values
            assert np.all(np.diff(ids) > 0)
            with h5py.File(path, "r") as f:
                assert sorted(int(k[len("job-"):]) for k in f["jobs"]) == ids.tolist()
        else:
            np.testing.assert_array_equal(ds["row"].values, np.arange(n))


@pytest.mark.parametrize("group", sorted(TABLES))
def test_committed_fixture_opens_in_xarray(group):
    _check_group(FIXTURE, group)


@pytest.mark.parametrize("group", sorted(TABLES))
def test_smoke_campaign_opens_in_xarray(smoke, group):
    _check_group(smoke[0], group)


def test_merged_file_without_scales_still_reads_and_checks(tmp_path):
    # A file merged before the scales existed: no comparison/row, no scale attributes.
    path = str(tmp_path / "old.h5")
    shutil.copy(FIXTURE, path)
    with h5py.File(path, "r+") as f:
        for group, (dim, _) in TABLES.items():
            g = f[group]
            for name in g:
                if name != dim:
                    g[name].dims[0].detach_scale(g[dim])
            data = g[dim][()]
            units = dict(g[dim].attrs).get("units")
            del g[dim]
            if group == "summary":  # job_id stays, as a plain column
                g[dim] = data
                if units is not None:
                    g[dim].attrs["units"] = units
        seal.seal(f)
    with pytest.raises(ValueError, match="phony_dims"):
        xr.open_dataset(path, group="summary", engine="h5netcdf").load()
    with xr.open_dataset(path, group="summary", engine="h5netcdf", phony_dims="sort") as ds:
        assert ds.sizes[next(iter(ds.sizes))] == len(reader.summary_frame(FIXTURE))
    assert reader.summary_frame(path).equals(reader.summary_frame(FIXTURE))
    assert "row" not in reader.comparison_frame(path)
    check = subprocess.run([CLI, "info", path, "--check"], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr
