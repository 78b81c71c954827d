#!/usr/bin/env python3
"""The double IK and FK have one copy in the program (docs/library.md, "Build modes").

Usage: check_instantiations.py NM LIBRARY_OBJECTS OTHER_OBJECTS (each a ;-separated list).
In compiled mode every file but src/lib/kinematics.cpp declares them `extern template`, so
exactly one object of the library defines each, and no object above it (the application layer,
io, the command line, the suite): an object that instantiated its own copy could be the one the
linker keeps for the whole program, at that object's flags.
"""
import re
import subprocess
import sys

SYMBOLS = {
    "forward_kinematics<double>": re.compile(
        r"tricept::forward_kinematics<double>\(tricept::Geometry<double> const&, "
        r"Eigen::Matrix<double, 3, 1, 0, 3, 1> const&, tricept::Pose<double> const&"),
    "inverse_kinematics_impl<true, double>": re.compile(r"tricept::detail::inverse_kinematics_impl<true, double>\("),
    "inverse_kinematics_impl<false, double>": re.compile(r"tricept::detail::inverse_kinematics_impl<false, double>\("),
}


def defined(nm, obj):
    out = subprocess.run([nm, "-C", "--defined-only", obj], check=True, capture_output=True, text=True).stdout
    return {name for name, pattern in SYMBOLS.items() for line in out.splitlines() if pattern.search(line)}


def main():
    def objects(arg):  # the objects of the targets (their precompiled headers left out)
        return [o for o in arg.split(";") if o.endswith((".o", ".obj"))]

    nm, library, others = sys.argv[1], objects(sys.argv[2]), objects(sys.argv[3])
    if not library or not others:
        sys.exit("check_instantiations: no objects given")
    failures = []
    library_defines = {o: defined(nm, o) for o in library}  # one nm a file
    in_library = {name: [o for o, names in library_defines.items() if name in names] for name in SYMBOLS}
    for name, objs in in_library.items():
        if len(objs) != 1:
            failures.append(f"{name}: defined by {len(objs)} objects of the library, not 1: {objs}")
    for obj in others:
        for name in sorted(defined(nm, obj)):
            failures.append(f"{name}: defined by {obj}, outside the library")
    for f in failures:
        print(f)
    print(f"{len(library)} library objects, {len(others)} others, {len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
