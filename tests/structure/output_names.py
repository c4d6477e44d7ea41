#!/usr/bin/env python3
"""Checks that every declared output name is a string literal in exactly one C++ source file.

Usage: output_names.py UAVSEC ROOT

Takes every object the file formats declare (`UAVSEC info --formats --json`), the last segment of
each path (placeholders such as `{scenario key}` skipped), and counts the .cc/.h files of ROOT/src,
ROOT/apps and ROOT/include that hold it as a complete string literal ("name"). A name in more than
one file is typed twice: its declaration is not the one place that names it. Exit 1 then, listing
each such name with its files; exit 1 too when a declared name is in no file at all (the check would
then test nothing).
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
            if "{" not in leaf and leaf != "job-NNNNNN":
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
    names = declared_names(uavsec)
    files = literals_by_file(root)
    bad = 0
    for name in sorted(names):
        holders = [str(p) for p, literals in files.items() if name in literals]
        if len(holders) != 1:
            bad += 1
            print(f"{name}: a literal in {len(holders)} files: {', '.join(holders) or '-'}")
    print(f"{len(names)} declared names, {bad} not in exactly one file")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
