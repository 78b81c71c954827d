"""The array functions: against the command line (bit for bit where the route is the same),
finite differences of the exact forward kinematics, the closed form, and the statuses."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import tricept
from conftest import CLI, DATA, PAPER, run_cli

S = tricept.Status


def cube_points(machine, n, seed):
    centre, side = machine.workspace_cube
    rng = np.random.default_rng(seed)
    return centre + side * (rng.random((n, 3)) - 0.5)


def test_ik_and_fk_equal_the_cli_to_the_bit(paper, full):
    for m, config in ((paper, []), (full, ["--config", str(DATA / "tricept-full.yaml")])):
        Q = cube_points(m, 4, 1)
        ik = m.ik(Q)
        fk = m.fk(ik.commanded)
        for k in range(len(Q)):
            cli = run_cli("ik", *config, "--", *map(repr, Q[k]))
            assert np.array_equal(ik.pose[k], [cli["pose"]["alpha"], cli["pose"]["beta"], cli["pose"]["z"]])
            assert np.array_equal(ik.rods[k], cli["rods"]) and ik.in_stroke[k].tolist() == cli["in_stroke"]
            cli = run_cli("fk", *config, "--", *map(repr, ik.commanded[k]))
            assert np.array_equal(fk.point[k], cli["point"]) and fk.iterations[k] == cli["iterations"]


def test_fk_inverts_ik_over_the_cube(paper, full):
    for m in (paper, full):
        Q = cube_points(m, 5000, 2)
        ik = m.ik(Q)
        assert (ik.status == S.ok).all()
        fk = m.fk(ik.commanded)
        assert (fk.status == S.ok).all()
        # Newton stops below 1e-9 mm of end-point move; the round trip is round-off beyond that.
        assert np.abs(fk.point - Q).max() < 1e-8
        assert np.abs(fk.pose - ik.pose).max() < 1e-8


def test_failed_points_have_a_status_and_zeros(paper):
    Q = np.array([[2.0, 0.0, 685.0],      # ok
                  [0.0, 0.0, 2000.0],     # out of stroke: a pose and rods, flags false
                  [0.0, 0.0, 0.0],        # no pose reaches the central joint
                  [np.nan, 0.0, 700.0],   # invalid
                  [np.inf, 0.0, 700.0]])
    ik = paper.ik(Q)
    assert ik.status.tolist() == [S.ok, S.out_of_stroke, S.singular, S.invalid_input, S.invalid_input]
    assert ik.in_stroke[1].tolist() == [False, False, False] and ik.rods[1, 0] > 858.0
    assert np.isfinite(ik.pose).all() and np.isfinite(ik.rods).all()
    assert (ik.rods[2:] == 0).all() and (ik.pose[2:] == 0).all()
    r = paper.uncertainty(Q)
    assert r.status.tolist() == ik.status.tolist()
    for a in (r.covariance, r.standard_uncertainty, r.largest_standard_uncertainty, r.condition_number):
        assert np.isfinite(a).all() and (a[2:] == 0).all()
    fk = paper.fk(np.array([[700.0, 700.0, 700.0], [-1.0, 700.0, 700.0], [700.0, 700.0, 5000.0]]))
    assert fk.status[0] == S.ok and fk.status[1] == S.invalid_input and fk.status[2] != S.ok
    assert np.isfinite(fk.point).all() and (fk.point[1:] == 0).all()
    # The lengths' stroke verdicts, also without a pose (issue 51: fk of 100 mm rods said only
    # not_converged): the 5000 mm rod is out of its stroke, the others in.
    assert fk.in_stroke[0].tolist() == [True, True, True] and fk.in_stroke[2].tolist() == [True, True, False]
    short = paper.fk([100.0, 100.0, 100.0])
    assert short.status != S.ok and short.in_stroke.tolist() == [False, False, False]


def test_the_autodiff_route_equals_the_cli_point(paper, full):
    for m, config in ((paper, []), (full, ["--config", str(DATA / "tricept-full.yaml")])):
        Q = cube_points(m, 3, 3)
        A = m.sensitivity(Q, route="autodiff")
        U = m.covariance(Q, route="autodiff")
        for k in range(len(Q)):
            cli = run_cli("point", *config, "--", *map(repr, Q[k]))
            assert np.array_equal(A[k], cli["sensitivity"]) and np.array_equal(U[k], cli["covariance"])


def test_the_closed_form_agrees_with_the_autodiff_route(paper):
    Q = cube_points(paper, 2000, 4)
    closed, auto = paper.sensitivity(Q), paper.sensitivity(Q, route="autodiff")
    # Two exact derivatives by different formulas: 1e-10 of the largest coefficient (the C++
    # suite's bound for the same pair, tests/test_uncertainty.cpp).
    scale = np.abs(auto).max(axis=(1, 2))[:, None, None]
    assert (np.abs(closed - auto) <= 1e-10 * scale).all()
    U_closed, U_auto = paper.covariance(Q), paper.covariance(Q, route="autodiff")
    assert (np.abs(U_closed - U_auto) <= 1e-10 * np.abs(U_auto).max(axis=(1, 2))[:, None, None]).all()
    assert np.array_equal(paper.covariance(Q, check_condition=False), U_closed)


def test_the_full_models_simd_kernel_agrees_with_the_autodiff_route(full):
    # The same derivatives by other formulas (written out, in SIMD lanes) and U_y through U_x's
    # factor: 1e-12 of the largest coefficient of A, of sqrt(U_ii U_jj) for U_y (the C++
    # suite's bounds, tests/test_batch.cpp), the same statuses; and not to the bit (else this
    # would not compare two routes).
    Q = cube_points(full, 2000, 4)
    simd, auto = full.uncertainty(Q), full.uncertainty(Q, route="autodiff")
    assert np.array_equal(simd.status, auto.status) and (simd.status == S.ok).sum() > 1900
    A, A_auto = full.sensitivity(Q), full.sensitivity(Q, route="autodiff")
    assert (np.abs(A - A_auto) <= 1e-12 * np.abs(A_auto).max(axis=(1, 2))[:, None, None]).all()
    u = auto.standard_uncertainty
    assert (np.abs(simd.covariance - auto.covariance) <= 1e-12 * u[:, :, None] * u[:, None, :]).all()
    assert not np.array_equal(A, A_auto)


def test_sensitivity_against_central_differences_of_the_exact_fk(paper):
    # dQ/dx for the rods (fk of perturbed lengths) and for r and R (fk of machines with perturbed
    # radii): central differences of the exact forward kinematics, h = 1e-4 mm: truncation
    # O(h^2 |Q'''|) ~ 1e-9, round-off ~ 1e-13 mm / h ~ 1e-9: agreement to 1e-7 of the column.
    Q = cube_points(paper, 20, 5)
    A = paper.sensitivity(Q)
    rods = paper.ik(Q).rods
    h = 1e-4
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        d = (paper.fk(rods + e).point - paper.fk(rods - e).point) / (2 * h)
        assert np.abs(d - A[:, :, i]).max() < 1e-7 * np.abs(A[:, :, i]).max()
    base = PAPER["machine"]
    for column, key in ((3, "platform_radius"), (4, "base_radius")):
        plus = tricept.Machine.from_dict(dict(PAPER, machine=dict(base, **{key: base[key] + h})))
        minus = tricept.Machine.from_dict(dict(PAPER, machine=dict(base, **{key: base[key] - h})))
        d = (plus.fk(rods).point - minus.fk(rods).point) / (2 * h)
        assert np.abs(d - A[:, :, column]).max() < 1e-7 * np.abs(A[:, :, column]).max()


def test_uncertainty_fields_and_shapes(paper, full):
    Q = cube_points(paper, 10, 6)
    r = paper.uncertainty(Q, k=3.0)
    assert r.covariance.shape == (10, 3, 3) and r.standard_uncertainty.shape == (10, 3)
    assert np.array_equal(r.standard_uncertainty, np.sqrt(np.diagonal(r.covariance, axis1=1, axis2=2)))
    assert np.array_equal(r.expanded_uncertainty, 3.0 * r.standard_uncertainty) and r.coverage_factor == 3.0
    lam = np.sqrt(np.linalg.eigvalsh(r.covariance)[:, -1])
    assert np.abs(r.largest_standard_uncertainty - lam).max() < 1e-12 * lam.max()
    one = paper.uncertainty(Q[0], k=3.0)
    assert one.status == S.ok and one.covariance.shape == (3, 3) and np.array_equal(one.covariance, r.covariance[0])
    assert full.sensitivity(Q).shape == (10, 3, len(full.inputs))
    assert full.uncertainty(Q).route == "full model (SIMD)" and r.route == "closed form (eq. 20)"
    assert full.uncertainty(Q, route="autodiff").route == "autodiff of the full model"
    for bad in (np.zeros((4, 2)), np.zeros(4), np.zeros((2, 3, 1))):
        with pytest.raises(ValueError, match=r"^covariance: expected an array of shape \(3,\) or \(N, 3\)"):
            paper.covariance(bad)
        with pytest.raises(ValueError, match=r"^uncertainty: expected an array of shape \(3,\) or \(N, 3\)"):
            paper.uncertainty(bad)
    with pytest.raises(ValueError, match="closed_form: the config is not the paper's form"):
        full.covariance(Q, route="closed_form")
    with pytest.raises(ValueError, match="route: expected auto"):
        paper.covariance(Q, route="fast")
    with pytest.raises(ValueError, match="coverage factor"):
        paper.uncertainty(Q, k=-1)
    # out=: written in place and returned; a wrong one refused.
    buffer = np.full((10, 3, 3), np.nan)
    assert paper.covariance(Q, out=buffer) is buffer and np.array_equal(buffer, r.covariance)
    read_only = np.zeros((10, 3, 3))
    read_only.flags.writeable = False
    for wrong in (np.zeros((9, 3, 3)), np.zeros((10, 3, 3), dtype=np.float32), np.zeros((10, 3, 3))[:, :, ::-1], read_only,
                  [[0.0] * 3] * 3):
        with pytest.raises(ValueError, match=r"^covariance: out must be a writeable C-contiguous float64 array of shape \(10, 3, 3\)$"):
            paper.covariance(Q, out=wrong)
    empty = paper.uncertainty(np.zeros((0, 3)))
    assert empty.covariance.shape == (0, 3, 3)


def test_results_do_not_depend_on_the_thread_count(paper, full):
    Q = cube_points(paper, 30000, 7)
    assert np.array_equal(paper.covariance(Q, threads=1), paper.covariance(Q, threads=2))
    assert np.array_equal(paper.ik(Q, threads=1).pose, paper.ik(Q, threads=2).pose)
    q = Q[:5000]
    assert np.array_equal(full.covariance(q, threads=1), full.covariance(q, threads=2))


def test_the_gil_is_released_during_a_call(paper):
    # While a thread runs a long sweep, the main thread keeps running Python.
    done = threading.Event()
    t = threading.Thread(target=lambda: (paper.sweep(grid=120, threads=1), done.set()))
    t.start()
    counted = 0
    while not done.is_set():
        counted += 1
        time.sleep(0)
    t.join()
    assert counted > 1000


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """The README's calibrated machine (33 inputs, a dense posterior), written by the CLI."""
    d = tmp_path_factory.mktemp("calibrated")
    for args in (["simulate", "--config", DATA / "tricept-full.yaml", "--truth", DATA / "tricept-full-deviated.yaml",
                  "--poses", 200, "--noise", 0.002, "--seed", 3, "--out", d / "meas.csv"],
                 ["calibrate", d / "meas.csv", "--config", DATA / "tricept-full.yaml", "--out", d / "calibrated.yaml"]):
        subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, timeout=300)
    return tricept.Machine.from_yaml(str(d / "calibrated.yaml"))


