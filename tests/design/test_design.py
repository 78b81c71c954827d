"""tricept-unc design (issue 16): the same front for any thread or MPI rank count; SIGINT, kill -9
and a killed MPI rank, then --resume, give the uninterrupted run's front; foreign and corrupt
checkpoints refused untouched; the front's configs reproduce its numbers through cube, sweep and
certify; the paper's machine on or behind the front it finds for its own cube; bad specs."""
import json
import math
import os
import shutil
import signal
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

CLI = os.environ["TRICEPT_CLI"]
MPIEXEC = os.environ.get("TRICEPT_MPIEXEC", "")

# The paper's machine judged on its own cube (a design costs about a millisecond).
SPEC_CUBE = """base: paper
parameters:
  machine.base_radius: [280, 400]
  machine.platform_radius: [100, 180]
  inputs.rods.tolerance: [0.002, 0.010]
constraints:
  cube: {center: [2, 0, 685], side: 158.6}
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 32, population: 16, generations: 4, seed: 1}
"""

# Workspace against accuracy: the largest cube of each design (about 60 ms a design; 49 designs).
SPEC_SIDE = """base: paper
parameters:
  machine.base_radius: [250, 420]
  machine.platform_radius: [80, 200]
  machine.rod_length.min: [500, 650]
  machine.stroke: [200, 400]
constraints:
  min_side: 100
objectives: [side, sqrt_lambda_max]
search: {screening: %d, population: 8, generations: %d, seed: 3}
"""


def run(*args, ok=True, timeout=600):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout)
    if ok:
        assert p.returncode == 0, p.stderr
    return p


def write_spec(folder, text, name="spec.yaml"):
    path = Path(folder) / name
    path.write_text(text)
    return path


def rows_without_timings(out):
    """designs.csv's rows by id, without the two timing columns."""
    lines = (Path(out) / "designs.csv").read_text().splitlines()
    return sorted((",".join(l.split(",")[:-2]) for l in lines[2:]), key=lambda l: int(l.split(",")[0]))


def front_files(out):
    return {name: (Path(out) / name).read_bytes() for name in ("front.csv", "front.json", "front.svg")}


def mpi_command(n, *args):
    root = ["--allow-run-as-root"] if os.geteuid() == 0 else []
    return [MPIEXEC, *root, "--oversubscribe", "-np", str(n), CLI, *map(str, args)]


def wait_rows(out, n, proc, limit=120):
    """Waits until the checkpoint holds n designs (or the process ended)."""
    path = Path(out) / "designs.csv"
    end = time.time() + limit
    while time.time() < end and proc.poll() is None:
        if path.exists() and path.read_text().count("\n") >= n + 2:
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def cube_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("cube")
    spec = write_spec(d, SPEC_CUBE)
    out = d / "t2"
    doc = json.loads(run("design", spec, "--out", out, "--threads", 2, "--json").stdout)
    return spec, out, doc


@pytest.fixture(scope="module")
def side_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("side")
    spec = write_spec(d, SPEC_SIDE % (24, 3))
    out = d / "whole"
    doc = json.loads(run("design", spec, "--out", out, "--json").stdout)
    return spec, out, doc


def test_the_same_front_for_any_thread_count(cube_run, tmp_path):
    spec, out, doc = cube_run
    assert doc["designs"] == 1 + 32 + 4 * 16 and doc["computed"] == doc["designs"] and doc["reused"] == 0
    one = tmp_path / "t1"
    run("design", spec, "--out", one, "--threads", 1)
    assert front_files(one) == front_files(out)
    assert rows_without_timings(one) == rows_without_timings(out)
    # Another seed explores other designs.
    other = tmp_path / "s2"
    run("design", spec, "--out", other, "--seed", 2)
    assert rows_without_timings(other) != rows_without_timings(out)


