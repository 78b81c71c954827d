#!/usr/bin/python3
"""examples/linuxcnc is what tools/linuxcnc/make_config.py writes for the paper's machine, G54's
origin at its cube's centre, its tool table the example's (so the example cannot drift from the generator and the machine). Usage: check_example.py ROOT TRICEPT_UNC WORK"""
import filecmp
import os
import subprocess
import sys

root, unc, work = sys.argv[1:4]
out = os.path.join(work, "example")
subprocess.run([sys.executable, os.path.join(root, "tools", "linuxcnc", "make_config.py"), "--tricept-unc", unc,
                "--config", "paper", "--work-offset", "center",
                "--tool-table", os.path.join(root, "examples", "linuxcnc", "tool.tbl"), "--dir", out], check=True)
example = os.path.join(root, "examples", "linuxcnc")
names = sorted(f for f in os.listdir(out))
match, mismatch, errors = filecmp.cmpfiles(example, out, names, shallow=False)
for f in mismatch + errors:
    print("examples/linuxcnc/%s differs from what make_config.py writes (%s)" % (f, os.path.join(out, f)), file=sys.stderr)
sys.exit(1 if mismatch or errors else 0)
