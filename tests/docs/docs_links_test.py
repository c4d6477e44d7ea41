#!/usr/bin/python3
"""Every relative link and image of README.md and docs/*.md leads to a file of the repository (and
its #fragment to a heading of that page), and every repository path they cite exists.

    docs_links_test.py SOURCE_DIR

A cited path is a word in code (`...` or a fenced block) whose first folder is a top-level folder
of the repository, e.g. `data/campaigns/paper.ini` or `docs/*.md` (a pattern must match a file).
A source-like path that does not start at the root (`model/fading.h`) is an error too: the reader
cannot find it. Placeholders (`DIR/...`, `PREFIX/...`, `<...>`, `{...}`) and the build's and runs'
outputs (`build/...`, `results/...`) are not repository paths.
"""
import glob
import os
import re
import sys

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
CODE_SPAN = re.compile(r"`([^`]+)`")
FENCE = re.compile(r"^\s*(```|~~~)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
# Outputs of the build, of runs and of the analysis: cited, but not in a checkout.
NOT_IN_REPOSITORY = ("build", "results", "runs", "figures")
SOURCE_SUFFIXES = (".h", ".cc", ".py", ".sh", ".ini", ".md", ".cmake", ".json", ".toml", ".cff", ".txt")


def split_fences(text):
    """(prose lines, code lines): the lines outside and inside fenced code blocks."""
    prose, code, fenced = [], [], False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
            continue
        (code if fenced else prose).append(line)
    return prose, code


def anchors(path):
    """GitHub's heading ids of a Markdown page."""
    seen, ids = {}, set()
    prose, _ = split_fences(open(path, encoding="utf-8").read())
    for line in prose:
        m = HEADING.match(line)
        if not m:
            continue
        title = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", m.group(2))
        slug = "".join(c for c in title.lower() if c.isalnum() or c in " -_").replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        ids.add(slug if n == 0 else f"{slug}-{n}")
    return ids


def check_link(source, page, target):
    """An error message, or None."""
    if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # https:, mailto: ...
        return None
    path, _, fragment = target.partition("#")
    resolved = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
    if os.path.commonpath([source, resolved]) != source:
        return f"link {target} leaves the repository"
    if not os.path.exists(resolved):
        return f"link {target}: no such file"
    if fragment and resolved.endswith(".md") and fragment not in anchors(resolved):
        return f"link {target}: {os.path.relpath(resolved, source)} has no heading #{fragment}"
    return None


def check_path(source, roots, word):
    """An error message for a cited path that does not exist, or None."""
    word = word.strip(".,;:()'\"")
    if "/" not in word or re.search(r"[<>{}$~]|\.\.\.", word) or "://" in word:
        return None
    first = word.split("/", 1)[0]
    if first in roots:
        if glob.glob(os.path.join(source, word)):
            return None
        return f"path {word}: no such file in the repository"
    if first.startswith(NOT_IN_REPOSITORY) or first.isupper() or first in ("", ".", ".."):
        return None
    if word.endswith(SOURCE_SUFFIXES):
        return f"path {word}: cite it from the repository root"
    return None


def check_page(source, roots, page):
    text = open(page, encoding="utf-8").read()
    prose, code = split_fences(text)
    errors = []
    for line in prose:
        for target in LINK.findall(line):
            errors.append(check_link(source, page, target))
        for span in CODE_SPAN.findall(line):
            errors.extend(check_path(source, roots, w) for w in span.split())
    for line in code:
        errors.extend(check_path(source, roots, w) for w in line.split())
    name = os.path.relpath(page, source)
    return [f"{name}: {e}" for e in errors if e]


def main(argv):
    source = os.path.realpath(argv[1])
    roots = {e for e in os.listdir(source)
             if os.path.isdir(os.path.join(source, e)) and not e.startswith((".git",) + NOT_IN_REPOSITORY)}
    pages = [os.path.join(source, "README.md")] + sorted(glob.glob(os.path.join(source, "docs", "*.md")))
    errors = [e for page in pages for e in check_page(source, roots, page)]
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        return 1
    print(f"docs_links: every link and cited path of {len(pages)} pages exists")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
