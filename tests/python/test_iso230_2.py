"""tricept-unc iso230-2 --evaluate against an independent implementation of ISO 230-2:2014's
formulas (numpy, written from the standard's definitions 3.11-3.26, not from the C++), to 1e-12 mm;
the prediction's document (R and B exactly 0 without per-move inputs, the thread count without
effect, Python's document the command line's); bad measurement files refused in one line, exit 2."""
import subprocess

import numpy as np
import pytest

from conftest import CLI, DATA, run_cli


def figures(up, down):
    """ISO 230-2 from deviations up, down: (m targets, n cycles) [mm]."""
    mu, md = up.mean(axis=1), down.mean(axis=1)
    su, sd = up.std(axis=1, ddof=1), down.std(axis=1, ddof=1)
    mean, B = (mu + md) / 2, mu - md
    Ri = np.maximum.reduce([2 * su + 2 * sd + np.abs(B), 4 * su, 4 * sd])
    both_hi, both_lo = np.maximum(mu + 2 * su, md + 2 * sd), np.minimum(mu - 2 * su, md - 2 * sd)
    return {"E_up": np.ptp(mu), "E_down": np.ptp(md), "E": max(mu.max(), md.max()) - min(mu.min(), md.min()),
            "M": np.ptp(mean), "R_up": (4 * su).max(), "R_down": (4 * sd).max(), "R": Ri.max(), "B": np.abs(B).max(),
            "B_mean": B.mean(), "A_up": (mu + 2 * su).max() - (mu - 2 * su).min(),
            "A_down": (md + 2 * sd).max() - (md - 2 * sd).min(), "A": both_hi.max() - both_lo.min()}


def write(path, up, down, order=1):
    rows = ["target,cycle,direction,deviation"]
    m, n = up.shape
    for j in range(n):
        for i in range(m)[::order]:
            rows.append(f"{i + 1},{j + 1},+,{up[i, j]!r}")
        for i in reversed(range(m)):
            rows.append(f"{i + 1},{j + 1},-,{down[i, j]!r}")
    path.write_text("\n".join(rows) + "\n")


def test_evaluation_equals_an_independent_implementation(tmp_path):
    rng = np.random.default_rng(2302)
    m, n = 7, 5
    # A machine 2-6 um off along the line, 1 um of scatter, a 1.5 um reversal.
    sys_dev = rng.normal(0, 0.004, (m, 1))
    up = sys_dev + 0.00075 + rng.normal(0, 0.001, (m, n))
    down = sys_dev - 0.00075 + rng.normal(0, 0.001, (m, n))
    meas = tmp_path / "dev.csv"
    write(meas, up, down)
    doc = run_cli("iso230-2", "--evaluate", meas)
    assert doc["targets"] == m and doc["cycles"] == n
    ref = figures(up, down)
    for k, v in ref.items():
        assert doc["measured"][k] == pytest.approx(v, rel=0, abs=1e-12), k
    for i, t in enumerate(doc["measured"]["targets"]):
        assert t["mean_up"] == pytest.approx(up[i].mean(), rel=0, abs=1e-12)
        assert t["s_down"] == pytest.approx(down[i].std(ddof=1), rel=0, abs=1e-12)
    # The rows' order does not matter.
    write(meas, up, down, order=-1)
    assert run_cli("iso230-2", "--evaluate", meas)["measured"] == doc["measured"]


def test_evaluation_text_keeps_the_digits_of_nm_deviations(tmp_path):
    """Issue 51: the text printed 4 decimals of um, so a test at the nm level showed 2-3 digits
    (E 0.0012 for 1.2345 nm). 5 significant digits: the figures to 1e-4 relative."""
    rng = np.random.default_rng(7)
    up = rng.normal(0, 1e-6, (5, 5)) + 2e-7
    down = rng.normal(0, 1e-6, (5, 5)) - 2e-7
    meas = tmp_path / "nm.csv"
    write(meas, up, down)
    text = subprocess.run([CLI, "iso230-2", "--evaluate", str(meas)], capture_output=True, text=True, check=True).stdout
    line = next(l for l in text.splitlines() if l.startswith("E up "))
    printed = dict(p.strip().rsplit(" ", 1) for p in line[:-3].split(","))
    ref = figures(up, down)
    for name, key in (("E up", "E_up"), ("E", "E"), ("R", "R"), ("A", "A"), ("B mean", "B_mean")):
        assert float(printed[name]) == pytest.approx(1e3 * ref[key], rel=1e-4), (name, printed[name], 1e3 * ref[key])


def test_prediction_document(tmp_path):
    paper = run_cli("iso230-2", "--machines", 30, "--axis", "z")
    assert paper["standard"].startswith("ISO 230-2:2014")
    assert paper["per_move_inputs"] == 0 and paper["direction_dependent_inputs"] is False
    p = paper["predicted"]
    assert p["R"]["high"] == 0.0 and p["B"]["high"] == 0.0  # every approach the same point
    assert p["E"]["mean"] > 1e-4 and p["A"]["mean"] == p["E"]["mean"]
    assert [t["position"][2] for t in paper["targets"]] == pytest.approx(
        np.linspace(-0.5, 0.5, 5) * paper["length"] + paper["through"][2], abs=1e-12)
    ex = DATA.parent / "examples" / "iso9283" / "tricept-repeatability.yaml"
    a = run_cli("iso230-2", "-c", ex, "--machines", 60, "--threads", 1, "--through", "2,0,685", "--length", 120)
    b = run_cli("iso230-2", "-c", ex, "--machines", 60, "--threads", 2, "--through", "2,0,685", "--length", 120)
    assert a == b
    assert a["length"] == 120 and a["through"] == [2, 0, 685] and "cube" not in a
    assert 1e-3 < a["predicted"]["R"]["mean"] < 2e-2
    import tricept
    # Python reaches it through the same application function.
    py = tricept.Machine.from_yaml(ex).iso230_2(machines=60, threads=1, through=(2, 0, 685), length=120)
    from conftest import assert_same_document
    assert_same_document(py, a, skip=("config",))


@pytest.mark.parametrize("rows, message", [
    (["1,1,+,0.001", "1,2,+,0.002", "1,1,-,0.001", "1,2,-,0.0"], "at least 2 are needed"),
    (["1,1,+,0.001", "1,1,-,0.001", "2,1,+,0.0", "2,1,-,0.0"], "at least 2 are needed"),
    (["1,1,+,0.001", "1,2,+,0.002", "1,1,-,0.001", "1,2,-,0.0", "3,1,+,0", "3,2,+,0", "3,1,-,0", "3,2,-,0"], "target 2 is missing"),
    (["1,1,x,0.001"], "is not + or -"),
    (["1,1,+,nan"], "not a finite number"),
    (["1,1,+,0.001", "1,1,+,0.002"], "given twice"),
    (["1,1,+,0", "1,2,+,0", "2,1,+,0", "2,2,+,0", "1,1,-,0", "1,2,-,0"], "no approach in the negative direction"),
])
def test_bad_measurements(tmp_path, rows, message):
    meas = tmp_path / "bad.csv"
    meas.write_text("target,cycle,direction,deviation\n" + "\n".join(rows) + "\n")
    p = subprocess.run([CLI, "iso230-2", "--evaluate", str(meas)], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and message in p.stderr, p.stderr
