#!/usr/bin/env python3
"""The paper's U_y over many points in vectorised numpy, against tricept's batch kernel.

The same computation as `paper_uncertainty_batch` (tricept/batch.hpp) on the paper's machine:
the closed-form inverse kinematics, A = (-F^-1 G)(-W_3x3^-1 W_3x5) (eq. 20), U_y = A U_x A^T
(eq. 21), sqrt(lambda_max(U_y)), with numpy arrays over the points (numpy.linalg's batched inv
and eigvalsh). It checks that its sqrt(lambda_max) equal tricept-unc path's for the same points,
times itself (median of 3), the C++ benchmark BM_BatchPaperUy/0 (the same work: no condition
number) and `tricept-unc path` end to end over the same points (a CSV read, every row computed
with the condition number and written to a CSV file, 2 threads; median of 3 wall times) in the
same run, and prints the ratios.

    /usr/bin/python3 bench/numpy_paper_uy.py BUILD_DIR [N]
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

R, r = 330.0, 140.0
tool = np.array([0.0, 0.0, 0.0])
U_x = np.diag([0.005**2 / 3] * 3 + [0.010**2 / 3] * 2)


def covariance(Q):
    """U_y (N, 3, 3) [mm^2] at the points Q (N, 3) [mm]."""
    x, y, z = Q[:, 0], Q[:, 1], Q[:, 2]
    qx, qy, qz = tool
    norm2 = x * x + y * y + z * z
    w = np.sqrt(norm2 - qx * qx - qy * qy)
    h2 = x * x + z * z
    v = np.sqrt(h2 - qx * qx)
    sb = (x * v - qx * z) / h2
    cb = (qx * x + v * z) / h2
    d2 = qy * qy + w * w
    sa = (y * w - qy * v) / d2
    ca = (qy * y + w * v) / d2
    zz = w - qz
    # rods (eqs. 2-4) with joints at 0, +120, -120 deg on both platforms
    rot = np.stack([np.stack([cb, -sb * sa, sb * ca], -1), np.stack([0 * ca, ca, sa], -1),
                    np.stack([-sb, -cb * sa, cb * ca], -1)], -2)  # (N, 3, 3)
    rods = []
    for t in (0.0, 2 * math.pi / 3, -2 * math.pi / 3):
        p = np.stack([r * math.cos(t) + 0 * zz, r * math.sin(t) + 0 * zz, zz], -1)
        b = np.array([R * math.cos(t), R * math.sin(t), 0.0])
        rods.append(np.linalg.norm(np.einsum("nij,nj->ni", rot, p) - b, axis=1))
    A0, A1, Am1 = rods
    s3 = math.sqrt(3.0)
    W33 = np.stack([np.stack([r * R * sa, r * R * sb, 2 * zz], -1),
                    np.stack([R * ca * (2 * zz + r * sb), r * R * sa * cb, 2 * R * sa], -1),
                    np.stack([R * sa * (r - 2 * zz * sb), R * (2 * zz * ca * cb - r * sb), 2 * R * ca * sb], -1)], -2)
    W35 = np.stack([np.stack([-2 * A0 / 3, -2 * A1 / 3, -2 * Am1 / 3, 2 * r - R * (ca + cb), 2 * R - r * (ca + cb)], -1),
                    np.stack([0 * A0, 2 * A1 / s3, -2 * Am1 / s3, R * sa * sb, sa * (2 * zz + r * sb)], -1),
                    np.stack([4 * A0 / 3, -2 * A1 / 3, -2 * Am1 / 3, R * (cb - ca), r * cb + ca * (2 * zz * sb - r)], -1)], -2)
    F = np.stack([np.stack([cb, 0 * cb, -sb], -1), np.stack([0 * cb, -1 + 0 * cb, 0 * cb], -1),
                  np.stack([sb, 0 * cb, cb], -1)], -2)
    wq = zz + tool[2]
    G = np.stack([np.stack([0 * sa, -x * sb - z * cb, 0 * sa], -1),
                  np.stack([wq * ca - tool[1] * sa, 0 * sa, sa], -1),
                  np.stack([tool[1] * ca + wq * sa, x * cb - z * sb, -ca], -1)], -2)
    A = np.linalg.inv(F) @ G @ np.linalg.inv(W33) @ W35  # (-F^-1 G)(-W^-1 W35)
    return A @ U_x @ np.swapaxes(A, 1, 2)


def largest_u(Q):
    """sqrt(lambda_max(U_y)) [mm] at the points Q."""
    return np.sqrt(np.maximum(np.linalg.eigvalsh(covariance(Q))[:, 2], 0.0))


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 1_000_000
    rng = np.random.default_rng(7)
    Q = np.column_stack([2 + rng.uniform(-79.3, 79.3, n), rng.uniform(-79.3, 79.3, n), 685 + rng.uniform(-79.3, 79.3, n)])
    Q = np.round(Q, 4)  # the points as a path file holds them (4 decimals), for numpy too
    # The same numbers as the C++: tricept-unc path on the first 1000 points.
    csv = "x,y,z\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in Q[:1000])
    out = subprocess.run([f"{build}/tricept-unc", "path", "-", "--format", "csv"], input=csv, capture_output=True, text=True, check=True).stdout
    cpp = np.array([float(line.split(",")[12]) for line in out.splitlines()[1:]])
    mine = largest_u(Q[:1000]) * 1e3
    worst = np.max(np.abs(cpp - mine))
    print(f"numpy against tricept-unc path, 1000 points: largest difference {worst:.2e} um (4 printed decimals)")
    assert worst <= 1e-4, worst
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        largest_u(Q)
        times.append(time.perf_counter() - t0)
    numpy_ns = sorted(times)[1] / n * 1e9
    bench = subprocess.run([f"{build}/bench/tricept_bench_batch", "--benchmark_filter=BM_BatchPaperUy/0$", "--benchmark_repetitions=3",
                            "--benchmark_report_aggregates_only=true", "--benchmark_format=json"], capture_output=True, text=True, check=True)
    rows = [b for b in json.loads(bench.stdout)["benchmarks"] if b["name"].endswith("_median")]
    cpp_ns = 1e9 / rows[0]["items_per_second"]
    print(f"numpy, vectorised over {n} points: {numpy_ns:.0f} ns a point (median of 3)")
    print(f"tricept paper_uncertainty_batch ({rows[0].get('label', '')}), one core: {cpp_ns:.1f} ns a point (median of 3)")
    print(f"ratio: {numpy_ns / cpp_ns:.0f}x")
    with tempfile.TemporaryDirectory() as d:
        points, rows_out = os.path.join(d, "points.csv"), os.path.join(d, "rows.csv")
        np.savetxt(points, Q, fmt="%.4f", delimiter=",", header="x,y,z", comments="")
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([f"{build}/tricept-unc", "path", points, "-o", rows_out, "--threads", "2"], capture_output=True, check=True)
            walls.append(time.perf_counter() - t0)
        with open(rows_out) as f:
            written = sum(1 for _ in f) - 1
        assert written == n, written
    path_s = sorted(walls)[1]
    numpy_s = numpy_ns * n * 1e-9
    print(f"tricept-unc path, {n} points, CSV in and out, 2 threads: {path_s:.3f} s wall, {n / path_s / 1e6:.2f} M points/s (median of 3)")
    print(f"ratio, numpy's U_y alone (no I/O) to path end to end: {numpy_s / path_s:.1f}x")


if __name__ == "__main__":
    main()
