"""The analyses through the module equal the command line's JSON documents to the bit."""
import json
import re
import os
import subprocess

import numpy as np
import pytest

import tricept
from conftest import CLI, DATA, PAPER, assert_same_document, run_cli

Q = [2.0, -31.5, 701.25]
FULL = str(DATA / "tricept-full.yaml")

# (method of Machine, its arguments, the command line's arguments)
PAPER_CASES = [
    ("point", dict(Q=Q), ["point", *Q]),
    ("point", dict(Q=Q, probability=0.99, ellipsoid_probability=0.9),
     ["point", *Q, "--coverage-probability", 0.99, "--ellipsoid-probability", 0.9]),
    ("sweep", dict(grid=10, samples=8), ["sweep", "--grid", 10, "--samples", 8]),
    ("sweep", dict(method="base", grid=6), ["sweep", "--method", "base", "--grid", 6]),
    ("cube", dict(), ["cube"]),
    ("cube", dict(check=True), ["cube", "--check"]),
    ("mc", dict(Q=Q, trials=20000, seed=7), ["mc", *Q, "--trials", 20000, "--seed", 7]),
    ("mc", dict(cube=True, trials=2000, probability=0.9), ["mc", "--cube", "--trials", 2000, "-p", 0.9]),
    ("budget", dict(Q=Q), ["budget", *Q]),
    ("budget", dict(cube=True, grid=3), ["budget", "--cube", "--grid", 3]),
    ("budget", dict(Q=Q, tighten={"rods": 0.004, "R": 0.005}), ["budget", *Q, "--tighten", "rods=0.004,R=0.005"]),
    ("certify", dict(tol=0.05), ["certify", "--tol", 0.05]),
    ("sweep", dict(grid=8, spec_um=13, coverage_factor=2), ["sweep", "--grid", 8, "--spec-um", 13]),
    ("certify", dict(tol=0.05, spec_um=12.0, coverage_factor=1.5), ["certify", "--tol", 0.05, "--spec-um", 12.0, "-k", 1.5]),
    ("plan", dict(poses=8, candidates=150, random_plans=2), ["plan", "--poses", 8, "--candidates", 150, "--random-plans", 2]),
    # The paper's inputs in the instrument frame: 7 poses at the default 2 um know none of them
    # better than their prior (plan refuses that plan); at 0.5 um, three.
    ("plan", dict(poses=7, candidates=120, criterion="A", frame="instrument", random_plans=0, sigma=0.0005),
     ["plan", "--poses", 7, "--candidates", 120, "--criterion", "A", "--frame", "instrument", "--random-plans", 0, "--sigma", 0.0005]),
]


@pytest.mark.parametrize("method,kwargs,args", PAPER_CASES, ids=lambda x: str(x)[:40])
def test_paper_documents_equal_the_cli(paper, method, kwargs, args):
    # certify's timing is the only field that differs between two runs.
    skip = ("seconds", "boxes_per_second", "seconds_per_evaluation")
    assert_same_document(getattr(paper, method)(**kwargs), run_cli(*args), skip=skip)


FULL_CASES = [
    ("point", dict(Q=Q), ["point", *Q]),
    ("sweep", dict(grid=5, samples=6), ["sweep", "--grid", 5, "--samples", 6]),
    ("mc", dict(Q=Q, trials=5000), ["mc", *Q, "--trials", 5000]),
    ("budget", dict(Q=Q), ["budget", *Q]),
]


@pytest.mark.parametrize("method,kwargs,args", FULL_CASES, ids=lambda x: str(x)[:40])
def test_full_model_documents_equal_the_cli(full, method, kwargs, args):
    assert_same_document(getattr(full, method)(**kwargs), run_cli(*args, "--config", FULL))


def test_calibration_equals_the_cli(full, tmp_path):
    meas = tmp_path / "meas.csv"
    subprocess.run([CLI, "simulate", "--config", FULL, "--truth", str(DATA / "tricept-full-deviated.yaml"), "--poses", "40",
                    "--seed", "3", "--out", str(meas)], check=True, capture_output=True)
    out_py, out_cli = tmp_path / "py.yaml", tmp_path / "cli.yaml"
    doc = full.calibrate(meas, prior=True, out=out_py)
    cli = run_cli("calibrate", meas, "--prior", "--config", FULL, "--out", out_cli)
    assert doc["status"] == "ok" and doc["parameters"]
    assert_same_document(doc, cli, skip=("seconds", "out"))
    # The calibrated configs differ only in the file names of their header comment.
    strip = lambda p: [l for l in p.read_text().splitlines() if not l.startswith("#")]
    assert strip(out_py) == strip(out_cli)
    # The calibrated machine loads, and its inverse kinematics commands other lengths.
    m = tricept.Machine.from_yaml(out_py)
    r = m.ik([0.0, 0.0, 700.0])
    assert r.status == tricept.Status.ok and not np.array_equal(r.rods, r.commanded)


