#!/usr/bin/env python3
"""Durable output (docs/reliability.md, "Durability"): every file an output command renames into
place was fsync'ed before the rename, and the folder that receives the name is fsync'ed after
it, so that after a power loss the file is the old one or the whole new one, never empty.
Each command runs under strace; its system calls are checked in order. Usage:
check_fsync.py TRICEPT_UNC SPEC_DIR (SPEC_DIR: a scratch folder)."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

cli, scratch = sys.argv[1], Path(sys.argv[2])
if scratch.exists():  # a fresh folder a run (design refuses to write over its own checkpoint)
    shutil.rmtree(scratch)
scratch.mkdir(parents=True)
spec = scratch / "spec.yaml"
spec.write_text("""base: paper
parameters:
  machine.base_radius: [300, 360]
constraints:
  cube: {center: [2, 0, 685], side: 40}
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 8, population: 8, generations: 1, seed: 1}
evaluation: {grid: 5}
""")
commands = {
    "plan -o": ["plan", "--poses", "20", "-o", str(scratch / "plan.csv")],
    "simulate -o": ["simulate", "--truth", str(Path(__file__).resolve().parents[2] / "data" / "tricept-paper.yaml"), "--poses", "5",
                    "-o", str(scratch / "sim.csv")],
    "maps --out": ["maps", "--no-plots", "--grid", "8", "--face-grid", "5", "--out", str(scratch / "maps")],
    "design --out": ["design", str(spec), "--out", str(scratch / "design")],
}
# strace needs ptrace: where the machine forbids it, the test is reported skipped (exit 77).
if subprocess.run(["strace", "-o", os.devnull, "true"], capture_output=True).returncode != 0:
    print("strace cannot trace here (ptrace not permitted): skipped")
    sys.exit(77)
call = re.compile(r"^(\d+)\s+(\w+)\((.*)\)\s+=\s+(-?\d+)")
failures = []
for name, args in commands.items():
    trace = scratch / "trace.txt"
    # LeakSanitizer cannot run under ptrace: a sanitizer build is traced without it.
    env = dict(os.environ, ASAN_OPTIONS=(os.environ.get("ASAN_OPTIONS", "") + ":detect_leaks=0").lstrip(":"))
    p = subprocess.run(["strace", "-f", "-qq", "-o", str(trace), "-e", "trace=openat,close,fsync,fdatasync,rename,renameat,renameat2",
                        cli] + args, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        failures.append(f"{name}: exit {p.returncode}: {p.stderr.strip()}")
        continue
    fds = {}     # (pid, fd) -> path
    synced = []  # (index, path)
    renames = []  # (index, from, to)
    for i, line in enumerate(trace.read_text().splitlines()):
        m = call.match(line)
        if not m:
            continue
        pid, fn, argstr, ret = m.group(1), m.group(2), m.group(3), int(m.group(4))
        if fn == "openat" and ret >= 0:
            path = re.search(r'"([^"]*)"', argstr).group(1)
            fds[(pid, ret)] = os.path.normpath(path)
        elif fn == "close":
            fds.pop((pid, int(argstr)), None)
        elif fn in ("fsync", "fdatasync") and ret == 0:
            synced.append((i, fds.get((pid, int(argstr)), "?")))
        elif fn.startswith("rename") and ret == 0:
            paths = re.findall(r'"([^"]*)"', argstr)
            renames.append((i, os.path.normpath(paths[0]), os.path.normpath(paths[-1])))
    outputs = [r for r in renames if str(scratch) in r[2]]
    if not outputs:
        failures.append(f"{name}: renamed nothing into place")
    for i, src, dst in outputs:
        if not any(j < i and path == src for j, path in synced):
            failures.append(f"{name}: {dst}: not synced before its rename")
        if not any(j > i and path == os.path.dirname(dst) for j, path in synced):
            failures.append(f"{name}: {dst}: its folder not synced after the rename")
    print(f"{name}: {len(outputs)} files renamed into place, each synced, then its folder")
for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
