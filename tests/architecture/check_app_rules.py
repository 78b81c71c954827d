#!/usr/bin/env python3
"""Three rules of the application layer (issue 52).

Cancellation: each long analysis polls its options' token (`cancel`, through io/interrupt.hpp's
cancel_flag and throw_if_cancelled; nullptr stands for the process's interrupt flag), so that one
analysis can be stopped alone; none calls interrupt_flag() or throw_if_interrupted() itself.

No scratch folders: no analysis (src/app) and no report section (src/report) makes a temporary
folder (mkdtemp, temp_directory_path) to pass results through files; the report lays out typed
results in memory (app/maps.hpp's MapsComputation for the maps). io/staging.cpp's staging folder,
where an output is made before it is renamed into place, is the output's, not a scratch space.

The analyses take typed options: no option struct of app/analyses.hpp, nor the
tracker's (io/measurements.hpp), holds as text what has a type: a frame, a length unit, a point,
a registration, a pair of numbers. A text field whose comment shows a comma-separated form
("X,Y,Z", "A,B", "T1,T2", "wx,...") or whose name is one of those values fails, unless it is
listed below as still to type (the list may only shrink). A check of the analyses' code: none
of src/app/*.cpp calls split_list or parse_numbers on an option (`o.NAME`).

  check_app_rules.py REPO"""
import re
import sys
from pathlib import Path

TYPED_NAMES = {"frame", "unit", "points_unit", "registration", "work_offset", "through", "station", "range", "transverse",
               "instrument", "temperature_range", "point"}
# Text fields still to type (may only shrink).
STILL_TEXT = set()  # (struct, member): none since 2026-12-24


def option_fields(text):
    """(struct, member, type, comment) of every member of every struct."""
    for m in re.finditer(r"^struct (\w+) \{(.*?)^\};", text, re.S | re.M):
        comment = ""
        for line in m.group(2).splitlines():
            s = line.strip()
            if s.startswith("///"):
                comment += s
                continue
            f = re.match(r"([\w:<>, ]+?)\s+(\w+)(?:\s*=[^;]*)?;\s*(?:///<(.*))?$", s)
            if f:
                yield m.group(1), f.group(2), f.group(1), comment + (f.group(3) or "")
            comment = ""


def main(repo):
    repo = Path(repo)
    failures, seen = [], 0
    for header in ("src/app/analyses.hpp", "src/io/measurements.hpp", "src/app/measurement_input.hpp"):
        for struct, member, type_, comment in option_fields((repo / header).read_text()):
            if not struct.endswith(("Options", "Files")):
                continue
            seen += 1
            if type_ != "std::string" or (struct, member) in STILL_TEXT:
                continue
            listed = re.search(r'"[^"\s]*\w,\w[^"]*"', comment)
            if member in TYPED_NAMES or listed:
                failures.append(f"{header}: {struct}::{member} is text ({listed.group(0) if listed else member}): give it its type")
    for cpp in sorted((repo / "src/app").glob("*.cpp")):
        for n, line in enumerate(cpp.read_text().splitlines(), 1):
            if re.search(r"\b(split_list|parse_numbers<\d>)\(\s*(split_list\()?o\.\w+", line):
                failures.append(f"{cpp.relative_to(repo)}:{n}: an analysis parses its option's text: {line.strip()}")
    for folder in ("src/app", "src/report"):
        for cpp in sorted((repo / folder).glob("*.[ch]pp")):
            for n, line in enumerate(cpp.read_text().splitlines(), 1):
                if re.search(r"\b(mkdtemp|mkstemp|temp_directory_path|tmpnam|tmpfile)\b", line):
                    failures.append(f"{cpp.relative_to(repo)}:{n}: a scratch file or folder: {line.strip()}")
    # The analyses poll their own cancellation token (options' `cancel`: cancel_flag,
    # throw_if_cancelled), never the process's flag directly.
    for cpp in sorted((repo / "src/app").glob("*.cpp")):
        for n, line in enumerate(cpp.read_text().splitlines(), 1):
            if re.search(r"\b(interrupt_flag|throw_if_interrupted)\(\)", line):
                failures.append(f"{cpp.relative_to(repo)}:{n}: the process's interrupt flag polled directly: {line.strip()}")
    for f in failures:
        print(f)
    print(f"typed options: {seen} fields of the option structs, {len(STILL_TEXT)} lists still text, {len(failures)} breaches")
    return 1 if failures or seen < 100 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