@pytest.mark.parametrize("call", ["certify", "covariance", "mc"])
def test_ctrl_c_stops_a_long_call_with_keyboard_interrupt(paper, calibrated, call):
    # Each call takes several seconds uninterrupted (the calibrated machine's certification to
    # 1e-9 on one thread about 3 s; data/tricept-full.yaml's certifies in 0.4 s at any tolerance
    # since the sensitivities' midpoint forms, the paper's at 1e-9 in 0.3 s).
    work = {"certify": lambda: calibrated.certify(tol=1e-9, threads=1),
            "covariance": lambda: paper.covariance(np.tile(cube_points(paper, 1000, 8), (3000, 1)), route="autodiff"),
            "mc": lambda: paper.mc([2.0, 0.0, 685.0], trials=10_000_000)}[call]
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        work()
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 2.5, f"stopped {elapsed - 0.5:.2f} s after the signal"
    # Python's own handler is back, and the next call runs normally.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert paper.ik([2.0, 0.0, 685.0]).status == S.ok
    assert paper.sweep(grid=4)["status"] == "ok"


def test_out_of_stroke_points_keep_their_values_and_nan_for_failed_masks_them(paper):
    # docs/python.md: zeros for a point without a pose, the extrapolated values for one out of
    # stroke (the example once counted those as good), NaN for both with nan_for_failed=True.
    Q = np.array([[2.0, 0.0, 685.0], [0.0, 0.0, 2000.0], [0.0, 0.0, 0.0]])
    r = paper.uncertainty(Q)
    assert r.status.tolist() == [S.ok, S.out_of_stroke, S.singular]
    assert r.largest_standard_uncertainty[1] > 0 and not r.in_stroke[1].any()
    n = paper.uncertainty(Q, nan_for_failed=True)
    assert np.array_equal(n.covariance[0], r.covariance[0]) and n.largest_standard_uncertainty[0] == r.largest_standard_uncertainty[0]
    for a in (n.covariance, n.standard_uncertainty, n.expanded_uncertainty, n.largest_standard_uncertainty, n.condition_number):
        assert np.isnan(a[1:]).all() and np.isfinite(a[0]).all()
    assert np.array_equal(n.rods, r.rods)  # the rods are kept: they say how far out of stroke
    U = paper.covariance(Q, nan_for_failed=True)
    assert np.isnan(U[1:]).all() and np.array_equal(U[0], r.covariance[0])
    out = np.empty((3, 3, 3))
    assert paper.covariance(Q, out=out, nan_for_failed=True) is out and np.isnan(out[2]).all()
    A = paper.sensitivity(Q, nan_for_failed=True)
    assert np.isnan(A[1:]).all() and np.isfinite(A[0]).all()
    one = paper.uncertainty(Q[1], nan_for_failed=True)
    assert one.status == S.out_of_stroke and np.isnan(one.covariance).all()
    assert np.array_equal(paper.uncertainty(Q[0], nan_for_failed=True).covariance, r.covariance[0])


