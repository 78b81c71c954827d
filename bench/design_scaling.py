#!/usr/bin/env python3
"""Designs per second of `tricept-unc design` on this machine: 1 and 2 threads, and 1, 2 and 3 MPI
ranks (docs/benchmarks.md, "Design exploration"). Each configuration runs the same spec (the largest
cube of each design, then its accuracy: about 60 ms a design on one core) in interleaved rounds;
the medians of the command's own rate (designs computed / seconds computing) and of the wall time
are printed, with the parallel efficiency against one thread.

    /usr/bin/python3 bench/design_scaling.py build/tricept-unc [rounds]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SPEC = """base: paper
parameters:
  machine.base_radius: [250, 420]
  machine.platform_radius: [80, 200]
  machine.rod_length.min: [500, 650]
  machine.stroke: [200, 400]
constraints:
  min_side: 100
objectives: [side, sqrt_lambda_max]
search: {screening: 64, population: 32, generations: 4, seed: 3}
"""


def main():
    cli = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build/tricept-unc")
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    mpi = ["mpirun", "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    configs = [
        ("1 thread", [cli], 1, 1),
        ("2 threads", [cli], 2, 2),
        ("MPI 1 rank x 1 thread", mpi + ["-np", "1", cli], 1, 1),
        ("MPI 2 ranks (1 worker) x 1 thread", mpi + ["-np", "2", cli], 1, 1),
        ("MPI 3 ranks (2 workers) x 1 thread", mpi + ["-np", "3", cli], 1, 2),
        # Open MPI binds each of 2 or fewer ranks to one core by default: a rank's threads need
        # --bind-to none (or --map-by slot:PE=T).
        ("MPI 2 ranks (1 worker) x 2 threads", mpi + ["--bind-to", "none", "-np", "2", cli], 2, 2),
    ]
    rate = {c[0]: [] for c in configs}
    wall = {c[0]: [] for c in configs}
    fronts = set()
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "spec.yaml"
        spec.write_text(SPEC)
        for r in range(rounds):
            for name, cmd, threads, _ in configs:
                out = Path(tmp) / f"{r}-{len(rate[name])}-{name.replace(' ', '_')}"
                t = time.perf_counter()
                p = subprocess.run(cmd + ["design", str(spec), "--out", str(out), "--threads", str(threads), "--json"],
                                   capture_output=True, text=True, check=True)
                wall[name].append(time.perf_counter() - t)
                rate[name].append(json.loads(p.stdout)["designs_per_second"])
                fronts.add((out / "front.csv").read_text())
    base = statistics.median(rate["1 thread"])
    print(f"{'configuration':38s} {'designs/s':>10s} {'wall [s]':>9s} {'speed-up':>9s} {'efficiency':>10s}")
    for name, _, _, cores in configs:
        m = statistics.median(rate[name])
        print(f"{name:38s} {m:10.2f} {statistics.median(wall[name]):9.2f} {m / base:9.2f} {m / base / cores:10.2f}")
    print(f"fronts: {len(fronts)} distinct over all runs (1 = the same front for every configuration)")


if __name__ == "__main__":
    main()
