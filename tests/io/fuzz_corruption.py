#!/usr/bin/env python3
"""Corrupts uavsec files at random and requires every command to notice or to be unaffected.

usage: fuzz_corruption.py UAVSEC FLIPS [SEED] [SHARD/SHARDS]

Builds a design, an evaluated design, a campaign job file and a merged campaign file, then
FLIPS times flips one random bit of one of them (round robin), and FLIPS/10 times truncates one
at a random offset. On every corrupted file it runs two commands under a 20 s timeout:
info and evaluate (designs), info and merge (job files: the job put in a copy of its campaign
directory), info and compare (merged files). Each run must end with exit 3 (refused), or with
exit 0 and a result whose contents (h5dump of every dataset and attribute, to 17 digits) equal
the result of the same command on the intact file. Any signal, timeout, other exit code or
exit 0 with altered contents fails the test. Prints the counts of every outcome.

SHARD/SHARDS (e.g. 2/4) runs only the trials whose index is SHARD modulo SHARDS, out of the same
list the seed gives: the shards together run exactly the trials of one unsharded run, in separate
processes that CTest runs in parallel.
"""
import collections
import concurrent.futures
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

TIMEOUT_S = 20
# Attributes that differ between two runs of the same command on the same input.
VOLATILE = re.compile(r'^\s*ATTRIBUTE "(wall_time_s|created_utc|content_sha256)" \{')


def run(args, timeout=TIMEOUT_S):
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return None, "", "timeout"


def dump(path):
    """h5dump of everything, without the file name and the volatile attributes (None: failed)."""
    code, out, _ = run(["h5dump", "-m", "%.17g", path])
    if code != 0:
        return None
    lines, skip = [], 0
    for line in out.splitlines()[1:]:
        if skip:
            skip += line.count("{") - line.count("}")
            continue
        if VOLATILE.match(line):
            skip = 1
            continue
        lines.append(line)
    return "\n".join(lines)


def without_first_line(text):
    return text.split("\n", 1)[1] if "\n" in text else ""