def rss_bytes():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmRSS:"))


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="Linux only: the huge-page mappings and /proc")
def test_large_results_live_on_huge_page_mappings_released_with_them(paper):
    # src/python/result_array.hpp: from 512 KB on, a result array sits at a 2 MB boundary on a
    # mapping of its own, which numpy's release of the array hands to a bounded cache.
    Q = cube_points(paper, 100000, 9)
    U = paper.covariance(Q)
    r = paper.uncertainty(Q)
    for a in (U, r.covariance, r.standard_uncertainty, r.rods, r.largest_standard_uncertainty, r.condition_number):
        assert a.nbytes >= 512 * 1024 and a.ctypes.data % (2 << 20) == 0
        assert a.flags.c_contiguous and a.flags.writeable and a.dtype == np.float64
    assert r.status.nbytes < 512 * 1024  # numpy's own allocator below the threshold
    out = np.empty_like(U)
    assert np.array_equal(U, paper.covariance(Q, out=out)) and np.array_equal(U, r.covariance)
    U.fill(7.0)  # the caller's to write, and no other result's memory
    assert (U == 7.0).all() and np.array_equal(out, r.covariance)
    # A freed result's mapping serves the next result of its length (not zeroed again).
    address = U.ctypes.data
    del U
    assert paper.covariance(Q).ctypes.data == address
    del r
    # 60 calls of 24 MB of results each: without the cache's bound or the unmap the process
    # would grow by ~1.4 GB.
    before = rss_bytes()
    for _ in range(60):
        paper.uncertainty(Q)
    assert rss_bytes() - before < 64 << 20