@pytest.mark.skipif(not MPIEXEC, reason="tricept-unc built without MPI")
def test_the_same_front_on_three_mpi_ranks(cube_run, tmp_path):
    spec, out, _ = cube_run
    ranks = tmp_path / "np3"
    p = subprocess.run(mpi_command(3, "design", spec, "--out", ranks, "--threads", 1), capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert front_files(ranks) == front_files(out)
    assert rows_without_timings(ranks) == rows_without_timings(out)


def test_sigint_then_resume_gives_the_uninterrupted_front(side_run, tmp_path):
    spec, whole, doc = side_run
    out = tmp_path / "cut"
    proc = subprocess.Popen([CLI, "design", str(spec), "--out", str(out), "--threads", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert wait_rows(out, 8, proc), "the run ended before 8 designs"
    t = time.time()
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=30)[1]
    assert time.time() - t < 2.0
    assert proc.returncode == 130
    assert "--resume continues" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == ["designs.csv"]  # no front written
    done = (out / "designs.csv").read_text().count("\n") - 2
    r = json.loads(run("design", spec, "--out", out, "--resume", "--json").stdout)
    assert r["reused"] == done and r["computed"] + r["reused"] == doc["designs"]
    assert front_files(out) == front_files(whole)
    assert rows_without_timings(out) == rows_without_timings(whole)


def test_kill9_and_a_cut_last_line_then_resume(side_run, tmp_path):
    spec, whole, _ = side_run
    out = tmp_path / "killed"
    proc = subprocess.Popen([CLI, "design", str(spec), "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert wait_rows(out, 6, proc)
    proc.kill()
    proc.wait()
    # A line cut in the middle, as a kill during a write would leave it.
    text = (out / "designs.csv").read_text()
    (out / "designs.csv").write_text(text + text.splitlines()[-1][:17])
    run("design", spec, "--out", out, "--resume")
    assert front_files(out) == front_files(whole)
    assert rows_without_timings(out) == rows_without_timings(whole)


@pytest.mark.skipif(not MPIEXEC, reason="tricept-unc built without MPI")
def test_a_killed_mpi_rank_then_resume(side_run, tmp_path):
    spec, whole, _ = side_run
    out = tmp_path / "rank"
    proc = subprocess.Popen(mpi_command(3, "design", spec, "--out", out, "--threads", 1),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert wait_rows(out, 6, proc)
    # A worker: a child of mpirun whose MPI rank is not 0.
    victim = None
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
            env = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == proc.pid and b"OMPI_COMM_WORLD_RANK=1" in env:
            victim = int(pid)
    assert victim, "no rank 1 found under mpirun"
    os.kill(victim, signal.SIGKILL)
    proc.communicate(timeout=120)
    assert proc.returncode != 0
    assert not (out / "front.csv").exists()
    run("design", spec, "--out", out, "--resume")
    assert front_files(out) == front_files(whole)


def test_checkpoints_refused_untouched(side_run, tmp_path):
    spec, whole, _ = side_run
    out = tmp_path / "c"
    shutil.copytree(whole, out)
    before = (out / "designs.csv").read_bytes()
    p = run("design", spec, "--out", out, ok=False)
    assert p.returncode == 2 and "exists (a run's checkpoint): --resume continues it" in p.stderr
    p = run("design", spec, "--out", out, "--resume", "--seed", 9, ok=False)
    assert p.returncode == 2 and "belongs to another spec or base config" in p.stderr
    lines = before.decode().splitlines(True)
    (out / "designs.csv").write_text("".join(lines[:5]) + lines[5].replace(",ok,", ",okay,") + "".join(lines[6:]))
    p = run("design", spec, "--out", out, "--resume", ok=False)
    assert p.returncode == 2 and "designs.csv:6: corrupt row: unknown status 'okay'" in p.stderr
    assert "the checkpoint was not changed" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    (out / "designs.csv").write_text("id,x\n1,2\n")
    p = run("design", spec, "--out", out, "--resume", ok=False)
    assert p.returncode == 2 and "not a checkpoint of tricept-unc design" in p.stderr
    assert (out / "designs.csv").read_text() == "id,x\n1,2\n"


def test_front_configs_give_the_fronts_numbers(side_run, cube_run):
    _, out, doc = side_run
    front = doc["front"]
    assert len(front) >= 3
    for f in front[:4]:
        config = out / f["config"]
        cube = json.loads(run("cube", "--config", config, "--json").stdout)
        assert cube["cube"]["side"] == f["largest_cube"]["side"]
        assert cube["cube"]["center"] == f["largest_cube"]["center"]
        sweep = json.loads(run("sweep", "--config", config, "--method", "direct", "--json").stdout)
        assert math.sqrt(sweep["methods"]["direct"]["max"][2][2]) == pytest.approx(f["u_z"]["value"], rel=1e-12)
    # The required cube's designs against certified bounds: bound >= the front's value >= attained.
    _, cout, cdoc = cube_run
    for f in cdoc["front"][:2]:
        c = json.loads(run("certify", "--config", cout / f["config"], "--tol", 0.05, "--json").stdout)
        b = c["largest_standard_uncertainty"]
        assert b["bound"] >= f["sqrt_lambda_max"]["value"] >= b["attained"] * (1 - 1e-12)


def test_the_papers_machine_is_on_or_behind_its_front(cube_run):
    _, out, doc = cube_run
    base = doc["base_design"]
    assert base["origin"] == "base" and base["feasible"]
    # Its numbers are those of the paper's machine: certify's attained max, the sweep's u(Qz).
    c = json.loads(run("certify", "--tol", 0.05, "--json").stdout)["largest_standard_uncertainty"]
    assert base["sqrt_lambda_max"]["value"] == pytest.approx(c["attained"], rel=1e-12)
    assert base["tolerance_cost"] == pytest.approx(5.0, rel=1e-15)
    key = lambda f: (f["objectives"]["sqrt_lambda_max"], f["objectives"]["tolerance_cost"])
    b = key(base)
    # The paper's machine is on the front or behind it: either some front design is better in
    # both (dominated_by), or it is a front design itself (97 designs find a better one for 6 of
    # the seeds 1-8, not for seed 1). No front design is worse than it in both.
    front_ids = [f["id"] for f in doc["front"]]
    assert base["dominated_by"] or 0 in front_ids
    if not base["dominated_by"]:
        assert key(next(f for f in doc["front"] if f["id"] == 0)) == b
    # The search reaches the tolerances below the paper's: the front's most accurate design has
    # under 0.65 of its sqrt(lambda_max) (0.46 to 0.56 for seeds 1-8; 0.4 at the corner).
    assert min(f["objectives"]["sqrt_lambda_max"] for f in doc["front"]) < 0.65 * b[0]
    for f in doc["front"]:
        v = key(f)
        assert not (v[0] >= b[0] and v[1] >= b[1] and v != b)
    for i in base["dominated_by"]:
        v = key(next(f for f in doc["front"] if f["id"] == i))
        assert v[0] <= b[0] and v[1] <= b[1]
    # The front is non-dominated and sorted by the first objective.
    vals = [key(f) for f in doc["front"]]
    assert vals == sorted(vals)
    for a in vals:
        assert not any(o[0] <= a[0] and o[1] <= a[1] and o != a for o in vals)


def test_outputs(cube_run):
    _, out, doc = cube_run
    svg = ET.parse(out / "front.svg").getroot()
    circles = [e for e in svg.iter() if e.tag.endswith("circle")]
    assert len(circles) == doc["feasible"] + len(doc["front"]) + 1  # every feasible, the front, the base ring
    csv = (out / "front.csv").read_text().splitlines()
    assert len(csv) == 1 + len(doc["front"]) and csv[0].startswith("id,origin,machine.base_radius")
    for f in doc["front"]:
        assert (out / f["config"]).exists()
    p = run("point", "2", "0", "685", "--config", out / doc["front"][0]["config"], "--json")
    assert json.loads(p.stdout)["status"] == "ok"


def test_certify_flag(tmp_path):
    spec = write_spec(tmp_path, SPEC_CUBE.replace("screening: 32, population: 16, generations: 4",
                                                  "screening: 4, population: 8, generations: 0"))
    doc = json.loads(run("design", spec, "--out", tmp_path / "o", "--certify", "--certify-tol", 0.05, "--json").stdout)
    assert doc["front"]
    for f in doc["front"]:
        c = f["certified_sqrt_lambda_max"]
        assert c["status"] == "ok"
        assert c["bound"] >= f["sqrt_lambda_max"]["value"] >= c["attained"] * (1 - 1e-12)


@pytest.mark.parametrize("change, message", [
    (("objectives:", "colour: blue\nobjectives:"), "spec.yaml:8: colour: unknown key"),
    (("[280, 400]", "[400, 280]"), "spec.yaml:3: parameters.machine.base_radius: empty range"),
    (("machine.platform_radius", "machine.platform_radios"), "'machine.platform_radios' is not in the base config"),
    # Found by fuzz_design_spec: exit 1 from yaml-cpp until 2026-12-17.
    (("{center: [2, 0, 685], side: 158.6}", "{side: 158.6}"), "spec.yaml:7: constraints.cube.center: missing key"),
])
def test_bad_specs(tmp_path, change, message):
    spec = write_spec(tmp_path, SPEC_CUBE.replace(*change))
    p = run("design", spec, "--out", tmp_path / "o", ok=False)
    assert p.returncode == 2
    assert message in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_no_feasible_design(tmp_path):
    spec = write_spec(tmp_path, SPEC_CUBE.replace("side: 158.6}", "side: 158.6}\n  max_sqrt_lambda_max: 0.0001"))
    p = run("design", spec, "--out", tmp_path / "o", ok=False)
    assert p.returncode == 3 and "none of the 97 designs meets the constraints: rejected by " in p.stderr
    doc = json.loads((tmp_path / "o" / "front.json").read_text())
    assert doc["front"] == []
    # Which constraint rejected how many (the cube leaves the stroke of some designs, the others
    # miss 0.1 um), and the nearest design: the one of least violation in designs.csv.
    rejected = doc["rejected_by"]
    assert rejected.get("max_sqrt_lambda_max", 0) > 0 and sum(rejected.values()) >= 97, rejected
    assert f"max_sqrt_lambda_max {rejected['max_sqrt_lambda_max']}" in p.stderr
    lines = (tmp_path / "o" / "designs.csv").read_text().splitlines()
    header = lines[1].split(",")
    rows = [dict(zip(header, l.split(","))) for l in lines[2:]]
    assert all(r["constraint"] for r in rows)  # every design says what rejected it
    best = min(rows, key=lambda r: (float(r["violation"]), int(r["id"])))
    assert f"the nearest is design {best['id']} (violation " in p.stderr
    assert f": {best['constraint']}" in p.stderr
    judged = [r for r in rows if r["constraint"] == "max_sqrt_lambda_max"]
    assert judged and all(float(r["sqrt_lambda_max"]) > 0.0001 for r in judged)
    # Units: a bare uncertainty limit of 0.1 or more is refused as ambiguous; "5 um" is 0.005 mm.
    bare = write_spec(tmp_path, SPEC_CUBE.replace("side: 158.6}", "side: 158.6}\n  max_sqrt_lambda_max: 5"), "bare.yaml")
    p = run("design", bare, "--out", tmp_path / "b", ok=False)
    assert p.returncode == 2 and "5 without a unit is ambiguous: write it with one (5 um, or 5 mm)" in p.stderr
    unit = write_spec(tmp_path, SPEC_CUBE.replace("side: 158.6}", "side: 158.6}\n  max_sqrt_lambda_max: 12 um"), "unit.yaml")
    mm = write_spec(tmp_path, SPEC_CUBE.replace("side: 158.6}", "side: 158.6}\n  max_sqrt_lambda_max: 0.012"), "mm.yaml")
    a = json.loads(run("design", unit, "--out", tmp_path / "u", "--json").stdout)
    b = json.loads(run("design", mm, "--out", tmp_path / "m", "--json").stdout)
    assert a["front"] == b["front"] and a["front"]


def test_a_front_config_holds_the_cube_it_was_judged_on(tmp_path):
    spec = write_spec(tmp_path, SPEC_CUBE.replace("cube: {center: [2, 0, 685], side: 158.6}", "cube: {center: [0, 10, 700], side: 120}")
                      .replace("screening: 32, population: 16, generations: 4", "screening: 8, population: 8, generations: 0"))
    doc = json.loads(run("design", spec, "--out", tmp_path / "o", "--json").stdout)
    f = doc["front"][0]
    check = json.loads(run("cube", "--check", "--config", tmp_path / "o" / f["config"], "--json").stdout)
    assert check["cube"] == {"center": [0.0, 10.0, 700.0], "side": 120.0}
    # The sweep over that config's cube gives the front's u(Qz).
    sweep = json.loads(run("sweep", "--config", tmp_path / "o" / f["config"], "--method", "direct", "--json").stdout)
    assert math.sqrt(sweep["methods"]["direct"]["max"][2][2]) == pytest.approx(f["u_z"]["value"], rel=1e-12)


SPEC_SMALL = """base: paper
parameters:
  machine.base_radius: [300, 360]
constraints:
  cube: {center: [2, 0, 685], side: 100}
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 8, population: 8, generations: 2, seed: 5}
"""


def test_design_from_path_and_from_an_install_prefix(tmp_path):
    # issue 35: found on PATH, argv[0] has no folder; the module is looked for beside the running
    # executable (/proc/self/exe), in the build tree and in an installed prefix alike.
    spec = write_spec(tmp_path, SPEC_SMALL)
    build = Path(CLI).resolve().parent
    env = {k: v for k, v in os.environ.items() if k != "TRICEPT_NSGA2_MODULE"}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    p = subprocess.run(["tricept-unc", "design", str(spec), "--out", "a", "--json"], cwd=elsewhere, capture_output=True,
                       text=True, env=dict(env, PATH=f"{build}:{env['PATH']}"), timeout=300)
    assert p.returncode == 0, p.stderr
    reference = json.loads(p.stdout)["front"]
    assert reference
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(build), "--prefix", str(prefix)], check=True, capture_output=True)
    assert (prefix / "bin" / "tricept-unc").exists()
    p = subprocess.run(["tricept-unc", "design", str(spec), "--out", "b", "--json"], cwd=elsewhere, capture_output=True,
                       text=True, env=dict(env, PATH=f"{prefix / 'bin'}:{env['PATH']}"), timeout=300)
    assert p.returncode == 0, p.stderr
    assert [d["id"] for d in json.loads(p.stdout)["front"]] == [d["id"] for d in reference]
    # The executable alone, without its module: refused before any design is computed, with the
    # variable that names the module, as an incomplete installation (exit 1), no checkpoint left.
    lone = tmp_path / "lone"
    lone.mkdir()
    shutil.copy2(build / "tricept-unc", lone / "tricept-unc")
    p = subprocess.run([str(lone / "tricept-unc"), "design", str(spec), "--out", str(tmp_path / "c")], capture_output=True,
                       text=True, env=env, timeout=300)
    assert p.returncode == 1, (p.returncode, p.stderr)
    assert "cannot load the NSGA-II module" in p.stderr and "TRICEPT_NSGA2_MODULE" in p.stderr, p.stderr
    assert "screening" not in p.stderr
    assert not (tmp_path / "c" / "designs.csv").exists()
    # The variable names it.
    p = subprocess.run([str(lone / "tricept-unc"), "design", str(spec), "--out", str(tmp_path / "d"), "--json"], capture_output=True,
                       text=True, env=dict(env, TRICEPT_NSGA2_MODULE=str(build / "libtricept_nsga2.so")), timeout=300)
    assert p.returncode == 0, p.stderr
    assert [d["id"] for d in json.loads(p.stdout)["front"]] == [d["id"] for d in reference]


SPEC_COSTS = SPEC_CUBE.replace("objectives: [sqrt_lambda_max, tolerance_cost]",
                               "costs: {machine.base_radius: 0.05}\nobjectives: [sqrt_lambda_max, cost]")


def test_geometry_costs_price_the_machine_and_move_the_front(tmp_path, cube_run):
    # issue 35: with only tolerances costing, the front takes the largest base radius; a cost per
    # mm of base radius makes smaller machines part of the front.
    _, _, free = cube_run
    free_radii = [f["parameters"]["machine.base_radius"] for f in free["front"]]
    spec = write_spec(tmp_path, SPEC_COSTS)
    doc = json.loads(run("design", spec, "--out", tmp_path / "o", "--json").stdout)
    assert doc["front"]
    for f in doc["front"]:
        R = f["parameters"]["machine.base_radius"]
        assert f["geometry_cost"] == pytest.approx(0.05 * R, rel=1e-15)
        assert f["objectives"]["cost"] == pytest.approx(f["tolerance_cost"] + 0.05 * R, rel=1e-15)
    priced_radii = [f["parameters"]["machine.base_radius"] for f in doc["front"]]
    # Priced at 0.05 per mm (16.5 for the paper's 330 mm against its tolerance cost of 5), the
    # front moves to smaller machines: measured means 354.1 mm free, 293.7 mm priced.
    mean = lambda v: sum(v) / len(v)
    assert mean(priced_radii) < mean(free_radii) - 40.0
    # Errors: a cost on a parameter the spec does not vary; costs that no objective uses.
    bad = write_spec(tmp_path, SPEC_COSTS.replace("costs: {machine.base_radius", "costs: {machine.tool.z"), "bad1.yaml")
    p = run("design", bad, "--out", tmp_path / "b1", ok=False)
    assert p.returncode == 2 and "costs.machine.tool.z: not a parameter of this spec" in p.stderr
    unused = write_spec(tmp_path, SPEC_COSTS.replace("[sqrt_lambda_max, cost]", "[sqrt_lambda_max, tolerance_cost]"), "bad2.yaml")
    p = run("design", unused, "--out", tmp_path / "b2", ok=False)
    assert p.returncode == 2 and "costs: given, but no objective uses them" in p.stderr


def test_summary_top_rows_with_parameters_and_colour_by(tmp_path):
    spec = write_spec(tmp_path, SPEC_CUBE)
    out = tmp_path / "o"
    p = run("design", spec, "--out", out, "--top", 3, "--color-by", "machine.platform_radius")
    doc = json.loads((out / "front.json").read_text())
    front = doc["front"]
    assert len(front) > 3
    lines = p.stdout.splitlines()
    head = next(i for i, l in enumerate(lines) if l.split()[:1] == ["id"])
    assert lines[head].split()[-3:] == ["machine.base_radius", "machine.platform_radius", "inputs.rods.tolerance"]
    rows = [l.split() for l in lines[head + 1:head + 4]]
    # Three rows spread along the front: its two ends and its middle, each with its parameters.
    picked = [front[0], front[round((len(front) - 1) / 2)], front[-1]]
    for row, f in zip(rows, picked):
        assert int(row[0]) == f["id"]
        params = [float(v) for v in row[-3:]]
        assert params == pytest.approx(list(f["parameters"].values()), rel=1e-5)
    assert f"(3 of the front's {len(front)} designs, spread evenly along it" in lines[head + 4]
    # front.svg: points coloured by the platform radius, its range in the title.
    svg = (out / "front.svg").read_text()
    assert "colour: machine.platform_radius from" in svg
    fills = {e.get("fill") for e in ET.fromstring(svg).iter() if e.tag.endswith("circle")}
    assert len(fills) > 10
    # All rows with --top 0; a parameter the spec does not have is refused before any work.
    p = run("design", spec, "--out", tmp_path / "all", "--top", 0)
    lines = p.stdout.splitlines()
    head = next(i for i, l in enumerate(lines) if l.split()[:1] == ["id"])
    assert len([l for l in lines[head + 1:] if l.split() and l.split()[0].isdigit()]) == len(front)
    p = run("design", spec, "--out", tmp_path / "bad", "--color-by", "machine.tool.z", ok=False)
    assert p.returncode == 2 and "--color-by: 'machine.tool.z' is not a parameter" in p.stderr
    assert not (tmp_path / "bad").exists()


# Radii under the joints' tilt limits (issue 59): 33 designs, about 60 ms each.
SPEC_RADII = """base: %s
parameters:
  machine.base_radius: [250, 420]
  machine.platform_radius: [30, 200]
constraints:
  min_side: 100
objectives: [side, sqrt_lambda_max]
search: {screening: 32, population: 8, generations: 0, seed: 7}
"""


def test_joint_limits_bound_the_design_and_move_the_front_off_small_platforms(tmp_path):
    # With the strokes alone the front crowds towards r's lower bound (tilted rods cost nothing);
    # with the joints' limits each front design's largest cube keeps them, and the front's
    # platforms are larger. Measured on this run: median r 71.4 mm open, 113.9 mm limited.
    root = Path(__file__).resolve().parents[2]
    limited = root / "examples" / "design" / "tricept-joint-limits.yaml"
    fronts = {}
    for name, base in (("open", "paper"), ("limited", str(limited))):
        spec = write_spec(tmp_path, SPEC_RADII % base, name + ".yaml")
        out = tmp_path / name
        fronts[name] = json.loads(run("design", spec, "--out", out, "--json").stdout)
        assert fronts[name]["front"]
    for f in fronts["limited"]["front"]:
        # The cube it was judged on lies within the limits: cube --check on its config passes.
        cfg = tmp_path / "limited" / f["config"]
        check = json.loads(run("cube", "--check", "--json", "-c", cfg).stdout)
        assert check["status"] == "ok"
        assert check["joint_margin_deg"] >= -1e-6
    median = lambda v: sorted(v)[len(v) // 2]
    r = {k: median([f["parameters"]["machine.platform_radius"] for f in d["front"]]) for k, d in fronts.items()}
    assert r["limited"] > r["open"] + 20.0, r
    # The front's designs on a bound are named (front.json's on_bounds, and a warning).
    assert isinstance(fronts["limited"]["on_bounds"], list)


SPEC_GRADES = """base: paper
parameters:
  machine.base_radius: [280, 400]
  machine.platform_radius: [100, 180]
  inputs.rods.tolerance: [0.002, 0.010]
costs:
  inputs.rods.tolerance: {0.002: 40, 0.005: 10, 0.010: 4}
constraints:
  cube: {center: [2, 0, 685], side: 158.6}
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 32, population: 16, generations: 2, seed: 1}
"""


def test_tolerance_prices_by_grade(tmp_path):
    # issue 59: a price per tolerance value, interpolated between grades, replaces the rods' default
    # 1/u price; r and R keep theirs (1 each at their base tolerance, as the paper's config has).
    doc = json.loads(run("design", write_spec(tmp_path, SPEC_GRADES), "--out", tmp_path / "o", "--json").stdout)
    assert doc["front"]
    grades = [(0.002, 40.0), (0.005, 10.0), (0.010, 4.0)]

    def price(t):
        for (a, pa), (b, pb) in zip(grades, grades[1:]):
            if a <= t <= b:
                return pa + (t - a) / (b - a) * (pb - pa)
        raise AssertionError(t)

    for f in doc["front"]:
        t = f["parameters"]["inputs.rods.tolerance"]
        assert f["tolerance_cost"] == pytest.approx(price(t) + 2.0, rel=1e-12), f
    # Tighter rods cost more along the front (the price falls with the tolerance).
    by_tol = sorted(doc["front"], key=lambda f: f["parameters"]["inputs.rods.tolerance"])
    assert by_tol[0]["tolerance_cost"] > by_tol[-1]["tolerance_cost"]
    # A cost per unit of a tolerance is refused (it makes tightening cheaper); grades must cover the range.
    bad = write_spec(tmp_path, SPEC_GRADES.replace("{0.002: 40, 0.005: 10, 0.010: 4}", "1000").replace(
        "[sqrt_lambda_max, tolerance_cost]", "[sqrt_lambda_max, cost]"), "per-unit.yaml")
    p = run("design", bad, "--out", tmp_path / "b1", ok=False)
    assert p.returncode == 2 and "a cost per unit of a tolerance makes a tighter tolerance cheaper" in p.stderr
    short = write_spec(tmp_path, SPEC_GRADES.replace("0.002: 40, ", ""), "short.yaml")
    p = run("design", short, "--out", tmp_path / "b2", ok=False)
    assert p.returncode == 2 and "must cover the parameter's range [0.002, 0.01]: no price is extrapolated" in p.stderr


def test_design_report_page(tmp_path):
    # issue 59: design --report writes report.html with the front, the chosen design (the knee, or
    # --choose ID) against the base design, the costs and the assumptions left out.
    spec = write_spec(tmp_path, SPEC_GRADES)
    doc = json.loads(run("design", spec, "--out", tmp_path / "o", "--report", "--json").stdout)
    page = (tmp_path / "o" / "report.html").read_text()
    for title in ("1. The run", "2. The Pareto front", "3. The chosen design against the base design", "4. Assumptions left out"):
        assert title in page, title
    knee = doc["chosen"]["id"]
    assert doc["chosen"]["by"] == "knee" and any(f["id"] == knee for f in doc["front"])
    assert f"Design {knee} (the front's knee" in page and f"{knee} (chosen)" in page
    assert page.count("<tr>") >= len(doc["front"]) and "prices by grade" in page and "<svg" in page
    assert "No deflection under load" in page and "Joint limits: none stated" in page
    # --choose: another front design; one that is not on the front is refused.
    other = next(f["id"] for f in doc["front"] if f["id"] != knee)
    run("design", spec, "--out", tmp_path / "c", "--report", "--choose", other)
    assert f"Design {other} (chosen with --choose)" in (tmp_path / "c" / "report.html").read_text()
    p = run("design", spec, "--out", tmp_path / "d", "--report", "--choose", 100000, ok=False)
    assert p.returncode == 2 and "--choose 100000: not a front design" in p.stderr
    # Without --report no page.
    assert not (tmp_path / "d" / "report.html").exists()


def test_min_stiffness_objective_and_constraint(tmp_path):
    # examples/design/stiffness-vs-cost.yaml, smaller: each front design's smallest stiffness is
    # what `stiffness --cube` finds on its config (the cube it was judged on), to the bit; a design
    # below the constraint is marked so; a base config without springs refuses the spec.
    repo = Path(__file__).resolve().parents[2]
    spec = (repo / "examples/design/stiffness-vs-cost.yaml").read_text()
    spec = spec.replace("../../data/tricept-stiffness.yaml", str(repo / "data/tricept-stiffness.yaml"))
    spec = spec.replace("screening: 32, sampling: sobol, population: 16, generations: 4", "screening: 16, sampling: sobol, population: 8, generations: 2")
    path = write_spec(tmp_path, spec)
    doc = json.loads(run("design", path, "--out", tmp_path / "o", "--json").stdout)
    assert [o["name"] for o in doc["objectives"]] == ["min_stiffness", "cost"]
    assert doc["objectives"][0]["sense"] == "max" and doc["objectives"][0]["unit"] == "N/um"
    assert doc["constraints"]["min_stiffness"] == 18.0
    assert len(doc["front"]) >= 3
    for f in doc["front"][:3]:
        k = json.loads(run("stiffness", "--cube", "--config", tmp_path / "o" / f["config"], "--json").stdout)
        assert f["min_stiffness"]["value"] == k["min_translational_stiffness"]["value"] >= 18.0
        assert f["objectives"]["min_stiffness"] == f["min_stiffness"]["value"]
        assert f["min_stiffness"]["at"] == k["min_translational_stiffness"]["at"]
    lines = (tmp_path / "o" / "designs.csv").read_text().splitlines()
    header = lines[1].split(",")
    rows = [dict(zip(header, l.split(","))) for l in lines[2:]]
    weak = [r for r in rows if r["status"] == "ok" and float(r["min_stiffness"]) < 18.0]
    assert weak and all("min_stiffness" in r["constraint"] for r in weak)
    assert all(float(r["min_stiffness"]) >= 18.0 for r in rows if r["constraint"] == "")
    paper = write_spec(tmp_path, spec.replace("base: " + str(repo / "data/tricept-stiffness.yaml"), "base: paper"), "paper.yaml")
    p = run("design", paper, "--out", tmp_path / "p", ok=False)
    assert p.returncode == 2 and "min_stiffness: needs the base config's springs" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "p").exists()
