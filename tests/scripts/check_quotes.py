#!/usr/bin/env python3
"""Figures the README quotes must equal the generated files they come from.

A quoted block in README.md (or any page given) starts with a line
    <!-- quoted from PATH -->
and ends with
    <!-- end of quote -->
Every table row inside the block (a line starting with '|', header and separator rows included)
must appear verbatim as a line of PATH (relative to the source root), and PATH must say which
commit wrote it ("commit <7+ hex digits>"). Prints every mismatch and exits 1 if there is one.
Usage: check_quotes.py SOURCE_ROOT [PAGE ...] (default: README.md)."""
import pathlib
import re
import sys

START = re.compile(r"<!-- quoted from (\S+) -->")
END = "<!-- end of quote -->"
STAMP = re.compile(r"commit [0-9a-f]{7,40}")


def blocks(page_lines):
    """(line number, source path, [(line number, row)]) for each quoted block."""
    current = None
    for number, line in enumerate(page_lines, 1):
        started = START.search(line)
        if started:
            current = (number, started.group(1), [])
        elif line.strip() == END and current:
            yield current
            current = None
        elif current and line.startswith("|"):
            current[2].append((number, line.rstrip()))
    if current:
        yield current[0], current[1], None  # never closed


def check_page(root, page):
    problems, rows_checked = [], 0
    lines = (root / page).read_text(encoding="utf-8").splitlines()
    for start, source, rows in blocks(lines):
        if rows is None:
            problems.append(f"{page}:{start}: the quote of {source} has no '{END}'")
            continue
        path = root / source
        if not path.is_file():
            problems.append(f"{page}:{start}: {source} does not exist")
            continue
        text = path.read_text(encoding="utf-8")
        if not STAMP.search(text):
            problems.append(f"{page}:{start}: {source} does not say which commit wrote it")
        known = {line.rstrip() for line in text.splitlines()}
        if not rows:
            problems.append(f"{page}:{start}: the quote of {source} holds no table row")
        for number, row in rows:
            rows_checked += 1
            if row not in known:
                problems.append(f"{page}:{number}: not in {source}: {row}")
    return problems, rows_checked


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    pages = sys.argv[2:] or ["README.md"]
    problems, checked = [], 0
    for page in pages:
        found, rows = check_page(root, page)
        problems += found
        checked += rows
    for problem in problems:
        print(problem)
    print(f"check_quotes: {checked} quoted rows checked, {len(problems)} problems")
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