def test_batch_isa_environment_caps_the_kernels_and_a_misspelt_one_stops_the_import(paper):
    """TRICEPT_BATCH_ISA: `baseline` runs the SSE2 kernels (x86-64), `avx2` at most AVX2 + FMA, the
    covariances of AVX2 and AVX-512 the same bits; any other value is an ImportError with its reason."""
    code = ("import sys, numpy as np, tricept; m = tricept.Machine.paper(); c, s = m.workspace_cube; "
            "Q = c + s * (np.random.default_rng(5).random((1001, 3)) - 0.5); "
            "sys.stdout.write(tricept.batch_architecture + ' ' + m.covariance(Q).tobytes().hex())")
    out = {}
    for value in ("baseline", "avx2", "avx512"):
        p = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, TRICEPT_BATCH_ISA=value),
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        out[value] = p.stdout.split(" ")
    assert out["baseline"][0] == "sse2"
    assert out["avx2"][0] in ("fma3+avx2", "sse2")
    assert out["avx512"][0] == tricept.batch_architecture or "TRICEPT_BATCH_ISA" in os.environ
    assert out["avx2"][1] == out["avx512"][1]
    p = subprocess.run([sys.executable, "-c", "import tricept"], env=dict(os.environ, TRICEPT_BATCH_ISA="avx1024"),
                       capture_output=True, text=True, timeout=120)
    assert p.returncode != 0
    assert "ImportError: environment TRICEPT_BATCH_ISA=avx1024: not one of baseline, sse2, avx2, avx512" in p.stderr


def test_a_string_or_a_list_of_strings_is_a_type_error_naming_the_argument(paper):
    """Issue 51: a string where an array belongs gave pybind11's "incompatible function arguments",
    naming neither the argument nor the shape expected."""
    for call, name in ((lambda: paper.uncertainty("abc"), "Q"), (lambda: paper.ik("0,0,700"), "Q"),
                       (lambda: paper.covariance(["a", "b", "c"]), "Q"), (lambda: paper.fk("700 700 700"), "rods"),
                       (lambda: paper.sensitivity([[1, 2, "x"]]), "Q")):
        with pytest.raises(TypeError, match=rf"^{name}: expected .* as numbers, an array of shape \(3,\) or \(N, 3\), got"):
            call()
    # Lists of numbers still pass, and a float64 array is not copied on the way in.
    assert paper.ik([2.0, 0.0, 685.0]).status == tricept.Status.ok
    Q = np.array([[2.0, 0.0, 685.0]])
    from tricept import _points
    assert _points(Q, "Q", "points") is Q