def test_calibration_checks_holdout_and_validate_equal_the_cli(full, tmp_path):
    """A fit that fails its checks raises (nothing written) unless force; holdout and validate are
    the command line's documents."""
    truth = tmp_path / "long-tool.yaml"
    truth.write_text((DATA / "tricept-full-deviated.yaml").read_text().replace("tool: [0.003, -0.002, 100.004]",
                                                                               "tool: [0.003, -0.002, 100.204]"))
    meas, good = tmp_path / "meas.csv", tmp_path / "good.csv"
    for t, f, seed in ((truth, meas, "3"), (DATA / "tricept-full-deviated.yaml", good, "4")):
        subprocess.run([CLI, "simulate", "--config", FULL, "--truth", str(t), "--poses", "60", "--seed", seed, "--out", str(f)],
                       check=True, capture_output=True)
    out = tmp_path / "cal.yaml"
    with pytest.raises(ValueError, match=r"^calibrate: not written to .*beyond 5 standard deviations.*force=True writes it anyway$"):
        full.calibrate(meas, out=out)
    assert not out.exists()
    doc = full.calibrate(meas, out=out, force=True)
    assert doc["checks"]["forced"] and out.read_text().startswith("# FORCED: ")
    out.unlink()
    doc = full.calibrate(good, out=out, holdout=0.2)
    cli = run_cli("calibrate", good, "--config", FULL, "--holdout", 0.2, "--out", tmp_path / "cli.yaml")
    assert doc["holdout"]["held_out"] == 12 and doc["holdout"]["validation"]["verdict"] == "holds"
    assert_same_document(doc, cli, skip=("seconds", "out"))
    v = tricept.validate(out, meas)
    assert v["validation"]["verdict"] == "understated"
    assert_same_document(v, run_cli("validate", out, meas, check_codes=(3,)), skip=("calibration",))
    # The verdicts as attributes: the command line's exit code 3 is FAILED.
    assert (v.exit_code, v.passed, v.verdict) == (3, False, "FAILED")
    held = tricept.validate(out, good)
    assert (held.exit_code, held.passed, held.verdict) == (0, True, "passed") and held.validation.verdict == "holds"
    with pytest.warns(tricept.TriceptWarning, match="chi-square"):
        failed = full.calibrate(meas)  # not written anywhere: a result (exit code 0, as the command line's), FAILED
    assert (failed.exit_code, failed.passed, failed.verdict, failed.checks.passed) == (0, False, "FAILED", False)
    assert (doc.exit_code, doc.verdict, doc.checks.passed) == (0, "passed", True)


def test_calibration_with_a_tracker_equals_the_cli(full, tmp_path):
    tracker = ["--tracker", "2500,-1500,400", "--tracker-range", "10,0.3", "--tracker-transverse", "15,6"]
    meas = tmp_path / "meas.csv"
    sim = subprocess.run([CLI, "simulate", "--config", FULL, "--truth", str(DATA / "tricept-full-deviated.yaml"), "--poses", "60",
                          "--seed", "4", *tracker], check=True, capture_output=True, text=True).stdout
    # Without its covariance columns: the model stands in for them.
    rows = [",".join(l.split(",")[:7]) for l in sim.splitlines() if not l.startswith("#")]
    meas.write_text("\n".join(rows) + "\n")
    # The tracker as numbers (the options' typed values), and as the command line's text.
    doc = full.calibrate(meas, tracker=(2500, -1500, 400), tracker_range=np.array([10, 0.3]), tracker_transverse=[15, 6])
    cli = run_cli("calibrate", meas, "--config", FULL, *tracker)
    assert doc["status"] == "ok" and doc["fit"]["chi2_passed"]
    assert_same_document(doc, cli, skip=("seconds",))
    text = full.calibrate(meas, tracker="2500,-1500,400", tracker_range="10,0.3", tracker_transverse="15,6")
    assert_same_document(text, doc, skip=("seconds",))
    with pytest.raises(TypeError, match=r"^tracker: expected the station X, Y, Z \[mm\], 3 numbers, got 2$"):
        full.calibrate(meas, tracker=(2500, -1500), tracker_range=(10, 0.3), tracker_transverse=(15, 6))
    with pytest.raises(ValueError, match=r"^calibrate: tracker: the station X,Y,Z is not finite$"):
        full.calibrate(meas, tracker=(2500, np.nan, 400), tracker_range=(10, 0.3), tracker_transverse=(15, 6))
    with pytest.raises(ValueError, match=r"tracker_range: A must be positive and B not negative \(at most 1e6\), got '10,nan'"):
        full.calibrate(meas, tracker=(2500, -1500, 400), tracker_range=(10, np.nan), tracker_transverse=(15, 6))
    with pytest.raises(ValueError, match=r"tracker needs tracker_range"):
        full.calibrate(meas, tracker="2500,-1500,400", tracker_transverse="15,6")


