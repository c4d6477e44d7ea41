#!/usr/bin/env python3
"""Checks that every declared output name is a string literal in exactly one C++ source file.

Usage: output_names.py UAVSEC ROOT [PENDING]

Takes every object the file formats declare (`UAVSEC info --formats --json`), the last segment of
each path (placeholders such as `{scenario key}` skipped), and counts the .cc/.h files of ROOT/src,
ROOT/apps and ROOT/include that hold it as a complete string literal ("name", or a declared path ending in it, "group/name"). A name in more than
one file is typed twice: its declaration is not the one place that names it. Exit 1 then, listing
each such name with its files; exit 1 too when a declared name is in no file at all (the check would
then test nothing).

PENDING (optional) lists names, one a line, still typed in more than one file (the readers and
checks not yet generated from the declarations): those are reported but tolerated, and a name
listed there that is now in exactly one file fails too, so that the list only shrinks.
"""
import json
import pathlib
import re
import subprocess
import sys

LITERAL = re.compile(r'"((?:[^"\\\n]|\\.)*)"')


def declared_names(uavsec):
    text = subprocess.run([uavsec, "info", "--formats", "--json"], check=True,
                          capture_output=True, text=True).stdout
    names = set()
    for rows in json.loads(text)["files"].values():
        for row in rows:
            leaf = row["path"].split("/")[-1]
            # Placeholders, and the attributes libhdf5's dimension scales write (CLASS, NAME, ...).
            if "{" not in leaf and leaf != "job-NNNNNN" and not leaf.isupper():
                names.add(leaf)
    return names


def literals_by_file(root):
    out = {}
    for folder in ("src", "apps", "include"):
        for path in sorted((root / folder).rglob("*")):
            if path.suffix in (".cc", ".h"):
                out[path.relative_to(root)] = set(LITERAL.findall(path.read_text()))
    return out


def main():
    uavsec, root = sys.argv[1], pathlib.Path(sys.argv[2])
    pending = set()
    if len(sys.argv) > 3:
        pending = {line.strip() for line in open(sys.argv[3]) if line.strip()}
    names = declared_names(uavsec)
    files = literals_by_file(root)
    bad = tolerated = 0
    for name in sorted(names):
        holders = [str(p) for p, literals in files.items()
                   if any(x == name or x.endswith("/" + name) for x in literals)]
        if len(holders) == 1:
            if name in pending:
                bad += 1
                print(f"{name}: now in one file ({holders[0]}): remove it from the pending list")
            continue
        line = f"{name}: a literal in {len(holders)} files: {', '.join(holders) or '-'}"
        if name in pending and holders:
            tolerated += 1
            print("pending: " + line)
        else:
            bad += 1
            print(line)
    print(f"{len(names)} declared names: {len(names) - bad - tolerated} in exactly one file, "
          f"{tolerated} pending, {bad} failing")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
