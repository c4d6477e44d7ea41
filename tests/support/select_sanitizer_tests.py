#!/usr/bin/env python3
"""Picks the tests the sanitizer run may skip, from per-test gcov counts (scripts/select-sanitizer-tests).

usage: select_sanitizer_tests.py BUILD COUNTS COSTS SOURCE > tests/sanitizer_skip.txt

COUNTS/tests.tsv lists "number<TAB>name"; COUNTS/<number>/ holds the .gcda files that test wrote
(GCOV_PREFIX). COSTS is the sanitizer build's CTestCostData.txt ("name runs mean_seconds").
A covered line is a line of SOURCE/src, SOURCE/apps or SOURCE/include with a non-zero count in
the library's or the CLI's objects (the test programs' own objects are not read: reading them
would take most of the time, for the few header lines they inline).
Every test at most SKIP_ABOVE_S under the sanitizers is kept; the others are added greedily, the
most newly covered lines per second first, until the kept tests cover the suite's every line.
"""
import gzip
import json
import multiprocessing
import os
import re
import subprocess
import sys
import tempfile

SKIP_ABOVE_S = 3.0  # cheaper tests always run under the sanitizers
# Tests of threads and shards always run under the sanitizers too: line coverage does not see
# the interleavings they exercise. So do fixture setups, which the tests that need them run.
ALWAYS = re.compile(r"Thread|Parallel|Shard|Concurren|_setup$")
ROOTS = ("src", "apps", "include")
# ctest -N and the cost data show a parameterized test's GetParam() after its name; the name
# (what ctest -R and -E match) is what comes before.
PARAM = re.compile(r"  # GetParam\(\) = .*$")


def covered_lines(build, test_dir, source):
    """{(path relative to SOURCE, line)} of the lines this test's processes ran."""
    gcdas = []
    for root, _, files in os.walk(test_dir):
        # The test programs' own objects hold no line of src/, apps/ or include/ worth counting.
        if os.sep + "tests" + os.sep + "CMakeFiles" + os.sep in root + os.sep:
            continue
        gcdas += [os.path.join(root, f) for f in files if f.endswith(".gcda")]
    lines = set()
    if not gcdas:
        return lines
    with tempfile.TemporaryDirectory() as work:
        for gcda in gcdas:  # gcov reads the notes file beside the counts
            notes = gcda[len(test_dir):-len(".gcda")] + ".gcno"
            link = gcda[:-len(".gcda")] + ".gcno"
            if os.path.exists(notes) and not os.path.exists(link):
                os.symlink(notes, link)
        subprocess.run(["gcov", "--json-format", "--preserve-paths", *gcdas], cwd=work, check=True,
                       capture_output=True)
        for name in os.listdir(work):
            with gzip.open(os.path.join(work, name), "rt") as f:
                report = json.load(f)
            cwd = report.get("current_working_directory", build)
            for entry in report["files"]:
                path = os.path.relpath(os.path.normpath(os.path.join(cwd, entry["file"])), source)
                if path.split(os.sep)[0] not in ROOTS:
                    continue
                lines.update((path, ln["line_number"]) for ln in entry["lines"] if ln["count"] > 0)
    return lines


def main():
    build, counts, costs_file, source = (os.path.abspath(a) for a in sys.argv[1:5])
    tests = {}
    with open(os.path.join(counts, "tests.tsv")) as f:
        for line in f:
            number, name = line.rstrip("\n").split("\t", 1)
            tests[PARAM.sub("", name)] = number
    # Each test's mean time over its sanitizer runs; a test the sanitizer run skipped has none
    # (CTest records 0 runs), so its time is the one the current skip list recorded. A test with
    # neither is one scripts/test runs in the Release build only.
    costs = {}
    with open(costs_file) as f:
        for line in f:
            if line.startswith("---"):
                break
            name, runs, seconds = line.rsplit(" ", 2)
            if int(runs) > 0:
                costs[PARAM.sub("", name)] = float(seconds)
    with open(os.path.join(source, "tests", "sanitizer_skip.txt")) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                name, seconds = line.rstrip("\n").split("\t")
                costs.setdefault(name, float(seconds))
    names = [n for n in tests if n in costs]  # the tests the sanitizer run runs
    # The lines of each test, read once (COUNTS/lines.json keeps them for a re-selection).
    cache = os.path.join(counts, "lines.json")
    if os.path.exists(cache):
        with open(cache) as f:
            lines = {n: {tuple(x) for x in v} for n, v in json.load(f).items()}
    else:
        with multiprocessing.Pool(os.cpu_count()) as pool:
            found = pool.starmap(covered_lines, [(build, os.path.join(counts, tests[n]), source) for n in tests])
        lines = dict(zip(tests, found))
        with open(cache, "w") as f:
            json.dump({n: sorted(v) for n, v in lines.items()}, f)
    everything = set().union(*(lines[n] for n in names))
    # Lines only the tests scripts/test never runs under the sanitizers reach (its fixed list).
    release_only = set().union(*(lines[n] for n in tests if n not in costs)) - everything
    kept = [n for n in names if costs[n] <= SKIP_ABOVE_S or ALWAYS.search(n)]
    seen = set().union(*(lines[n] for n in kept))
    candidates = [n for n in names if n not in kept]
    while seen != everything:
        best = max(candidates, key=lambda n: len(lines[n] - seen) / costs[n])
        kept.append(best)
        candidates.remove(best)
        seen |= lines[best]
    skipped = sorted(candidates, key=lambda n: -costs[n])
    kept_s = sum(costs[n] for n in kept)
    skipped_s = sum(costs[n] for n in skipped)
    with open(os.path.join(counts, "commit")) as f:  # what the counts were measured on
        commit = f.read().strip()
    print("# The tests the sanitizer run of scripts/test skips, written by scripts/select-sanitizer-tests")
    print(f"# from the coverage of commit {commit}:")
    print(f"# each takes over {SKIP_ABOVE_S:g} s under the sanitizers, tests no threads or shards, and every")
    print("# line of src/, apps/ and include/ it runs is run by a test the sanitizer run keeps (gcov line")
    print("# coverage). The Release run runs them all. Name, then its mean time under the sanitizers.")
    print(f"# {len(kept)} tests kept ({kept_s:.0f} s) cover all {len(everything)} lines the suite covers;")
    print(f"# {len(skipped)} skipped ({skipped_s:.0f} s). Lines that only the tests scripts/test never runs")
    print(f"# under the sanitizers reach: {len(release_only)}.")
    for n in skipped:
        print(f"{n}\t{costs[n]:.1f}")


if __name__ == "__main__":
    main()