def test_a_failed_analysis_raises_the_cli_message(paper, full):
    with pytest.raises(tricept.KinematicsError, match=r"^point: \(0, 0, 2000\) mm: rod out of stroke"):
        paper.point([0, 0, 2000])
    with pytest.raises(ValueError, match=r"^grid: Value 1000 not in range \[2, 400\]$"):
        paper.sweep(grid=1000)
    with pytest.raises(ValueError, match=r"^tol: "):
        paper.certify(tol=-1)
    with pytest.raises(ValueError, match=r"^/nonexistent/meas.csv: cannot open the file$"):
        full.calibrate("/nonexistent/meas.csv")
    with pytest.raises(ValueError, match="one point"):
        paper.point([1, 2])
    with pytest.raises(ValueError, match="either Q or cube"):
        paper.mc([0, 0, 700], cube=True)
    # The command line's message for the same input.
    p = subprocess.run([CLI, "sweep", "--grid", "1000"], capture_output=True, text=True)
    assert p.returncode == 2 and "--grid: Value 1000 not in range [2, 400]" in p.stderr


def test_configs_load_from_files_and_dicts(paper, tmp_path):
    # numpy scalars and arrays are config values too.
    d = dict(PAPER, machine=dict(PAPER["machine"], platform_radius=np.float64(140.0), rod_length=np.array([568.0, 858.0])))
    m = tricept.Machine.from_dict(d)
    assert m.source == "<dict>" and m.inputs == ["A0", "A1", "A-1", "r", "R"] and m.closed_form
    assert np.array_equal(m.input_covariance, paper.input_covariance)
    doc, ref = m.sweep(grid=6), paper.sweep(grid=6)
    assert_same_document(doc, ref, skip=("config",))
    geometry = m.geometry
    assert geometry["base_joints"].shape == (3, 3) and geometry["stroke"] == (568.0, 858.0)
    assert np.allclose(np.linalg.norm(geometry["base_joints"], axis=1), 330.0, rtol=0, atol=1e-12)
    centre, side = m.workspace_cube
    assert np.array_equal(centre, [2.0, 0.0, 685.0]) and side == 158.6
    # Errors name the key, as the command line's do.
    bad = dict(d, machine=dict(d["machine"], base_radius=-1.0))
    with pytest.raises(ValueError, match=r"^config error: <dict>:1: machine.base_radius: must be positive"):
        tricept.Machine.from_dict(bad)
    with pytest.raises(ValueError, match="cannot"):
        tricept.Machine.from_yaml(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="expected a dict"):
        tricept.Machine.from_dict([1, 2])
    y = tmp_path / "m.yaml"
    y.write_text((DATA / "tricept-paper.yaml").read_text())
    assert tricept.Machine.from_yaml(y).source == str(y)


def test_the_comparison_sees_a_difference(paper):
    # Another seed changes the Monte Carlo numbers: the comparison must fail (it is not vacuous).
    with pytest.raises(AssertionError):
        assert_same_document(paper.mc(Q, trials=2000, seed=1), run_cli("mc", *Q, "--trials", 2000, "--seed", 2))
    with pytest.raises(AssertionError):
        assert_same_document(paper.point(Q, k=2.0), run_cli("point", *Q, "-k", 3))


