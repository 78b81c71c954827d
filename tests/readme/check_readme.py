#!/usr/bin/env python3
"""Every command example of README.md against the tool's output (issue 35: the front page had
drifted, a certify bound and a "before calibration" line that no command printed any more).

A README example is a fenced block whose lines starting with "$ " are shell commands (run in
order, in a scratch folder holding links to data/ and examples/, with the build's tricept-unc
first on PATH) and whose other lines are output the command before must print: each such line
must equal a line of that output, where "..." or "…" in the README line stands for any text
(so numbers are compared to their printed digits, and what varies from run to run, a time, is
written "…"). Exit 1 with one line per mismatch.

Usage: check_readme.py REPO TRICEPT_UNC_DIR SCRATCH"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

repo, bindir, scratch = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
if scratch.exists():
    shutil.rmtree(scratch)
scratch.mkdir(parents=True)
for d in ("data", "examples"):
    (scratch / d).symlink_to(repo / d)
env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")

text = (repo / "README.md").read_text(encoding="utf-8")
blocks = re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M)
examples = 0
failures = []
# The front page stays short (issue 51: at most 250 lines; the rest in docs/).
if text.count("\n") > 250:
    failures.append(f"README: {text.count(chr(10))} lines, at most 250 (move the detail to docs/)")


def matches(want: str, got_lines: list) -> bool:
    parts = re.split(r"\.\.\.|…", want)
    pattern = "^" + ".*".join(re.escape(p) for p in parts) + "$"
    return any(re.match(pattern, g.rstrip()) for g in got_lines)


for block in blocks:
    lines = block.splitlines()
    if not any(l.startswith("$ tricept-unc") for l in lines):
        continue
    out_lines = []
    command = None
    for line in lines + ["$ "]:
        if line.startswith("$ "):
            if command is not None:
                for want in expected:
                    if want.strip() and not matches(want.strip(), out_lines):
                        failures.append(f"README: `{command}`: no line of its output matches: {want.strip()}")
            command = line[2:].split("  #")[0].strip()
            expected = []
            if not command:
                break
            examples += 1
            p = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=scratch, env=env, capture_output=True, text=True, timeout=600)
            # `| head` closes the pipe early: 141 from the writer is what head asked for.
            if p.returncode not in (0, 141) and not ("| head" in command and p.returncode == 141):
                failures.append(f"README: `{command}`: exit {p.returncode}: {p.stderr.strip()[:300]}")
            out_lines = [l.strip() for l in (p.stdout + p.stderr).splitlines()]
        else:
            expected.append(line)
for f in failures:
    print(f)
print(f"{examples} README commands run, {len(failures)} mismatches")
sys.exit(1 if failures or examples == 0 else 0)
