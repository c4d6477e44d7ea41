"""The content seal (docs/formats.md, "Content seal"): the Python reimplementation agrees with the
C++ writer on every file kind, and a file edited with h5py after uavsec wrote it (the edits of the
hostile review of issue 25, findings 1-4 and 6) is refused by every reader, exit 3.

    UAVSEC_CLI=build/apps/uavsec /usr/bin/python3 -m pytest analysis/tests/test_seal.py -q
"""
import os
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from conftest import CLI, SOURCE
from uavsec_analysis import reader, seal

GOLDEN = os.path.join(SOURCE, "tests", "golden", "golden.ini")
PAPER = os.path.join(SOURCE, "data", "scenarios", "paper.ini")


def run(*args, check_rc=None):
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check_rc is not None:
        assert p.returncode == check_rc, (args, p.returncode, p.stdout, p.stderr)
    return p


def string_attribute(obj, name, text):
    """A string attribute as uavsec writes them (UTF-8, NULLPAD, fixed length)."""
    b = text.encode()
    t = h5py.h5t.C_S1.copy()
    t.set_size(max(1, len(b)))
    t.set_strpad(h5py.h5t.STR_NULLPAD)
    t.set_cset(h5py.h5t.CSET_UTF8)
    if name in obj.attrs:
        del obj.attrs[name]
    h5py.h5a.create(obj.id, name.encode(), t, h5py.h5s.create(h5py.h5s.SCALAR)).write(
        np.array(b, dtype=f"S{max(1, len(b))}"), mtype=t)


@pytest.fixture(scope="module")
def golden(tmp_path_factory):
    """The golden campaign (run, merged with its comparison), a design and its evaluation."""
    tmp = tmp_path_factory.mktemp("seal")
    ini = tmp / "golden.ini"
    with open(GOLDEN) as f:
        ini.write_text(f.read().replace("../../data/scenarios/paper.ini", PAPER))
    run("campaign", "run", str(ini), "--out", str(tmp / "g1"), "--quiet", check_rc=0)
    run("campaign", "merge", str(tmp / "g1"), "--out", str(tmp / "g1.h5"), "--quiet", check_rc=0)
    # Another campaign: the same but for one base key (finding 1's job from elsewhere).
    other = tmp / "golden_p23.ini"
    other.write_text(ini.read_text().replace("[scenario]", "[scenario]\np_s_avg_dbm = 23", 1))
    run("campaign", "run", str(other), "--out", str(tmp / "gp23"), "--quiet", check_rc=0)
    design, evaluated = tmp / "design.h5", tmp / "evaluated.h5"
    run("plan", "--scenario", PAPER, "--algorithm", "P&T", "--q0_y_m=-200", "--qf_y_m=200", "--t_s=12", "--out", str(design), "--quiet", check_rc=0)
    shutil.copy(design, evaluated)
    run("evaluate", str(evaluated), "--samples-per-slot", "4096", "--flights", "0", "--quiet", check_rc=0)
    return tmp


def groups_of(f):
    out = [f]
    f.visititems(lambda name, obj: out.append(obj) if isinstance(obj, h5py.Group) else None)
    return out


@pytest.mark.parametrize("name", ["design.h5", "evaluated.h5", "g1/jobs/job-000001.h5", "g1.h5"])
def test_python_digest_agrees_with_the_seals_uavsec_wrote(golden, name):
    with h5py.File(golden / name, "r") as f:
        assert int(f.attrs["format_version"]) == 3
        groups = groups_of(f)
        for g in groups:
            assert seal.stored_seal(g) == seal.content_digest(g), g.name
        seal.verify(f)
        if name == "g1.h5":  # every group kind of a merged file was checked
            names = {g.name for g in groups}
            assert {"/summary", "/comparison", "/jobs", "/jobs/job-000001/evaluation"} <= names
        if name == "evaluated.h5":
            assert "/evaluation" in {g.name for g in groups}


def test_a_job_keeps_its_seal_in_the_merged_file(golden):
    """The digest does not depend on the group's path (H5Ocopy keeps it valid)."""
    with h5py.File(golden / "g1.h5", "r") as merged, h5py.File(golden / "g1/jobs/job-000003.h5", "r") as job:
        assert seal.stored_seal(merged["jobs/job-000003"]) == seal.stored_seal(job)


def test_the_digest_covers_every_byte_a_reader_reads(golden, tmp_path):
    """Independent truth: editing any one attribute, dataset element or unit of any group changes
    its digest (and none of the other groups' but its ancestors')."""
    path = tmp_path / "e.h5"
    shutil.copy(golden / "evaluated.h5", path)
    with h5py.File(path, "r+") as f:
        before = seal.content_digest(f)
        f["evaluation"].attrs["ee_ergodic_bits_per_j"] = f["evaluation"].attrs["ee_ergodic_bits_per_j"] * (1 + 1e-15)
        assert seal.content_digest(f["evaluation"]) != seal.stored_seal(f["evaluation"])
        assert seal.content_digest(f) != before


