#!/usr/bin/env python3
"""No function in src/ or include/ over 120 lines (issue 52), unless a comment right above it
says why it is one piece (a line with "One piece:"), or it is one of the functions still to be
split, listed below with their lengths today: each may shrink, none may grow, and a new long
function fails.

    check_function_length.py REPOSITORY   exit 0 when the rule holds, else 1 with one line per breach

A function is a definition that starts at the file's top level or a class's (indented 0 or 2
spaces), its parameter list closed (over up to 12 lines) on a line ending in "{", and ends at the
first line that closes at the same indentation; its length counts both.
"""
import re
import sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2])
LIMIT = 120
# Still to split: (file, the function's name as it appears in its first line) -> its length.
# Empty since 2026-12-24 (issue 52 split the last fifteen); a function over the limit fails.
PENDING = {}
HEAD = re.compile(r"^( {0,2})(?![ /#}*])\S")
NAME = re.compile(r"([A-Za-z_][A-Za-z0-9_:]*)\s*\(")
KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "static_assert"}


def functions(path):
    lines = path.read_text().split("\n")
    k = 0
    while k < len(lines):
        m = HEAD.match(lines[k])
        if m and "(" in lines[k]:
            # The signature: from this line until its parentheses close (over several lines).
            depth, last = 0, k
            for last in range(k, min(k + 12, len(lines))):
                depth += lines[last].count("(") - lines[last].count(")")
                if depth <= 0:
                    break
            if depth == 0 and lines[last].rstrip().endswith("{") and not lines[last].rstrip().endswith(";"):
                names = [n for n in NAME.findall(lines[k]) if n.split("::")[-1] not in KEYWORDS]
                indent = m.group(1)
                end = last + 1
                while end < len(lines) and not re.match("^" + indent + r"\}", lines[end]):
                    end += 1
                if names and end < len(lines):
                    comment = "\n".join(lines[max(0, k - 4):k])
                    yield names[0], k + 1, end - k + 1, "One piece:" in comment
                    k = end
        k += 1


breaches, found, seen_pending = [], 0, set()
for f in sorted(p for d in ("src", "include") for p in (root / d).rglob("*") if p.suffix in (".cpp", ".hpp", ".txx")):
    rel = str(f.relative_to(root))
    for name, line, length, justified in functions(f):
        found += 1
        if length <= LIMIT or justified:
            continue
        key = next((k for k in PENDING if k[0] == rel and (name == k[1] or name.endswith("::" + k[1]) or k[1] == name)), None)
        if key is None:
            breaches.append(f"{rel}:{line}: {name} is {length} lines (at most {LIMIT}, or a comment above it saying why it is one piece: 'One piece: ...')")
        else:
            seen_pending.add(key)
            if length > PENDING[key]:
                breaches.append(f"{rel}:{line}: {name} grew to {length} lines (listed at {PENDING[key]} until it is split)")
# The scan itself: it must see the project's functions, and every function still listed.
if found < 400:
    breaches.append(f"only {found} function definitions found: the scan no longer sees the code")
for key in PENDING:
    if key not in seen_pending:
        breaches.append(f"{key[0]}: {key[1]} is no longer over {LIMIT} lines (or was renamed): take it off the list")
for b in breaches:
    print(b)
print(f"function length: {found} functions, {len(PENDING)} still to split, {len(breaches)} breaches")
sys.exit(1 if breaches else 0)
