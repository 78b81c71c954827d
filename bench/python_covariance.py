#!/usr/bin/env python3
"""The Python module's speed: `Machine.covariance` over many points against the same computation
in vectorised numpy (bench/numpy_paper_uy.py), the full model's two routes, and the overhead of
a call for one point.

    PYTHONPATH=BUILD_DIR/python /usr/bin/python3 bench/python_covariance.py [N]

Prints medians (of 5 interleaved rounds; of 7 x 20000 calls for one point) and the ratios, all from this one
run: the machine is shared, so only ratios within a run compare. The first call of the process is
one sample (it runs before anything else of the module's); at the end the first call again in 9
fresh processes, against numpy warm in processes of its own.
"""
import statistics
import subprocess
import sys
import time
import timeit
from pathlib import Path

import numpy as np

import tricept

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_paper_uy  # noqa: E402


def per_call_us(stmt, scope):
    return 1e6 * min(timeit.repeat(stmt, globals=scope, number=20000, repeat=7)) / 20000, \
        1e6 * statistics.median(timeit.repeat(stmt, globals=scope, number=20000, repeat=7)) / 20000


def cube_points(n):
    rng = np.random.default_rng(7)
    return np.column_stack([2 + rng.uniform(-79.3, 79.3, n), rng.uniform(-79.3, 79.3, n), 685 + rng.uniform(-79.3, 79.3, n)])