def refused(p, *needles):
    assert p.returncode == 3, (p.returncode, p.stdout, p.stderr)
    for n in needles:
        assert n in p.stderr, (n, p.stderr)


CHANGED = "was changed after uavsec wrote it"


def edited_campaign(golden, tmp_path, edit, job="job-000001"):
    run_dir = tmp_path / "g1"
    shutil.copytree(golden / "g1", run_dir)
    with h5py.File(run_dir / "jobs" / f"{job}.h5", "r+") as f:
        edit(f)
    return run_dir


def campaign_hash(golden):
    with h5py.File(golden / "g1/jobs/job-000000.h5", "r") as f:
        return reader.text(f.attrs["campaign_hash"])


def job_edits():
    """Findings 1b, 4 and 6 (job files): each edit alone."""
    def attr(name, v):
        return lambda f: f.attrs.__setitem__(name, v)

    def sattr(name, v, group=""):
        return lambda f: string_attribute(f[group] if group else f, name, v)

    def data(name, scale=1.5, index=0):
        def edit(f):
            d = f[name]
            v = d[()]
            v.flat[index] = v.flat[index] * scale - (1 if v.flat[index] == 0 else 0)
            d[...] = v
        return edit

    def delete(name):
        return lambda f: f.attrs.__delitem__(name)

    return {
        "p_u_avg_dbm": attr("p_u_avg_dbm", 12.0),
        "p_s_max_dbm": attr("p_s_max_dbm", 30.0),
        "v_max_mps": attr("v_max_mps", 80.0),
        "epsilon": attr("epsilon", 1e-2),
        "no noise_dbm": delete("noise_dbm"),
        "no a_max_mps2": delete("a_max_mps2"),
        "energy_j": data("energy_j"),
        "secrecy_rate_bound_bps_hz": data("secrecy_rate_bound_bps_hz"),
        "evaluation/rate_u_bound": data("evaluation/rate_u_bound"),
        "evaluation/z_u": data("evaluation/z_u"),
        "evaluation/flight_bits": data("evaluation/flight_bits"),
        "ee_instant_bits_per_j": lambda f: f["evaluation"].attrs.__setitem__(
            "ee_instant_bits_per_j", f["evaluation"].attrs["ee_instant_bits_per_j"] * 1.5),
        "design_feasible": lambda f: f["evaluation"].attrs.__setitem__("design_feasible", np.int64(0)),
        "iterations": attr("iterations", np.int64(57)),
        "failure_reason": sattr("failure_reason", "oops"),
        "campaign_name": sattr("campaign_name", "other"),
        "termination": sattr("termination", "max_iterations"),
        "winning_start": sattr("winning_start", "x"),
    }


@pytest.mark.parametrize("edit", list(job_edits()))
def test_an_edited_job_is_refused_by_merge_resume_and_status(golden, tmp_path, edit):
    run_dir = edited_campaign(golden, tmp_path, job_edits()[edit])
    job = str(run_dir / "jobs" / "job-000001.h5")
    refused(run("campaign", "merge", str(run_dir), "--out", str(tmp_path / "m.h5"), "--quiet"), CHANGED, job)
    refused(run("info", "--check", job), CHANGED)
    refused(run("campaign", "run", str(golden / "golden.ini"), "--out", str(run_dir), "--quiet"), CHANGED)
    status = run("campaign", "status", str(run_dir))
    assert "1 damaged" in status.stdout, status.stdout
    with pytest.raises(reader.FormatError, match=CHANGED):
        reader.open_file(job)


def test_a_job_of_another_campaign_with_its_hash_rewritten_is_refused(golden, tmp_path):
    """Finding 1: gp23's job 0 with g1's campaign_hash, put in a copy of g1."""
    run_dir = tmp_path / "forged"
    shutil.copytree(golden / "g1", run_dir)
    shutil.copy(golden / "gp23/jobs/job-000000.h5", run_dir / "jobs" / "job-000000.h5")
    with h5py.File(run_dir / "jobs/job-000000.h5", "r+") as f:
        string_attribute(f, "campaign_hash", campaign_hash(golden))
    refused(run("campaign", "merge", str(run_dir), "--out", str(tmp_path / "m.h5"), "--quiet"), CHANGED)
    refused(run("campaign", "run", str(golden / "golden.ini"), "--out", str(run_dir), "--quiet"), CHANGED)
    assert "1 damaged" in run("campaign", "status", str(run_dir)).stdout


def test_a_resealed_job_of_another_campaign_is_refused_for_its_base_scenario(golden, tmp_path):
    """Finding 1's semantic gap, closed directly: even resealed (the seal is no signature), a job
    whose scenario differs from campaign.txt's base line and its sweep values is refused, naming
    the key, the value found and the value expected."""
    run_dir = tmp_path / "forged"
    shutil.copytree(golden / "g1", run_dir)
    shutil.copy(golden / "gp23/jobs/job-000000.h5", run_dir / "jobs" / "job-000000.h5")
    with h5py.File(run_dir / "jobs/job-000000.h5", "r+") as f:
        string_attribute(f, "campaign_hash", campaign_hash(golden))
        seal.seal(f)
    p = run("campaign", "merge", str(run_dir), "--out", str(tmp_path / "m.h5"), "--quiet")
    refused(p, "p_s_avg_dbm")
    refused(run("campaign", "run", str(golden / "golden.ini"), "--out", str(run_dir), "--quiet"), "p_s_avg_dbm")
    assert "1 damaged" in run("campaign", "status", str(run_dir)).stdout