def test_every_option_is_checked_without_the_command_line(paper):
    # The application layer refuses what the command line's validators refuse, in the same words,
    # from the same bounds (app/analyses.hpp): a caller that skips the parser gets no less checking.
    cases = [
        (lambda: paper.sweep(method="fast"), r"^--method: fast not in \{direct,base,both,auto\}$", ["sweep", "--method", "fast"]),
        (lambda: paper.sweep(samples=1), r"^--samples: Value 1 not in range \[2, 1024\]$", ["sweep", "--samples", 1]),
        (lambda: paper.mc(Q, trials=1), r"^--trials: Value 1 not in range \[2, 1e\+08\]$", ["mc", *Q, "--trials", 1]),
        (lambda: paper.mc(Q, probability=0.3), r"^--probability: Value 0.3 not in range \[0.5, 0.9999\]$",
         ["mc", *Q, "--probability", 0.3]),
        (lambda: paper.budget(cube=True, grid=500), r"^--grid: Value 500 not in range \[2, 101\]$",
         ["budget", "--cube", "--grid", 500]),
        (lambda: paper.cube(certify=True, certify_tol=1e-9), r"^--certify-tol: Value 1e-09 not in range \[1e-06, 1000\]$",
         ["cube", "--certify", "--certify-tol", 1e-9]),
        (lambda: paper.plan(poses=0), r"^--poses: Value 0 not in range \[1, 1e\+05\]$", ["plan", "--poses", 0]),
        (lambda: paper.plan(poses=5, frame="tracker"), r"^frame: tracker not in \{machine,instrument\}$",
         ["plan", "--poses", 5, "--frame", "tracker"]),
        (lambda: paper.point([np.nan, 0, 700]), r"^point: X 'nan' is not a finite number$", None),
        (lambda: paper.point(Q, k=-1), r"^--coverage-factor: Value -1 not in range \[0.1, 10\]$",
         ["point", "--coverage-factor", -1, "--", *Q]),
    ]
    for call, message, args in cases:
        # Python's message names the method's argument where the command line's names its flag
        # (the flag's name, or the argument of another name: -k for k, --certify-tol for certify_tol).
        flag = re.match(r"\^(--[a-z-]+):", message)
        python_name = {"--coverage-factor": "k", "--certify-tol": "certify_tol"}.get(flag[1], flag[1][2:].replace("-", "_")) if flag else None
        with pytest.raises(ValueError, match=message if flag is None else "^" + python_name + message[len(flag[0]) - 1:]):
            call()
        if args is not None:
            p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
            assert p.returncode == 2, args
            # The same words, with the command line's pointer to --help.
            expected = message.strip("^$").replace("\\", "")
            assert expected in p.stderr, (args, p.stderr)


def test_report_through_the_application_layer(paper, tmp_path):
    page = tmp_path / "r.html"
    assert paper.report(page, mc_trials=1000) == str(page)
    html = page.read_text()
    cli_page = tmp_path / "cli.html"
    subprocess.run([CLI, "report", "--out", str(cli_page), "--mc-trials", "1000"], check=True, capture_output=True)
    # The same page but for the provenance's date and how it was asked for.
    import re
    clean = lambda t: re.sub(r"<tr><td>(date|command)</td><td>.*?</td></tr>", "", t)
    assert clean(html) == clean(cli_page.read_text())
    assert "Python: tricept.Machine(" in html
    with pytest.raises(ValueError, match=r"^mc_trials: Value 20000000 not in range"):
        paper.report(tmp_path / "x.html", mc_trials=20_000_000)
    assert not (tmp_path / "x.html").exists()


