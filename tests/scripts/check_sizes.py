#!/usr/bin/env python3
"""The house's size limits, measured so that later work keeps them:
  - no header under include/ longer than 500 lines,
  - include/dynroute/navigate/navigator.hpp under 300 lines (the loop, not its parts),
  - no C++ or Python function in include/, examples/ or python/ longer than 60 lines, as universal-ctags
    measures it
    (from the line of its name to the line of its closing brace).
Usage: check_sizes.py SOURCE_ROOT [CTAGS] [MIN_FUNCTIONS]. Prints every breach and exits 1 if there
is one, or if ctags measured fewer than MIN_FUNCTIONS (default 100) functions."""
import pathlib
import subprocess
import sys

HEADER_LIMIT = 500
NAVIGATOR_LIMIT = 299
FUNCTION_LIMIT = 60
FUNCTION_KINDS = {"function", "member", "method"}


def header_breaches(root):
    out = []
    for header in sorted((root / "include").rglob("*.hpp")):
        lines = len(header.read_text(encoding="utf-8").splitlines())
        limit = NAVIGATOR_LIMIT if header.name == "navigator.hpp" and header.parent.name == "navigate" \
            else HEADER_LIMIT
        if lines > limit:
            out.append(f"{header.relative_to(root)}: {lines} lines (the limit is {limit})")
    return out


def functions(root, ctags):
    fmt = "%{end}\t%{line}\t%{kind}\t%{name}\t%{input}"
    # C++ and Python only; examples/llm's npm packages are not ours.
    cmd = [ctags, "--fields=+ne", "-R", "-x", f"--_xformat={fmt}", "--languages=C++,Python",
           "--exclude=node_modules", "include", "examples", "python"]
    listing = subprocess.run(cmd, cwd=root, check=True, capture_output=True, text=True).stdout
    for row in listing.splitlines():
        end, line, kind, name, path = row.split("\t")
        if kind in FUNCTION_KINDS and end.isdigit() and line.isdigit():
            yield path, int(line), name, int(end) - int(line) + 1


def function_breaches(root, ctags):
    return [f"{path}:{line}: {name} has {length} lines (the limit is {FUNCTION_LIMIT})"
            for path, line, name, length in sorted(functions(root, ctags)) if length > FUNCTION_LIMIT]


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    ctags = sys.argv[2] if len(sys.argv) > 2 else "ctags"
    least = int(sys.argv[3]) if len(sys.argv) > 3 else 100
    measured = list(functions(root, ctags))
    if len(measured) < least:  # a ctags that is not universal-ctags lists nothing with end lines
        print(f"check_sizes: ctags measured only {len(measured)} functions; is it universal-ctags?")
        return 1
    breaches = header_breaches(root) + function_breaches(root, ctags)
    for breach in breaches:
        print(breach)
    print(f"check_sizes: {len(measured)} functions measured, {len(breaches)} over the limits")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