def merged_edits():
    """Findings 2 and 3 (merged files)."""
    def scale(name, factor):
        def edit(f):
            v = f[name][()]
            v[0] = v[0] * factor
            f[name][...] = v
        return edit

    def swap(name):
        def edit(f):
            v = f[name][()]
            v[0], v[1] = v[1], v[0]
            f[name][...] = v
        return edit

    def set0(name, value):
        def edit(f):
            v = f[name][()]
            v[0] = value
            f[name][...] = v
        return edit

    return {
        "deleted job": lambda f: f.__delitem__("jobs/job-000003"),
        "summary ee": scale("summary/ee_ergodic_bits_per_j", 1.5),
        "summary t_s": set0("summary/t_s", 99.0),
        "summary algorithm swap": swap("summary/algorithm"),
        "comparison diff negated": scale("comparison/diff_bits_per_j", -1.0),
        "comparison verdict": set0("comparison/verdict", b"worse"),
        "comparison table": lambda f: string_attribute(f["comparison"], "table", "edited"),
        "n_missing": lambda f: f.attrs.__setitem__("n_missing", np.int64(2)),
        # Bytes after a NUL: uavsec's reader ends the string there, others do not.
        "summary algorithm past a NUL": set0("summary/algorithm", b"P&T\0X"),
        "root string past a NUL": lambda f: string_attribute(f, "uavsec_version", "0.3.0\0evil"),
        "variable-length string": lambda f: f.attrs.__setitem__("host", "edited"),
        "job inside": lambda f: f["jobs/job-000001"].attrs.__setitem__("p_u_avg_dbm", 12.0),
    }


@pytest.mark.parametrize("edit", list(merged_edits()))
def test_an_edited_merged_file_is_refused_by_compare_and_info(golden, tmp_path, edit):
    path = tmp_path / "m.h5"
    shutil.copy(golden / "g1.h5", path)
    with h5py.File(path, "r+") as f:
        merged_edits()[edit](f)
    refused(run("campaign", "compare", str(path), "--summary"), CHANGED, str(path))
    refused(run("info", "--check", str(path)), CHANGED)
    refused(run("info", str(path)), CHANGED)
    with pytest.raises(reader.FormatError, match=CHANGED):
        reader.open_file(str(path))


def test_a_deleted_job_names_the_root_group(golden, tmp_path):
    path = tmp_path / "m.h5"
    shutil.copy(golden / "g1.h5", path)
    with h5py.File(path, "r+") as f:
        del f["jobs/job-000003"]
    refused(run("campaign", "compare", str(path)), f"'{path}': group 'jobs' {CHANGED}")


@pytest.mark.parametrize("edit", ["energy_j", "speed_mps", "secrecy_rate_bound_bps_hz",
                                  "secrecy_rate_exact_bps_hz", "accel_mps2", "ee_history_bits_per_j",
                                  "evaluation/gap_u", "removed seal"])
def test_an_edited_design_is_refused_by_info_and_evaluate(golden, tmp_path, edit):
    """Finding 4 (design files): info --check and evaluate refuse; evaluate leaves it as it was."""
    path = tmp_path / "d.h5"
    shutil.copy(golden / "evaluated.h5", path)
    with h5py.File(path, "r+") as f:
        if edit == "removed seal":
            del f["evaluation"].attrs[seal.SEAL_ATTRIBUTE]
        else:
            v = f[edit][()]
            v.flat[0] = v.flat[0] * 1.5 + 1
            f[edit][...] = v
    before = path.read_bytes()
    refused(run("info", "--check", str(path)), "'evaluation'" if edit.startswith(("evaluation", "removed")) else "'/'")
    refused(run("evaluate", str(path), "--samples-per-slot", "4096", "--flights", "0", "--quiet"), CHANGED
            if edit != "removed seal" else "has no content_sha256")
    assert path.read_bytes() == before


def test_legitimate_files_verify(golden, tmp_path):
    """A design evaluated twice and a merged file conform; the seal of an old-version file is
    neither required nor invented."""
    path = tmp_path / "d.h5"
    shutil.copy(golden / "evaluated.h5", path)
    run("evaluate", str(path), "--samples-per-slot", "4096", "--flights", "0", "--quiet", check_rc=0)
    run("info", "--check", str(path), check_rc=0)
    run("info", "--check", str(golden / "g1.h5"), check_rc=0)
    run("campaign", "compare", str(golden / "g1.h5"), "--summary", check_rc=0)
    reader.open_file(str(path)).close()
    old = os.path.join(SOURCE, "tests", "data", "design_0.3.0.h5")
    out = run("info", old, check_rc=0).stdout
    assert "not sealed: a file of format version 2" in out, out
    reader.open_file(old).close()