def test_design_through_the_application_layer(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text("""base: paper
parameters:
  machine.base_radius: [300, 360]
  inputs.rods.tolerance: [0.002, 0.010]
constraints:
  cube: {center: [2, 0, 685], side: 100}
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 8, sampling: sobol, population: 8, generations: 2, seed: 3}
""")
    doc = tricept.design(spec, tmp_path / "py", threads=2)
    cli = run_cli("design", spec, "--out", tmp_path / "cli", "--threads", 2)
    assert doc["front"] and len(doc["front"]) == len(cli["front"])
    assert [d["id"] for d in doc["front"]] == [d["id"] for d in cli["front"]]
    assert_same_document(doc["front"], cli["front"], skip=("config", "seconds"))
    assert (tmp_path / "py" / "front.svg").exists()


def test_compensate_through_the_application_layer(tmp_path):
    meas, cal = tmp_path / "meas.csv", tmp_path / "cal.yaml"
    subprocess.run([CLI, "simulate", "--config", FULL, "--truth", str(DATA / "tricept-full-deviated.yaml"), "--poses", "60",
                    "--seed", "3", "--out", str(meas)], check=True, capture_output=True)
    subprocess.run([CLI, "calibrate", str(meas), "--config", FULL, "--out", str(cal)], check=True, capture_output=True)
    prog = tmp_path / "prog.nc"
    prog.write_text("G21 G90\nG0 X2 Y0 Z785\nG1 X40 Y-20 Z770 F800\nG2 X20 Y0 I-10 J10\n")
    doc = tricept.compensate(cal, prog, out=tmp_path / "py.nc")
    cli = run_cli("compensate", prog, "--calibration", cal, "--out", tmp_path / "cli.nc")
    assert doc["points"] > 3 and doc["correction_mm"]["largest"] > 0.0
    assert_same_document(doc, cli, skip=("out",))
    strip = lambda p: [l for l in p.read_text().splitlines() if not l.startswith("(tricept-unc")]
    assert strip(tmp_path / "py.nc") == strip(tmp_path / "cli.nc")
    table = tricept.compensate(cal, table=tmp_path / "t.csv", step=40.0)
    assert table["nodes_per_side"] == 5 and table["interpolation_error_mm"] > 0.0
    with pytest.raises(ValueError, match="table needs step or max_error_um"):
        tricept.compensate(cal, table=tmp_path / "t.csv")


def test_every_option_is_a_keyword_argument(paper, tmp_path):
    # Each analysis' options class has its fields from app/option_fields.hpp; a method takes each
    # by an argument of its own or by its field name through **options, so an option declared in
    # C++ needs no edit here. A name that is no field, or one set by the method's own argument, is
    # a TypeError.
    assert [f[0] for f in tricept._tricept.SweepOptions._fields] == ["method", "grid", "coverage_factor", "spec_um", "samples", "threads",
                                                                     "temperature", "cancel"]
    assert ("tracker", "--tracker") in tricept._tricept.CalibrateOptions._fields
    a = paper.sweep(grid=6, samples=4, threads=1)
    b = paper.sweep(**{"grid": 6}, samples=4, threads=1)
    assert_same_document(a, b, skip=("seconds",))
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'gird'"):
        paper.sweep(gird=6)
    with pytest.raises(TypeError, match=r"'tolerance' is set by the method's own argument"):
        paper.certify(tolerance=0.1)
    # The summary page has no argument of its own in report(): its field name reaches it.
    page, summary = tmp_path / "r.html", tmp_path / "summary.html"
    paper.report(page, mc_trials=1000, summary_page=summary)
    assert summary.read_text().startswith("<!DOCTYPE html>")


def test_the_type_stub_matches_the_package():
    # __init__.pyi (what editors and type checkers read) names the parameters the package takes,
    # in order, of every analysis: a stub left behind by a new option fails here.
    import ast
    import inspect
    from pathlib import Path
    stub = ast.parse((Path(__file__).resolve().parents[2] / "src/python/tricept/__init__.pyi").read_text())
    stubs = {}
    for node in stub.body:
        if isinstance(node, ast.FunctionDef):
            stubs[node.name] = node
        if isinstance(node, ast.ClassDef) and node.name == "Machine":
            stubs.update({f"Machine.{f.name}": f for f in node.body if isinstance(f, ast.FunctionDef)})
    checked = 0
    for name in ["point", "sweep", "cube", "mc", "budget", "certify", "calibrate", "plan", "iso9283", "iso230_2", "maps",
                 "simulate", "path", "report", "stiffness_analysis",
                 "ik", "fk", "sensitivity", "covariance", "uncertainty", "stiffness"]:
        for qualified, fn in ((f"Machine.{name}", getattr(tricept.Machine, name)),):
            want = [(p.name, p.kind == p.VAR_KEYWORD) for p in inspect.signature(fn).parameters.values()]
            node = stubs[qualified]
            got = [(a.arg, False) for a in node.args.args] + ([(node.args.kwarg.arg, True)] if node.args.kwarg else [])
            assert got == want, qualified
            assert ast.unparse(node.returns) == inspect.signature(fn).return_annotation, qualified  # the result's class
            checked += 1
    for name in ["design", "compensate", "validate"]:
        fn = getattr(tricept, name)
        want = [(p.name, p.kind == p.VAR_KEYWORD) for p in inspect.signature(fn).parameters.values()]
        node = stubs[name]
        got = [(a.arg, False) for a in node.args.args] + ([(node.args.kwarg.arg, True)] if node.args.kwarg else [])
        assert got == want, name
        assert ast.unparse(node.returns) == inspect.signature(fn).return_annotation, name
        checked += 1
    assert checked == 24
    # Every class the package exports is in the stub, with the same bases.
    classes = {node.name: [ast.unparse(b) for b in node.bases] for node in stub.body if isinstance(node, ast.ClassDef)}
    for name in tricept.__all__:
        value = getattr(tricept, name)
        if isinstance(value, type) and issubclass(value, tricept.Result):
            assert classes.get(name) == [value.__bases__[0].__name__], name


def test_path_simulate_and_maps_equal_the_cli(paper, tmp_path):
    # The three analyses Python lacked: the same numbers as the command line's, to the bit.
    program = tmp_path / "p.nc"
    program.write_text("G21 G90\nG0 X0 Y0 Z690\nG1 X20 Y10 Z695 F300\nG2 X30 Y20 I10 J0\nG1 Z700\n")
    r = paper.path(program, densify=2.0)
    rows_csv = tmp_path / "rows.csv"
    cli = run_cli("path", program, "--densify", 2, "-o", rows_csv)
    assert_same_document(r.summary, cli)
    lines = [l.split(",") for l in rows_csv.read_text().splitlines() if not l.startswith("#")]
    assert list(r.rows.dtype.names) == lines[0] and len(r.rows) == len(lines) - 1 == cli["points"]
    for row, want in zip(r.rows, lines[1:]):
        for name, text in zip(lines[0], want):
            assert (str(row[name]) == text) if r.rows.dtype[name].kind == "U" else (float(row[name]) == float(text)), (name, text)
    assert r.rows.dtype["line"].kind == "i" and r.rows.dtype["u_max_um"].kind == "f"
    written = paper.path(program, by_line=True, out=tmp_path / "lines.csv")
    assert written.rows is None and (tmp_path / "lines.csv").read_text().count("\n") == 4 + 1

    truth = DATA / "tricept-full-deviated.yaml"
    text = paper.simulate(truth, poses=5, seed=3, noise=0.001)
    p = subprocess.run([CLI, "simulate", "--truth", str(truth), "--poses", "5", "--seed", "3", "--noise", "0.001"],
                       capture_output=True, text=True, check=True)
    assert text == p.stdout
    assert paper.simulate(truth, poses=5, seed=3, noise=0.001, out=tmp_path / "s.csv") == str(tmp_path / "s.csv")
    assert (tmp_path / "s.csv").read_text() == p.stdout

    d = paper.maps(tmp_path / "py", grid=6, samples=4, face_grid=5, plots=False)
    c = run_cli("maps", "--out", tmp_path / "cli", "--grid", 6, "--samples", 4, "--face-grid", 5, "--no-plots")
    assert_same_document(d, c, skip=("out", "files"))
    assert [os.path.basename(f) for f in d["files"]] == [os.path.basename(f) for f in c["files"]]
    for f in d["files"]:
        assert open(f).read() == open(tmp_path / "cli" / os.path.basename(f)).read(), f


def test_the_cli_warnings_are_python_warnings(paper):
    # What the command line prints as "tricept-unc: ..." beside a result is a TriceptWarning.
    with pytest.warns(tricept.TriceptWarning, match=r"^sweep: U = \d+\.\d+ um exceeds the specification 1 um \(k = 2\)$"):
        doc = paper.sweep(grid=6, samples=4, threads=1, spec_um=1)
    assert doc["spec"]["passed"] is False


def test_results_have_attributes_verdicts_and_plain_dicts(paper):
    # An analysis' result: its document's fields as attributes (nested objects too), the same
    # values as by key; to_dict() the plain document (json.dumps-able); the verdict where the
    # analysis judged, None where it did not.
    r = paper.point([2, 0, 685])
    assert isinstance(r, tricept.PointResult) and isinstance(r, tricept.Result)
    assert r.covariance is not None and np.array_equal(r.covariance, r["covariance"]) and r.covariance.shape == (3, 3)
    assert np.array_equal(r.standard_uncertainty, np.sqrt(np.diag(r.covariance)))
    assert r.coverage_ellipsoid.probability == 0.95 and r.coverage_ellipsoid.axes[0].semi_axis > 0
    assert (r.exit_code, r.passed, r.verdict, r.warnings) == (0, None, None, ())
    d = r.to_dict()
    assert type(d) is dict and type(d["coverage_ellipsoid"]) is dict and type(d["coverage_ellipsoid"]["axes"][0]) is dict
    json.loads(json.dumps(d, default=lambda a: a.tolist()))
    d["covariance"][0, 0] = -1.0  # a copy: the result is unchanged
    assert r.covariance[0, 0] > 0
    with pytest.raises(AttributeError, match=r"PointResult has no field 'covarince' \(its fields: command, "):
        r.covarince
    with pytest.raises(AttributeError, match="read-only"):
        r.covariance = None
    assert "largest_standard_uncertainty" in dir(r)
    with pytest.warns(tricept.TriceptWarning):
        failed = paper.sweep(grid=6, samples=4, threads=1, spec_um=1)
    assert (failed.exit_code, failed.passed, failed.verdict, failed.spec.passed) == (3, False, "FAILED", False)
    assert len(failed.warnings) == 1 and failed.warnings[0].startswith("sweep: U = ")
    ok = paper.sweep(grid=6, samples=4, threads=1, spec_um=100)
    assert (ok.exit_code, ok.passed, ok.verdict, ok.spec.passed) == (0, True, "passed", True)
    assert paper.sweep(grid=6, samples=4, threads=1).passed is None
    assert paper.cube(check=True).verdict == "passed" and paper.cube().passed is None


def test_messages_name_the_python_arguments(paper, tmp_path):
    # The command line's flags become the method's arguments (and a flag with its metavariable, the
    # argument alone; a switch, name=True), in refusals and in warnings; a flag of no option stays.
    cases = [(lambda: paper.point([2, 0, 685], k=20), r"^k: Value 20 not in range \[0.1, 10\]$"),
             (lambda: paper.point([2, 0, 685], probability=2), r"^probability: Value 2 not in range"),
             (lambda: paper.maps(tmp_path / "m", grid=1), r"^grid: Value 1 not in range"),
             (lambda: paper.mc(cube=True, trials=1, seed=1), r"^trials: Value 1 not in range"),
             (lambda: paper.calibrate(str(tmp_path / "x.csv"), rank_tol=-1), r"^rank_tol: ")]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    assert tricept._python_message("a: --force writes it; --grid N; --nonsense", tricept._tricept.CalibrateOptions) == \
        "a: force=True writes it; --grid N; --nonsense"
    assert tricept._python_message("--tracker needs --tracker-range A,B", tricept._tricept.CalibrateOptions) == \
        "tracker needs tracker_range"


def test_calibration_from_arrays_equals_the_file(full, tmp_path):
    # The measurements as numpy arrays (no file): the same fit as from the file's columns, with a
    # covariance per point (a tracker's) and a temperature per point; the file's ids aside.
    truth = DATA / "tricept-full-deviated.yaml"
    text = full.simulate(truth, poses=40, seed=5, tracker=(2500, -1500, 400), tracker_range=(10, 0.3),
                         tracker_transverse=(15, 6), temperature_range=(19, 23))
    rows = [l.split(",") for l in text.splitlines() if not l.startswith("#")]
    header, data = rows[0], np.array([[float(v) for v in r[1:]] for r in rows[1:]])
    col = {n: data[:, k - 1] for k, n in enumerate(header) if k > 0}
    meas = tmp_path / "meas.csv"
    meas.write_text("\n".join(",".join(r[1:]) for r in rows) + "\n")  # without the ids: rows are named by number alike
    a = full.calibrate(meas)
    cov = np.empty((len(data), 3, 3))
    for (i, j), n in zip([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)], ["sxx", "sxy", "sxz", "syy", "syz", "szz"]):
        cov[:, i, j] = cov[:, j, i] = col[n]
    b = full.calibrate(commanded=np.column_stack([col["A0"], col["A1"], col["A-1"]]),
                       measured=np.column_stack([col["x"], col["y"], col["z"]]), covariance=cov, temperature=col["T"])
    a, b = a.to_dict(), b.to_dict()
    assert b.pop("measurements_from") == "arrays" and a.pop("measurements_file") == str(meas)
    # The file's rows are named by their line (the header is line 1), the arrays' by their index.
    assert [int(r["id"]) for r in a["largest_residuals"]] == [int(r["id"]) + 2 for r in b["largest_residuals"]]
    assert [r["line"] for r in a["largest_residuals"]] == [r["line"] + 2 for r in b["largest_residuals"]]
    assert_same_document(b, a, skip=("seconds", "id", "line"))
    assert a["fit"]["chi2_passed"] and 19 <= b["thermal"]["temperature_range_C"][0] < b["thermal"]["temperature_range_C"][1] <= 23
    # One sigma for every point, and a point that is not a number.
    with pytest.warns(tricept.TriceptWarning, match="chi-square test failed"):  # the tracker's noise is not 2 um
        c = full.calibrate(commanded=data[:, 0:3], measured=data[:, 3:6], sigma=0.002)
    assert c["status"] == "ok" and c["measurements_from"] == "arrays"
    bad = data[:, 3:6].copy()
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match=r'^arrays:2: column x: not a finite number: "nan"$'):
        full.calibrate(commanded=data[:, 0:3], measured=bad, sigma=0.002)
    with pytest.raises(TypeError, match=r"^measured: expected the points x, y, z as an array of shape \(40, 3\)"):
        full.calibrate(commanded=data[:, 0:3], measured=data[:5, 3:6], sigma=0.002)
    with pytest.raises(ValueError, match=r"^calibrate: give the measurements as arrays or as files, not both$"):
        full.calibrate(meas, commanded=data[:, 0:3], measured=data[:, 3:6], sigma=0.002)


