#!/usr/bin/env python3
"""Lists the workspace's functions longer than a limit (default 120 lines),
outside tests: `python3 scripts/long-functions.py [LIMIT]`; exit 1 if any.

A function is counted from its `fn` line to the brace that closes it
(strings, characters and `//` comments are skipped when counting braces).
Tests are left out: `tests/` and `benches/` directories, `tests.rs` files,
modules declared `#[cfg(test)] mod x;` in their parent, and everything after
a file's first `#[cfg(test)]`.
"""
import os
import re
import sys

LIMIT = int(sys.argv[1]) if len(sys.argv) > 1 else 120
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
FN = re.compile(r"\s*(pub(\([\w:]+\))? )?(async )?(const )?(unsafe )?fn (\w+)")


def test_modules(path, text):
    """Files of modules this file declares under `#[cfg(test)]`."""
    out = set()
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(pub )?mod (\w+);", text):
        d = os.path.dirname(path)
        out |= {os.path.join(d, m.group(2) + ".rs"), os.path.join(d, m.group(2), "mod.rs")}
    return out


def code_of(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//")[0]


def long_functions(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    found, i = [], 0
    while i < len(lines):
        if re.match(r"\s*#\[cfg\(test\)\]\s*$", lines[i]) and i + 1 < len(lines) and "mod " in lines[i + 1]:
            if not lines[i + 1].rstrip().endswith(";"):
                break
        m = FN.match(lines[i])
        if m:
            depth, started, j = 0, False, i
            while j < len(lines):
                code = code_of(lines[j])
                for c in code:
                    if c == "{":
                        depth, started = depth + 1, True
                    elif c == "}":
                        depth -= 1
                if (started and depth == 0) or (not started and code.rstrip().endswith(";")):
                    break
                j += 1
            if j - i + 1 > LIMIT:
                found.append((j - i + 1, m.group(6), i + 1))
        i += 1
    return found


def main():
    files, skip = [], set()
    for root, dirs, names in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in ("target", ".git", "tests", "benches", "runs")]
        for n in names:
            if n.endswith(".rs") and n != "tests.rs":
                p = os.path.normpath(os.path.join(root, n))
                files.append(p)
                skip |= {os.path.normpath(t) for t in test_modules(p, open(p, encoding="utf-8").read())}
    report = []
    for p in sorted(set(files) - skip):
        for n, name, line in long_functions(p):
            report.append((n, f"{os.path.relpath(p, ROOT)}:{line}", name))
    for n, where, name in sorted(report, reverse=True):
        print(f"{n:5} {where} {name}")
    print(f"{len(report)} functions over {LIMIT} lines outside tests", file=sys.stderr)
    return 1 if report else 0


if __name__ == "__main__":
    sys.exit(main())
