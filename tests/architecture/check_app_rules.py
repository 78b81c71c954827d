#!/usr/bin/env python3
"""Four rules of the application layer (issue 52).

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

Typed results: each analysis `Result NAME(...)` of app/analyses.hpp (the command line's and
Python's entry) has its header app/NAME.hpp with a typed summary, `compute(...)` returning it
and `to_json`, `to_text` of it apart, and its .cpp's NAME() is only compute, rendering and the
exit code (at most 25 lines: no computing, no document built there), unless listed below as
still to type (the list may only shrink).

  check_app_rules.py REPO"""
import re
import sys
from pathlib import Path

TYPED_NAMES = {"frame", "unit", "points_unit", "registration", "work_offset", "through", "station", "range", "transverse",
               "instrument", "temperature_range", "point"}
# Text fields still to type (may only shrink).
STILL_TEXT = set()  # (struct, member): none since 2026-12-24
# Analyses whose result is still the command line's Result alone (may only shrink). ik and fk
# are batch commands whose result is their table of points (a Python array call returns them typed);
# design is a resumable search (a checkpoint, MPI ranks) whose result is a folder and whose
# document is front.json's, its phases apart already (search_designs, front_of_records,
# front_document, design_text): a summary would own the evaluator's records.
UNTYPED_RESULTS = {"ik", "fk", "design"}


def typed_results(repo):
    """The breaches of the typed-results rule, and how many analyses keep it."""
    failures, typed = [], 0
    text = (repo / "src/app/analyses.hpp").read_text()
    analyses = re.findall(r"^Result (\w+)\([^;{]*\);", text, re.M)  # the declarations (not a helper defined there)
    # The analyses whose options have no --json (simulate: its CSV is its rendering) need no to_json.
    without_json = set()
    for name, options in re.findall(r"^Result (\w+)\([^)]*?const (\w+)& o", text, re.M):
        struct = re.search(rf"^struct {options} \{{(.*?)^\}};", text, re.S | re.M)
        if struct and not re.search(r"\bbool json\b", struct.group(1)):
            without_json.add(name)
    for name in analyses:
        if name in UNTYPED_RESULTS:
            continue
        header, cpp = repo / f"src/app/{name}.hpp", repo / f"src/app/{name}.cpp"
        if not header.exists():
            failures.append(f"src/app/{name}.hpp: missing: {name}'s typed summary, compute, to_json and to_text")
            continue
        h = header.read_text()
        summary = re.search(r"^(\w+Summary) compute\(const [^)]*\);", h, re.M)
        if not summary:
            failures.append(f"src/app/{name}.hpp: no `XxxSummary compute(...)`")
            continue
        for fn in ("to_text",) if name in without_json else ("to_json", "to_text"):
            if not re.search(rf"\b{fn}\(const {summary.group(1)}& \w+\);", h):
                failures.append(f"src/app/{name}.hpp: no {fn}(const {summary.group(1)}&)")
        body = re.search(rf"^Result {name}\([^{{]*\{{\n(.*?)^\}}", cpp.read_text(), re.S | re.M)
        if not body:
            failures.append(f"src/app/{name}.cpp: no Result {name}(...)")
            continue
        lines = body.group(1).splitlines()
        if len(lines) > 25 or "compute(" not in body.group(1) or re.search(r'\w\["\w+"\] =', body.group(1)):
            failures.append(f"src/app/{name}.cpp: {name}() is more than compute, to_json/to_text and the exit code "
                            f"({len(lines)} lines)")
            continue
        typed += 1
    return failures, typed, len(analyses)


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
    result_failures, typed, analyses = typed_results(repo)
    failures += result_failures
    for f in failures:
        print(f)
    print(f"typed options: {seen} fields of the option structs, {len(STILL_TEXT)} lists still text; typed results: {typed} of "
          f"{analyses} analyses, {len(UNTYPED_RESULTS)} still untyped; {len(failures)} breaches")
    return 1 if failures or seen < 100 or typed < 10 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
