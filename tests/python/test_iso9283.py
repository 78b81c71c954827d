"""tricept-unc iso9283 --evaluate against an independent implementation of ISO 9283's formulas
(numpy, written from the standard's clauses 7.2, 7.3 and 7.5, not from the C++), to 1e-12 mm (the
coordinates' ulp at 700 mm is 1.1e-13 mm: means summed in another order agree to a few); the
acceptance verdict's exit codes; bad measurement files refused in one line."""
import json
import subprocess

import numpy as np
import pytest

import tricept
from conftest import CLI, assert_same_document, run_cli

POSES = ["P1", "P2", "P3", "P4", "P5"]


def figures(x, c):
    """ISO 9283 7.2 and 7.3 for one pose: x (n, 3) measured [mm], c (3,) commanded."""
    mean = x.mean(axis=0)
    ap = mean - c
    l = np.sqrt(((x - mean) ** 2).sum(axis=1))
    s_l = np.sqrt(((l - l.mean()) ** 2).sum() / (len(l) - 1))
    return ap, np.sqrt((ap ** 2).sum()), l.mean() + 3 * s_l


def write_cycles(path, x):
    rows = ["pose,cycle,x,y,z"]
    for j in range(x.shape[1]):
        for k in range(5):
            rows.append(f"{POSES[k]},{j + 1},{x[k, j, 0]!r},{x[k, j, 1]!r},{x[k, j, 2]!r}")
    path.write_text("\n".join(rows) + "\n")


def test_evaluation_equals_an_independent_implementation(tmp_path):
    pred = run_cli("iso9283", "--cube", "config", "--machines", 20)
    c = np.array([p["commanded"] for p in pred["poses"]])
    rng = np.random.default_rng(9283)
    n = 30
    # A machine 3-8 um off at each pose, 1-2 um of anisotropic scatter.
    x = c[:, None, :] + rng.normal(0, 0.004, (5, 1, 3)) + rng.normal(0, 1, (5, n, 3)) * np.array([0.001, 0.0015, 0.002])
    meas = tmp_path / "cycles.csv"
    write_cycles(meas, x)
    doc = run_cli("iso9283", "--cube", "config", "--machines", 20, "--evaluate", meas)
    assert doc["cycles"] == n
    for k in range(5):
        ap, ap_p, rp = figures(x[k], c[k])
        m = doc["poses"][k]["measured"]
        assert m["AP"]["P"] == pytest.approx(ap_p, rel=0, abs=1e-12)
        assert [m["AP"][a] for a in "xyz"] == pytest.approx(list(ap), rel=0, abs=1e-12)
        assert m["RP"]["value"] == pytest.approx(rp, rel=0, abs=1e-12)
        lo, hi = m["AP"]["P_ci95"]
        assert lo <= ap_p <= hi
        lo, hi = m["RP"]["ci95"]
        assert lo <= rp <= hi
    # 7.5: distance accuracy and repeatability between P2 and P4, cycle by cycle.
    D = np.sqrt(((x[1] - x[3]) ** 2).sum(axis=1))
    Dc = np.sqrt(((c[1] - c[3]) ** 2).sum())
    d = doc["distance"]["measured"]
    assert d["AD"] == pytest.approx(D.mean() - Dc, rel=0, abs=1e-12)
    assert d["RD"] == pytest.approx(3 * D.std(ddof=1), rel=0, abs=1e-12)


