#!/usr/bin/env python3
"""Every TRICEPT_* cache variable of the build (option(), set(... CACHE ...), cmake_dependent_option)
is either a user's option, declared in a CMakeLists.txt and documented in docs/library.md's
"Build options" table, or a build-tuning knob, declared in cmake/TriceptBuildTuning.cmake and
nowhere else (issue 52). A table row without its option fails too.

  check_cmake_options.py REPO"""
import re
import sys
from pathlib import Path

DECL = re.compile(r"^\s*(?:option|cmake_dependent_option)\((TRICEPT_\w+)|^\s*set\((TRICEPT_\w+)\s[^)]*\bCACHE\b", re.M)


def main(repo):
    repo = Path(repo)
    tuning_file = repo / "cmake/TriceptBuildTuning.cmake"
    tuning = {a or b for a, b in DECL.findall(tuning_file.read_text())}
    user, failures = {}, []
    for f in sorted(repo.rglob("CMakeLists.txt")) + sorted((repo / "cmake").glob("*.cmake")):
        if "build" in f.relative_to(repo).parts[0] or f == tuning_file:
            continue
        for a, b in DECL.findall(f.read_text()):
            name = a or b
            if name in tuning:
                failures.append(f"{f.relative_to(repo)}: {name} is a tuning knob: declare it in cmake/TriceptBuildTuning.cmake only")
            else:
                user[name] = f.relative_to(repo)
    doc = (repo / "docs/library.md").read_text()
    section = doc[doc.index("## Build options"):]
    section = section[:section.index("\n## ", 3)]
    documented = set(re.findall(r"^\| `(TRICEPT_\w+)` \|", section, re.M))
    for name, f in sorted(user.items()):
        if name not in documented:
            failures.append(f"{f}: {name}: a user's option missing from docs/library.md, \"Build options\" (or a tuning knob: move it)")
    for name in sorted(documented - set(user)):
        failures.append(f"docs/library.md: {name} is documented but declared nowhere")
    for f in failures:
        print(f)
    print(f"cmake options: {len(user)} a user's, {len(tuning)} tuning knobs, {len(failures)} breaches")
    return 1 if failures or len(user) < 5 or len(tuning) < 5 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