def test_calibration_with_one_temperature_an_element_from_arrays(tmp_path):
    # A config with one thermal input an element: simulate's T_rods, T_base, T_platform columns;
    # Machine.calibrate with temperature={"rods": ..., "base": ..., "platform": ...} fits as the
    # file does, each identified kappa in the thermal array.
    shop = "    expansion: {rods: 11.5e-6, base: 11.5e-6, platform: 23.0e-6, tool: 11.5e-6}   # [1/K]\n"
    elements = ("  - {name: thermal.rods, tolerance: 1.0, distribution: rectangular, expansion: {rods: 11.5e-6}}\n"
                "  - {name: thermal.base, tolerance: 1.0, distribution: rectangular, expansion: {base: 11.5e-6}}\n"
                "  - {name: thermal.platform, tolerance: 1.0, distribution: rectangular, expansion: {platform: 23.0e-6, tool: 11.5e-6}}\n")

    def with_elements(name):
        text = (DATA / name).read_text()
        begin = text.rindex("  - name: thermal.shop", 0, text.index(shop))
        out = tmp_path / name
        out.write_text(text[:begin] + elements + text[text.index(shop) + len(shop):])
        return out

    machine = tricept.Machine.from_yaml(with_elements("tricept-full.yaml"))
    sim = machine.simulate(with_elements("tricept-full-deviated.yaml"), poses=80, seed=7, temperature_range=(16, 24))
    rows = [l.split(",") for l in sim.splitlines() if not l.startswith("#")]
    header, data = rows[0], np.array([[float(v) for v in r[1:]] for r in rows[1:]])
    assert header[-3:] == ["T_rods", "T_base", "T_platform"]
    col = {n: data[:, k - 1] for k, n in enumerate(header) if k > 0}
    meas = tmp_path / "meas.csv"
    meas.write_text("\n".join(",".join(r[1:]) for r in rows) + "\n")
    a = machine.calibrate(meas, params="auto,thermal.rods").to_dict()
    b = machine.calibrate(commanded=np.column_stack([col["A0"], col["A1"], col["A-1"]]),
                          measured=np.column_stack([col["x"], col["y"], col["z"]]), sigma=col["sigma"], params="auto,thermal.rods",
                          temperature={"rods": col["T_rods"], "base": col["T_base"], "platform": col["T_platform"]}).to_dict()
    assert [t["input"] for t in b["thermal"]] == ["thermal.rods", "thermal.base", "thermal.platform"]
    assert b["thermal"][0]["identified"] and not b["thermal"][1]["identified"]
    assert b["thermal"][0]["scale"] == a["thermal"][0]["scale"]
    with pytest.raises(TypeError, match=r"^temperature\['base'\]: expected an array of shape \(80,\)"):
        machine.calibrate(commanded=data[:, 0:3], measured=data[:, 3:6], sigma=0.002,
                          temperature={"rods": col["T_rods"], "base": col["T_base"][:3]})


