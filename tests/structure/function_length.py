#!/usr/bin/env python3
"""Lists the functions of src/ and apps/ longer than a limit (100 lines by default).

A function's length is its lines from its signature to its closing brace, as clang-format lays
them out. The scanner strips comments and literals, then follows braces: a brace opened at
namespace or class scope after a parenthesis closes is a function body (lambdas and blocks inside
it belong to it). Exit 1 if any function is longer than the limit.
"""
import pathlib
import re
import sys

CONTROL = re.compile(r"\b(namespace|class|struct|union|enum)\b[^()]*$")


def strip(text):
    """Replaces comments and string/char literals by spaces, keeping the line breaks."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i)
            j = end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """Yields (name, first_line, length) for every function defined at namespace or class scope."""
    text = strip(path.read_text())
    # Each open brace: is it a function body, and where its declaration started.
    stack = []
    statement_start = 0  # offset where the current declaration began
    line_of = lambda offset: text.count("\n", 0, offset) + 1
    for i, c in enumerate(text):
        if c == "{":
            head = text[statement_start:i]
            in_function = any(kind == "function" for kind, _ in stack)
            is_function = (not in_function and ")" in head and not CONTROL.search(head.split(")")[0])
                           and not re.search(r"=\s*$", head))
            kind = "function" if is_function else ("inner" if in_function else "scope")
            stack.append((kind, statement_start))
            statement_start = i + 1
        elif c == "}":
            kind, start = stack.pop() if stack else ("scope", 0)
            if kind == "function":
                head = text[start:].lstrip()
                first = line_of(start + (len(text[start:]) - len(head)))
                name = re.search(r"([\w:~<>]+)\s*\(", head)
                yield (name.group(1) if name else "?", first, line_of(i) - first + 1)
            statement_start = i + 1
        elif c == ";" and not any(kind == "function" for kind, _ in stack):
            statement_start = i + 1
        elif c in ":" and text[max(0, i - 8):i + 1].rstrip().endswith(("public:", "private:", "protected:")):
            statement_start = i + 1


def main():
    root = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).parents[2]
    limit = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    long_ones = []
    for folder in ("src", "apps"):
        for path in sorted((root / folder).rglob("*")):
            if path.suffix in (".cc", ".h"):
                for name, line, length in functions(path):
                    if length > limit:
                        long_ones.append((length, f"{path.relative_to(root)}:{line}", name))
    for length, where, name in sorted(long_ones, reverse=True):
        print(f"{where}: {name} is {length} lines (limit {limit})")
    return 1 if long_ones else 0


if __name__ == "__main__":
    sys.exit(main())