def fresh_processes(mode, n, count=9):
    """Times of `mode` ("first-call" or "numpy-alone"), each in a fresh process [s]."""
    return [float(subprocess.run([sys.executable, __file__, str(n), "--" + mode], check=True, capture_output=True,
                                 text=True).stdout) for _ in range(count)]


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    m = tricept.Machine.paper()
    Q = cube_points(n)
    if len(sys.argv) > 2:  # one measurement in this fresh process, printed in seconds
        if sys.argv[2] == "--first-call":
            t0 = time.perf_counter()
            m.covariance(Q)
        else:  # --numpy-alone: the median of 7 calls, nothing of the module's in between
            ts = []
            for _ in range(7):
                t0 = time.perf_counter()
                numpy_paper_uy.covariance(Q)
                ts.append(time.perf_counter() - t0)
            print(statistics.median(ts))
            return
        print(time.perf_counter() - t0)
        return
    # The first call of this process on all the points (issue 33: "the first call included"):
    # one sample, so as noisy as the machine; compared below with numpy's warm median.
    t0 = time.perf_counter()
    m.covariance(Q)
    t_first = time.perf_counter() - t0
    # The same numbers first.
    ref = numpy_paper_uy.covariance(Q[:10000])
    mine = m.covariance(Q[:10000])
    rel = np.abs(ref - mine).max() / np.abs(ref).max()
    print(f"numpy against Machine.covariance, 10^4 points: largest difference {rel:.1e} of max|U_y|")
    assert rel < 1e-12, rel
    buffer = np.empty((n, 3, 3))
    variants = [("numpy, vectorised", lambda: numpy_paper_uy.covariance(Q)),
                ("Machine.covariance (2 threads)", lambda: m.covariance(Q)),
                ("Machine.covariance (1 thread)", lambda: m.covariance(Q, threads=1)),
                ("Machine.covariance (2 threads, check_condition=False)", lambda: m.covariance(Q, check_condition=False)),
                ("Machine.covariance (2 threads, out=)", lambda: m.covariance(Q, out=buffer)),
                ("Machine.covariance (2 threads, check_condition=False, out=)",
                 lambda: m.covariance(Q, check_condition=False, out=buffer)),
                ("Machine.uncertainty (2 threads)", lambda: m.uncertainty(Q))]
    # Interleaved: each round times every variant once, so that the shared machine's drift
    # touches all of them alike; medians of the rounds.
    times = {label: [] for label, _ in variants}
    for _ in range(5):
        for label, fn in variants:
            t0 = time.perf_counter()
            fn()
            times[label].append(time.perf_counter() - t0)
    rows = [(label, statistics.median(times[label])) for label, _ in variants]
    t_numpy = rows[0][1]
    print(f"U_y of {n} points (paper's machine, batch kernels: {tricept.batch_architecture}), median of 5 interleaved rounds:")
    for label, t in rows:
        print(f"  {label:55s} {1e3 * t:9.1f} ms  {1e9 * t / n:7.1f} ns a point  {t_numpy / t:6.1f}x numpy")
    print(f"  {'Machine.covariance, the first call of the process':55s} {1e3 * t_first:9.1f} ms  {1e9 * t_first / n:7.1f} ns a point"
          f"  {t_numpy / t_first:6.1f}x numpy (one sample)")
    # The full model (data/tricept-full.yaml, a calibrated machine's kind): its SIMD kernel
    # (route "full", auto's choice) against the autodiff route point by point, same points.
    full = tricept.Machine.from_yaml(Path(__file__).resolve().parent.parent / "data" / "tricept-full.yaml")
    routes = {"full": [], "autodiff": []}
    for _ in range(5):
        for route, ts in routes.items():
            t0 = time.perf_counter()
            full.covariance(Q, route=route)
            ts.append(time.perf_counter() - t0)
    t_full, t_auto = statistics.median(routes["full"]), statistics.median(routes["autodiff"])
    print(f"U_y of {n} points, data/tricept-full.yaml, 2 threads, median of 5 interleaved rounds:")
    print(f"  route='full' (SIMD)      {1e9 * t_full / n:7.1f} ns a point")
    print(f"  route='autodiff'         {1e9 * t_auto / n:7.1f} ns a point  ({t_auto / t_full:.1f}x the SIMD route's time)")
    # The first call of a process again, in 9 fresh processes, against numpy warm in a process of
    # its own (numpy's time depends on what else the process allocated: glibc raises its mmap
    # threshold once a large block is freed, and numpy's temporaries then reuse heap pages).
    firsts, alone = fresh_processes("first-call", n), fresh_processes("numpy-alone", n, 3)
    t_alone = statistics.median(alone)
    print(f"fresh processes: numpy alone (median of 7 calls, 3 processes) {1e3 * t_alone:.1f} ms; Machine.covariance's first call"
          f" (9 processes) median {1e3 * statistics.median(firsts):.1f} ms, {1e3 * min(firsts):.1f}-{1e3 * max(firsts):.1f}:"
          f" {t_alone / statistics.median(firsts):.1f}x numpy")
    # A caller that keeps its results (issue 51: a call while the previous result is alive took
    # 0.24 s against 0.03 s when it was freed): each call's result kept until the next one has
    # run, against each freed before the next; interleaved, medians of 7.
    kept_t, freed_t = [], []
    for _ in range(7):
        keep = m.uncertainty(Q)
        t0 = time.perf_counter()
        r = m.uncertainty(Q)
        kept_t.append(time.perf_counter() - t0)
        del r, keep
        t0 = time.perf_counter()
        r = m.uncertainty(Q)
        freed_t.append(time.perf_counter() - t0)
        del r
    print(f"Machine.uncertainty of {n} points, median of 7: the previous result alive {1e3 * statistics.median(kept_t):.1f} ms,"
          f" freed {1e3 * statistics.median(freed_t):.1f} ms ({statistics.median(kept_t) / statistics.median(freed_t):.2f}x)")
    scope = {"m": m, "q": np.array([2.0, 0.0, 685.0]), "rods": np.array([709.9, 711.3, 711.3])}
    print("one point a call (best and median of 7 x 20000 calls):")
    for stmt in ("m.ik(q)", "m.covariance(q)", "m.uncertainty(q)", "m.fk(rods)", "m.ik([2.0, 0.0, 685.0])"):
        best, med = per_call_us(stmt, scope)
        print(f"  {stmt:30s} {best:6.2f} us best, {med:6.2f} us median")


if __name__ == "__main__":
    main()