def test_a_cancel_token_stops_its_analysis_and_no_other(full):
    # Two analyses on two threads (the GIL released in each): the token of one is set from this
    # thread; that one stops soon with tricept.Cancelled, the other finishes with its result, the
    # same as alone. Before, one process-wide flag stopped both.
    import threading
    import time
    token = tricept.Cancel()
    assert not token.is_set
    out = {}

    def cancelled():
        t0 = time.monotonic()
        try:
            full.sweep(grid=200, samples=64, threads=1, cancel=token)  # about 5 s alone
            out["cancelled"] = "finished"
        except tricept.Cancelled as e:
            out["cancelled"] = ("Cancelled", str(e), time.monotonic() - t0)

    def untouched():
        out["untouched"] = full.sweep(grid=12, samples=8, threads=1)

    a, b = threading.Thread(target=cancelled), threading.Thread(target=untouched)
    a.start()
    b.start()
    time.sleep(0.3)
    token.set()
    a.join(20)
    b.join(60)
    assert out["cancelled"][:2] == ("Cancelled", "cancelled"), out["cancelled"]
    assert out["cancelled"][2] < 2.0, out["cancelled"]  # stopped within about 1.7 s of the set
    assert_same_document(out["untouched"], full.sweep(grid=12, samples=8, threads=1), skip=("seconds",))
    # A token set before the call stops it at once; cleared, it runs.
    with pytest.raises(tricept.Cancelled):
        full.mc([2, 0, 685], trials=100000, cancel=token)
    token.clear()
    assert full.mc([2, 0, 685], trials=1000, cancel=token)["trials"] == 1000