def test_acceptance_verdict_and_bad_files(tmp_path):
    pred = run_cli("iso9283", "--cube", "config", "--machines", 20)
    c = np.array([p["commanded"] for p in pred["poses"]])
    rng = np.random.default_rng(1)
    x = c[:, None, :] + rng.normal(0, 0.001, (5, 10, 3))
    meas = tmp_path / "m.csv"
    write_cycles(meas, x)
    worst_ap = max(figures(x[k], c[k])[1] for k in range(5)) * 1e3
    ok = subprocess.run([CLI, "iso9283", "--cube", "config", "--machines", "20", "--evaluate", meas, "--spec-ap", str(worst_ap * 1.01)],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and "PASSED" in ok.stdout
    bad = subprocess.run([CLI, "iso9283", "--cube", "config", "--machines", "20", "--evaluate", meas, "--spec-ap", str(worst_ap * 0.99)],
                         capture_output=True, text=True)
    assert bad.returncode == 3 and "FAILED" in bad.stdout
    text = meas.read_text().splitlines()
    cases = {
        "P6,1,0,0,700": "'P6' is not one of P1-P5",
        "P1,1,0,0,nan": "not a",
        "P1,1,0,0,700": "given twice",
    }
    for row, message in cases.items():
        f = tmp_path / "bad.csv"
        f.write_text("\n".join(text + [row]) + "\n")
        p = subprocess.run([CLI, "iso9283", "--cube", "config", "--evaluate", f], capture_output=True, text=True)
        assert p.returncode == 2 and message in p.stderr and len(p.stderr.strip().splitlines()) == 1, (row, p.stderr)
    # A pose missing, and a single cycle.
    f = tmp_path / "missing.csv"
    f.write_text("\n".join(l for l in text if not l.startswith("P3")) + "\n")
    p = subprocess.run([CLI, "iso9283", "--cube", "config", "--evaluate", f], capture_output=True, text=True)
    assert p.returncode == 2 and "no measurements of pose P3" in p.stderr
    f.write_text("\n".join(text[:6]) + "\n")
    p = subprocess.run([CLI, "iso9283", "--cube", "config", "--evaluate", f], capture_output=True, text=True)
    assert p.returncode == 2 and "at least 2 are needed" in p.stderr


def test_a_calibrated_machine_is_predicted_more_accurate(tmp_path):
    from conftest import DATA
    full = str(DATA / "tricept-full.yaml")
    meas, cal = tmp_path / "meas.csv", tmp_path / "cal.yaml"
    subprocess.run([CLI, "simulate", "-c", full, "--truth", str(DATA / "tricept-full-deviated.yaml"), "--poses", "200", "--seed", "3",
                    "--out", str(meas)], check=True, capture_output=True)
    subprocess.run([CLI, "calibrate", str(meas), "-c", full, "--out", str(cal)], check=True, capture_output=True)
    nominal = run_cli("iso9283", "-c", full, "--cube", "config", "--machines", 400)
    calibrated = run_cli("iso9283", "-c", cal, "--cube", "config", "--machines", 400)
    for a, b in zip(nominal["poses"], calibrated["poses"]):
        # What is still unknown of a calibrated machine: its AP is a fraction of an uncalibrated one's.
        assert b["predicted"]["AP"]["P"]["median"] < 0.5 * a["predicted"]["AP"]["P"]["median"]
        assert a["predicted"]["RP"]["high"] == 0.0  # no repeatability inputs in these configs


def test_python_iso9283_is_the_command_lines_document(tmp_path):
    """Machine.iso9283 goes through the same application function: the prediction's document and
    the evaluation's (a failed verdict included: exit 3 on the command line, a document in Python)
    equal the command line's to the bit."""
    from conftest import DATA, assert_same_document
    import tricept
    m = tricept.Machine.from_yaml(DATA / "tricept-paper.yaml")
    cli = run_cli("iso9283", "-c", DATA / "tricept-paper.yaml", "--machines", 40, "--cycles", 10, "--seed", 3)
    py = m.iso9283(machines=40, cycles=10, seed=3)
    assert_same_document(py, cli, skip=("config",))
    c = np.array([p["commanded"] for p in cli["poses"]])
    rng = np.random.default_rng(1)
    x = c[:, None, :] + rng.normal(0, 0.003, (5, 12, 3))
    meas = tmp_path / "cycles.csv"
    write_cycles(meas, x)
    cli = run_cli("iso9283", "-c", DATA / "tricept-paper.yaml", "--machines", 40, "--cycles", 10, "--evaluate", meas,
                  "--spec-rp", 1, check_codes=(3,))
    py = m.iso9283(machines=40, cycles=10, evaluate=meas, spec_rp_um=1)
    assert_same_document(py, cli, skip=("config",))
    with pytest.raises(ValueError):
        m.iso9283(cycles=1)


def test_simulate_iso9283_measures_the_true_machine(tmp_path):
    """simulate --iso9283 of a known machine: without per-move inputs and with a 1e-9 mm
    instrument, every cycle is the true machine's FK of the nominal IK of the test pose (computed
    here with the Python module), so AP is that deviation (to the file's 1e-9 mm) and RP is ~0;
    with per-move inputs, the mean RP of 30 simulated tests agrees with iso9283's predicted mean
    within 3 standard errors (two independent paths: simulate's loop and the prediction's)."""
    from conftest import DATA
    import tricept
    full, deviated = DATA / "tricept-full.yaml", DATA / "tricept-full-deviated.yaml"
    out = tmp_path / "cycles.csv"
    subprocess.run([CLI, "simulate", "-c", full, "--truth", deviated, "--iso9283", "--cycles", "5", "--noise", "1e-9",
                    "-o", out], check=True)
    rows = [l.split(",") for l in out.read_text().splitlines() if l and not l.startswith("#")][1:]
    assert len(rows) == 25 and [r[0] for r in rows[:5]] == POSES
    pred = run_cli("iso9283", "-c", full, "--machines", 20)
    c = np.array([p["commanded"] for p in pred["poses"]])
    nominal, truth = tricept.Machine.from_yaml(full), tricept.Machine.from_yaml(deviated)
    reached = truth.fk(nominal.ik(c).commanded).point
    x = np.array([[float(v) for v in r[2:5]] for r in rows]).reshape(5, 5, 3).transpose(1, 0, 2)  # (pose, cycle, 3)
    for k in range(5):
        ap, ap_p, rp = figures(x[k], c[k])
        assert np.abs(ap - (reached[k] - c[k])).max() <= 1e-8
        assert 5e-3 < ap_p  # the deviated machine is some um off
        assert rp <= 1e-7
    ex = DATA.parent / "examples" / "iso9283" / "tricept-repeatability.yaml"
    pred = run_cli("iso9283", "-c", ex, "--machines", 400)
    rp = []
    for seed in range(1, 31):
        subprocess.run([CLI, "simulate", "-c", ex, "--truth", ex, "--iso9283", "--noise", "1e-9", "--seed", str(seed), "-o", out],
                       check=True)
        rows = [l.split(",") for l in out.read_text().splitlines() if l and not l.startswith("#")][1:]
        x = np.array([[float(v) for v in r[2:5]] for r in rows]).reshape(30, 5, 3).transpose(1, 0, 2)
        rp.append([figures(x[k], x[k].mean(axis=0))[2] for k in range(5)])  # RP does not use the commanded
    rp = np.array(rp)
    for k in range(5):
        p = pred["poses"][k]["predicted"]["RP"]
        se = (p["high"] - p["low"]) / (2 * 1.96) / np.sqrt(len(rp))
        print("RP of P%d: simulated mean %.6f mm, predicted %.6f mm, standard error %.2g mm" % (k + 1, rp[:, k].mean(), p["mean"], se))
        assert abs(rp[:, k].mean() - p["mean"]) <= 3 * se, (k, rp[:, k].mean(), p["mean"], se)


def test_simulate_iso9283_refuses_other_modes():
    for extra, message in ((["--poses", "10"], "--iso9283: the test's poses only"), (["--outliers", "0.1"], "--iso9283: the test's poses only"),
                           (["--registration", "0,0,0,1,2,3"], "--registration needs --frame instrument")):
        p = subprocess.run([CLI, "simulate", "--truth", str(__import__("conftest").DATA / "tricept-full.yaml"), "--iso9283", *extra],
                           capture_output=True, text=True)
        assert p.returncode == 2 and p.stderr.count("\n") == 1 and message in p.stderr, p.stderr


def test_cycles_in_the_instrument_frame(tmp_path):
    """Cycles measured in an instrument's frame (simulate --iso9283 --frame instrument with a
    registration) and evaluated with that registration give the machine-frame figures (the same
    seed: the same points, moved and moved back, to the file's 1e-9 mm); without --registration,
    or with one but no --frame instrument, the command refuses in one line."""
    from conftest import DATA
    full, deviated = DATA / "tricept-full.yaml", DATA / "tricept-full-deviated.yaml"
    reg = "0.01,-0.02,0.3,150,-20,5"
    machine, instrument = tmp_path / "m.csv", tmp_path / "i.csv"
    for frame, out in (("machine", machine), ("instrument", instrument)):
        extra = ["--registration", reg] if frame == "instrument" else []
        subprocess.run([CLI, "simulate", "-c", full, "--truth", deviated, "--iso9283", "--cycles", "8", "--frame", frame, *extra,
                        "-o", out], check=True)
    assert machine.read_text().splitlines()[2] != instrument.read_text().splitlines()[2]
    a = run_cli("iso9283", "-c", full, "--machines", 20, "--evaluate", machine)
    b = run_cli("iso9283", "-c", full, "--machines", 20, "--evaluate", instrument, "--frame", "instrument", "--registration", reg)
    assert b["frame"] == {"measured_in": "instrument", "registration": reg}
    for pa, pb in zip(a["poses"], b["poses"]):
        assert pb["measured"]["AP"]["P"] == pytest.approx(pa["measured"]["AP"]["P"], rel=0, abs=3e-9)
        assert pb["measured"]["RP"]["value"] == pytest.approx(pa["measured"]["RP"]["value"], rel=0, abs=1e-8)
    for extra, message in ((["--frame", "instrument"], "needs --registration"), (["--registration", reg], "needs --frame instrument")):
        p = subprocess.run([CLI, "iso9283", "-c", str(full), "--evaluate", str(instrument), *extra], capture_output=True, text=True)
        assert p.returncode == 2 and p.stderr.count("\n") == 1 and message in p.stderr, p.stderr
    # Python gives the registration as numbers: the same figures; a NaN in it is refused.
    m = tricept.Machine.from_yaml(full)
    py = m.iso9283(machines=20, evaluate=instrument, frame="instrument", registration=(0.01, -0.02, 0.3, 150, -20, 5))
    assert_same_document(py, b, skip=("seconds",))
    with pytest.raises(ValueError, match=r"^iso9283: registration: 0.01,nan,0.3,150,-20,5 is not finite$"):
        m.iso9283(machines=20, evaluate=instrument, frame="instrument", registration=(0.01, np.nan, 0.3, 150, -20, 5))
    with pytest.raises(TypeError, match=r"^registration: expected wx, wy, wz \[rad\], tx, ty, tz \[mm\], 6 numbers, got 3$"):
        m.iso9283(machines=20, evaluate=instrument, frame="instrument", registration=(0.01, 0.3, 150))


def _rows(path):
    lines = [l for l in path.read_text().splitlines() if l and not l.startswith("#")]
    return lines[0].split(","), [l.split(",") for l in lines[1:]]


def test_cycles_not_of_this_test_are_refused_with_the_likely_cause(tmp_path):
    """Issue 51: cycles measured on another plane or cube, in metres or in an instrument's frame
    were judged as this test's (AP_P of 17-852 mm, "FAILED"). Each is refused in one line (exit 2)
    with its likely cause; --unit reads metres, and the file's commanded points (cx, cy, cz) make
    the test its own poses, on any cube."""
    from conftest import DATA
    full, deviated = str(DATA / "tricept-full.yaml"), str(DATA / "tricept-full-deviated.yaml")

    def simulate(out, *extra):
        subprocess.run([CLI, "simulate", "-c", full, "--truth", deviated, "--iso9283", "--cycles", "6", *extra, "-o", str(out)],
                       check=True, capture_output=True)
        return out

    def evaluate(meas, *extra):
        return subprocess.run([CLI, "iso9283", "-c", full, "--machines", "50", "--json", "--evaluate", str(meas), *extra],
                              capture_output=True, text=True)

    plane1 = simulate(tmp_path / "p1.csv")
    ok = evaluate(plane1)
    assert ok.returncode == 0, ok.stderr
    reference = json.loads(ok.stdout)
    cases = [
        (simulate(tmp_path / "p2.csv", "--plane", "2"), [], "measured at the poses of plane 2 of the largest cube? (--cube largest --plane 2"),
        (simulate(tmp_path / "cfg.csv", "--cube", "config"), [], "measured at the poses of plane 1 of the config cube? (--cube config --plane 1"),
        (simulate(tmp_path / "inst.csv", "--frame", "instrument", "--registration", "0.01,-0.02,0.3,150,-20,5"), [],
         "measured in the instrument's frame? (--frame instrument --registration"),
    ]
    # The first file in metres.
    header, rows = _rows(plane1)
    metres = tmp_path / "m.csv"
    metres.write_text(",".join(header) + "\n" + "".join(",".join(r[:2] + [repr(float(v) / 1000) for v in r[2:5]]) + "\n" for r in rows))
    cases.append((metres, [], "the cycles in m? (--unit m)"))
    for meas, extra, cause in cases:
        p = evaluate(meas, *extra)
        assert p.returncode == 2 and p.stdout == "" and p.stderr.count("\n") == 1, (meas, p.stderr)
        assert "cycles lie on average" in p.stderr and "beyond the" in p.stderr and cause in p.stderr, (meas, p.stderr)
    # --unit m: the same figures as the file in mm (to the rounding of the division).
    m = evaluate(metres, "--unit", "m")
    assert m.returncode == 0, m.stderr
    doc = json.loads(m.stdout)
    assert doc["measurements_unit"] == "m"
    for a, b in zip(doc["poses"], reference["poses"]):
        assert a["measured"]["AP"]["P"] == pytest.approx(b["measured"]["AP"]["P"], rel=0, abs=1e-9)
        assert a["measured"]["RP"]["value"] == pytest.approx(b["measured"]["RP"]["value"], rel=0, abs=1e-9)
    # The commanded points in the file: plane 2's cycles are evaluated at their own poses, as
    # --plane 2 evaluates them.
    plane2 = tmp_path / "p2.csv"
    on_plane2 = json.loads(evaluate(plane2, "--plane", "2").stdout)
    c = {p["name"]: p["commanded"] for p in on_plane2["poses"]}
    header, rows = _rows(plane2)
    own = tmp_path / "own.csv"
    own.write_text(",".join(header + ["cx", "cy", "cz"]) + "\n" + "".join(",".join(r + [repr(v) for v in c[r[0]]]) + "\n" for r in rows))
    p = evaluate(own)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert doc["poses_from"] == "the measurements' commanded points (cx, cy, cz)"
    for a, b in zip(doc["poses"], on_plane2["poses"]):
        assert a["commanded"] == b["commanded"]
        assert a["measured"]["AP"]["P"] == b["measured"]["AP"]["P"]
        assert a["predicted"]["AP"]["P"]["median"] == b["predicted"]["AP"]["P"]["median"]
    # A pose commanded at two points, and a missing column: one line, exit 2.
    bad = own.read_text().splitlines()
    bad[2] = ",".join(bad[2].split(",")[:-1] + ["700"])
    (tmp_path / "two.csv").write_text("\n".join(bad) + "\n")
    p = evaluate(tmp_path / "two.csv")
    assert p.returncode == 2 and "one point a pose" in p.stderr and p.stderr.count("\n") == 1, p.stderr
    (tmp_path / "cxcy.csv").write_text("\n".join(",".join(l.split(",")[:-1]) for l in own.read_text().splitlines()) + "\n")
    p = evaluate(tmp_path / "cxcy.csv")
    assert p.returncode == 2 and "need all three columns cx, cy, cz (missing cz)" in p.stderr, p.stderr