class Fuzz:
    def __init__(self, uavsec, work):
        self.uavsec, self.work = uavsec, work
        self.eval_args = ["--samples-per-slot", "2000", "--flights", "50", "--seed", "5", "--quiet"]

    def cli(self, *args):
        code, out, err = run([self.uavsec, *args], timeout=300)
        if code != 0:
            sys.exit(f"setup: uavsec {' '.join(args)} failed ({code}): {err}")
        return out

    def setup(self):
        w = self.work
        self.cli("plan", "--t_s", "40", "--dt_s", "2", "--algorithm", "P/BET", "--quiet",
                 "--out", f"{w}/design.h5")
        shutil.copy(f"{w}/design.h5", f"{w}/evaluated.h5")
        self.cli("evaluate", f"{w}/evaluated.h5", "--samples-per-slot", "1000", "--flights", "20",
                 "--quiet")
        with open(f"{w}/tiny.ini", "w") as f:
            f.write("[campaign]\nname = fuzz\nalgorithms = P&T P/BET\nseed = 3\n"
                    "samples_per_slot = 1000\nflights = 20\n"
                    "[scenario]\nq0_y_m = -200\nqf_y_m = 200\n[sweep]\nt_s = 12\n")
        self.cli("campaign", "run", f"{w}/tiny.ini", "--out", f"{w}/campaign", "--quiet")
        self.cli("campaign", "merge", f"{w}/campaign", "--out", f"{w}/merged.h5", "--quiet")
        self.bases = {
            "design": f"{w}/design.h5",
            "evaluated": f"{w}/evaluated.h5",
            "job": f"{w}/campaign/jobs/job-000000.h5",
            "merged": f"{w}/merged.h5",
        }
        self.commands = {"design": ("info", "evaluate"), "evaluated": ("info", "evaluate"),
                         "job": ("info", "merge"), "merged": ("info", "compare")}
        self.originals = {k: open(p, "rb").read() for k, p in self.bases.items()}
        # What each command gives on the intact file.
        self.reference = {}
        for kind, path in self.bases.items():
            for command in self.commands[kind]:
                scratch = f"{w}/reference-{kind}-{command}"
                os.makedirs(scratch)
                self.reference[kind, command] = self.outcome(kind, command, self.originals[kind],
                                                             scratch)[1]

    def outcome(self, kind, command, data, scratch):
        """Runs `command` on `data` (a file of `kind`); returns (exit code or None, result)."""
        target = f"{scratch}/file.h5"
        if kind == "job" and command == "merge":
            shutil.copytree(f"{self.work}/campaign", f"{scratch}/campaign")
            target = f"{scratch}/campaign/jobs/job-000000.h5"
        with open(target, "wb") as f:
            f.write(data)
        if command == "info":
            code, out, _ = run([self.uavsec, "info", target])
            return code, (without_first_line(out), dump(target)) if code == 0 else None
        if command == "evaluate":
            code, _, _ = run([self.uavsec, "evaluate", target, *self.eval_args])
            return code, dump(target) if code == 0 else None
        if command == "merge":
            code, _, _ = run([self.uavsec, "campaign", "merge", f"{scratch}/campaign", "--out",
                              f"{scratch}/merged.h5", "--quiet"])
            return code, dump(f"{scratch}/merged.h5") if code == 0 else None
        code, out, _ = run([self.uavsec, "campaign", "compare", target])
        return code, out

    def trial(self, index, kind, mutation, position):
        data = bytearray(self.originals[kind])
        if mutation == "flip":
            data[position // 8] ^= 1 << (position % 8)
        else:
            del data[position:]
        results = []
        for command in self.commands[kind]:
            scratch = f"{self.work}/trial-{index}-{command}"
            os.makedirs(scratch)
            code, result = self.outcome(kind, command, bytes(data), scratch)
            shutil.rmtree(scratch)
            if code is None:
                label = "TIMEOUT"
            elif code < 0:
                label = f"SIGNAL {-code}"
            elif code == 3:
                label = "refused (exit 3)"
            elif code == 0:
                same = result == self.reference[kind, command] and result is not None
                label = "exit 0, unchanged" if same else "EXIT 0 WITH ALTERED DATA"
            else:
                label = f"EXIT {code}"
            results.append((kind, mutation, command, label, position))
        return results


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    uavsec, flips = sys.argv[1], int(sys.argv[2])
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 20261212)
    shard, shards = map(int, (sys.argv[4] if len(sys.argv) > 4 else "0/1").split("/"))
    if not 0 <= shard < shards:
        sys.exit(f"shard {shard}/{shards}: the shard must be in [0, {shards})")
    with tempfile.TemporaryDirectory(prefix="uavsec_fuzz_") as work:
        fuzz = Fuzz(uavsec, work)
        fuzz.setup()
        kinds = list(fuzz.bases)
        trials = []
        for i in range(flips):
            kind = kinds[i % len(kinds)]
            trials.append((kind, "flip", rng.randrange(8 * len(fuzz.originals[kind]))))
        for i in range(max(1, flips // 10)):
            kind = kinds[i % len(kinds)]
            trials.append((kind, "truncate", rng.randrange(len(fuzz.originals[kind]))))
        counts = collections.Counter()
        bad = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            futures = [pool.submit(fuzz.trial, i, *t) for i, t in enumerate(trials)
                       if i % shards == shard]
            for future in futures:
                for kind, mutation, command, label, position in future.result():
                    counts[kind, mutation, command, label] += 1
                    if label[0].isupper():
                        bad.append(f"{label}: {command} on {kind} after {mutation} at "
                                   f"{'bit' if mutation == 'flip' else 'byte'} {position}")
        print(f"{flips} bit flips and {max(1, flips // 10)} truncations, shard {shard}/{shards}: "
              f"{sum(counts.values())} runs:")
        for (kind, mutation, command, label), n in sorted(counts.items()):
            print(f"  {kind:9s} {mutation:8s} {command:8s} {label:26s} {n:5d}")
        totals = collections.Counter()
        for (_, _, _, label), n in counts.items():
            totals[label] += n
        print("totals: " + ", ".join(f"{label}: {n}" for label, n in sorted(totals.items())))
        for line in bad[:50]:
            print("FAIL " + line)
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
