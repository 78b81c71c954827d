#!/usr/bin/python3
"""LinuxCNC itself, headless, drives the simulated deviated machine (data/tricept-full-deviated.yaml:
rod offsets and scales, so commanded and joint-to-joint lengths differ) through tricept_kins, by
tools/linuxcnc-run.sh, which samples the servo thread every cycle (1 ms). Checks:
  - the joints LinuxCNC commands in every cycle are the inverse kinematics of that cycle's axis
    position: equal to the Python module's `Machine.ik` (the command line's `ik` to the bit) on
    every sample and to `tricept-unc ik --json` on a few, within 1e-8 mm (the CSV keeps 1e-9 mm;
    the module computes the same doubles, so only the file's rounding remains);
  - the axes follow the programmed geometry (G0 and G1 lines, a G2 arc, a G3 helix, a G18 arc)
    within 1e-7 mm on every sample of each line, and every move's end point is reached; the
    program is in work coordinates (G54), its origin in the configuration's sim.var
    (make_config.py --work-offset), and `path --work-offset` reads it to the same machine points;
  - LinuxCNC's own forward kinematics through the module (its actual position at the end, from the
    joints' feedback) is the program's last point within 1e-9 mm;
  - a program whose arc leaves the stroke between in-stroke end points is stopped by LinuxCNC's
    soft limit on a joint (exit 3, its message), before the arc's end;
  - with a tool table (--tool-table) and T1 M6 G43 H1, LinuxCNC's tool offset o along Z reaches the
    module (motion.tooloffset.z): on every sample with the offset, the joints are the inverse
    kinematics of the tip (the axes less o e_z) with the tool lengthened by -o along its axis
    (Machine.ik of the config with that tool), within 1e-8 mm, and the tips follow the programmed
    lines and reach their end points, tilted; after G49 the plain kinematics again;
  - joint mode: M68 E3 Q1, M66 E0 L0 switch to identity kinematics (the axes are the joints, a
    G91 X3 moves rod A0 alone by 3 mm), Q0 back to the Tricept's for the next Cartesian move;
  - --setp tricept-kins.temperature=26: the joints are `tricept-unc ik --temperature 26`'s within
    1e-8 mm, every sample moved by more than 1 um from the reference temperature's;
  - a temperature out of its input's range set while the machine moves (--setp-at): LinuxCNC stops
    with "kinematicsInverse failed", the module's status is invalid_input and its failures counted,
    and no sample commands a pose of another machine: each is the IK of the axes at 20 degC or
    holds the joints before it;
  - rtapi_app refuses to load the module with a config that does not exist, or that its
    unprivileged uid may not read, with the reason in its message.
Usage: test_linuxcnc_run.py ROOT BUILD WORK"""
import json
import math
import os
import re
import subprocess
import sys

import numpy as np

root, build, work = sys.argv[1:4]
if not os.access("/usr/lib/linuxcnc/modules", os.W_OK):
    print("skipped: the run installs tricept_kins.so into /usr/lib/linuxcnc/modules (root)")
    sys.exit(77)
sys.path.insert(0, os.path.join(build, "python"))
import tricept  # noqa: E402

config = os.path.join(root, "data", "tricept-full-deviated.yaml")
unc = os.path.join(build, "tricept-unc")
env = dict(os.environ, TRICEPT_UNC=unc, TRICEPT_KINS=os.path.join(build, "linuxcnc", "tricept_kins.so"))
os.makedirs(work, exist_ok=True)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what, file=sys.stderr)


def run(program_lines, name, work_offset=None, options=(), machine_config=None):
    prog = os.path.join(work, name + ".ngc")
    with open(prog, "w") as f:
        f.write("\n".join(program_lines) + "\n")
    out = os.path.join(work, name + ".csv")
    for f in (out, out[:-4] + ".json"):
        if os.path.exists(f):
            os.remove(f)
    run_env = dict(env, TRICEPT_WORK_OFFSET=",".join("%g" % v for v in work_offset)) if work_offset else env
    p = subprocess.run([os.path.join(root, "tools", "linuxcnc-run.sh"), *options, machine_config or config, prog, out], env=run_env,
                       capture_output=True, text=True, timeout=600)
    print(name, "exit", p.returncode, p.stdout.strip(), p.stderr.strip())
    return p, out


machine = tricept.Machine.from_yaml(config)


def check_kinematics(d, name):
    ik = machine.ik(d[:, 1:4])
    ok = np.asarray(ik.status) <= 1  # ok or out_of_stroke: a pose
    check(ok.all(), "%s: every sampled position has a pose" % name)
    err = np.abs(ik.commanded - d[:, 4:7]).max()
    print("%s: %d cycles, joints against Machine.ik: worst %.3g mm" % (name, len(d), err))
    check(err <= 1e-8, "%s: the commanded joints are the inverse kinematics of the axes (worst %.3g mm)" % (name, err))
    for row in d[np.linspace(0, len(d) - 1, 5).astype(int)]:
        j = json.loads(subprocess.run([unc, "ik", "--json", "-c", config] + ["%.9f" % v for v in row[1:4]],
                                      capture_output=True, text=True).stdout)
        e = max(abs(a - b) for a, b in zip(j["commanded"], row[4:7]))
        check(e <= 1e-8, "%s: tricept-unc ik at (%g, %g, %g): %.3g mm from the joints" % (name, *row[1:4], e))


# --- a program of lines, arcs and a helix, in stroke ------------------------------------------
# Each move: (G-code, kind, end, extra): kinds "line"; "arc" with centre and plane normal axis;
# the helix's z runs with the angle.
moves = [
    ("G0 X0 Y0 Z700", "line", (0, 0, 700), None),
    ("G1 X40 Y0 Z700 F1500", "line", (40, 0, 700), None),
    ("G1 X40 Y40 Z720", "line", (40, 40, 720), None),
    ("G17 G2 X0 Y40 Z720 I-20 J0", "arc", (0, 40, 720), ((20, 40, 720), 2)),
    ("G3 X-40 Y0 Z680 I0 J-40", "arc", (-40, 0, 680), ((0, 0, None), 2)),
    ("G18 G2 X0 Z640 I40 K0", "arc", (0, 0, 640), ((0, 0, 680), 1)),
    ("G17 G1 X0 Y0 Z680", "line", (0, 0, 680), None),
]
# The program is in work coordinates: G54's origin at `work_offset` (machine frame), which the
# configuration's sim.var gives LinuxCNC (make_config.py --work-offset); its X, Y, Z words are the
# moves' machine points less the offset (I, J, K are relative to the start: unchanged). The axes
# sampled are in machine coordinates: the moves' points, as `path --work-offset` reads the program.
work_offset = (5.0, -4.0, 690.0)


def in_work_coordinates(code):
    return re.sub(r"([XYZ])(-?[0-9.]+)", lambda m: "%s%g" % (m.group(1), float(m.group(2)) - work_offset["XYZ".index(m.group(1))]), code)


program = ["G21 G90 G61 G54"] + [in_work_coordinates(m[0]) for m in moves] + ["M2"]
p, out = run(program, "program", work_offset)
prog_path = os.path.join(work, "program.ngc")
path_rows = subprocess.run([unc, "path", prog_path, "-c", config, "--work-offset", ",".join("%g" % v for v in work_offset)],
                           capture_output=True, text=True)
check(path_rows.returncode == 0, "path --work-offset reads the LinuxCNC program: " + path_rows.stderr.strip())
if path_rows.returncode == 0:
    rows = [r.split(",") for r in path_rows.stdout.splitlines()[1:]]
    ends = {}
    for r in rows:
        ends[int(r[0])] = np.array([float(v) for v in r[1:4]])  # a line's last point: its end
    worst_end = max(np.abs(ends[k + 2] - np.array(m[2], float)).max() for k, m in enumerate(moves))
    check(worst_end <= 5e-5, "path --work-offset: each line ends at its machine point (worst %.3g mm)" % worst_end)
check(p.returncode == 0, "the program runs to its end (exit %d)" % p.returncode)
if p.returncode == 0:
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    check_kinematics(d, "program")
    line = d[:, 10].astype(int)
    starts = [np.array(d[0, 1:4])] + [np.array(m[2], float) for m in moves[:-1]]

    def distance(k, pts):
        """Distance of points from move k's geometry (a line, or the circle or helix of an arc)."""
        code, kind, end, extra = moves[k]
        start, end = starts[k], np.array(end, float)
        if kind == "line":
            u = (end - start) / np.linalg.norm(end - start)
            rel = pts - start
            return np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)
        (cx, cy, cz), normal = extra
        c = np.array([cx, cy, cz if cz is not None else 0.0])
        ax = [i for i in range(3) if i != normal]
        r = np.hypot(*(start[ax] - c[ax]))
        radial = np.abs(np.hypot(pts[:, ax[0]] - c[ax[0]], pts[:, ax[1]] - c[ax[1]]) - r)
        if cz is None:  # the helix: z linear in the angle swept from the start
            a0 = math.atan2(start[1] - c[1], start[0] - c[0])
            a1 = np.unwrap([a0, math.atan2(end[1] - c[1], end[0] - c[0])])[1]
            a = np.unwrap(np.concatenate([[a0], np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])]))[1:]
            axial = np.abs(pts[:, 2] - (start[2] + (a - a0) / (a1 - a0) * (end[2] - start[2])))
        else:
            axial = np.abs(pts[:, normal] - c[normal])
        return np.maximum(radial, axial)

    # motion.program-line changes within a cycle of the move's start or end (a sample at rest on
    # the previous move's end, or a step into the next one, carries either number): a sample of a
    # line is on its move's geometry or on a neighbour's.
    worst_path = 0.0
    for k, (code, kind, end, extra) in enumerate(moves):
        n = k + 2  # the program's line number
        pts = d[line == n, 1:4]
        check(len(pts) > 0, "line %d (%s) was executed" % (n, code))
        if not len(pts):
            continue
        dist = np.min([distance(j, pts) for j in range(max(0, k - 1), min(len(moves), k + 2))], axis=0)
        own = distance(k, pts)
        check((own <= 1e-7).mean() >= 0.99, "line %d: its samples are on its own geometry (%.1f %%)" % (n, 100 * (own <= 1e-7).mean()))
        worst = dist.max()
        worst_path = max(worst_path, worst)
        check(worst <= 1e-7, "line %d (%s): the axes within 1e-7 mm of its geometry (worst %.3g mm)" % (n, code, worst))
        reach = np.linalg.norm(d[:, 1:4] - np.array(end, float), axis=1).min()
        check(reach <= 1e-9, "line %d: its end point reached (closest %.3g mm)" % (n, reach))
    print("program: the axes on the programmed geometry: worst %.3g mm" % worst_path)
    status = json.load(open(out[:-4] + ".json"))
    fk = np.linalg.norm(np.array(status["actual_position"]) - np.array(moves[-1][2], float))
    print("program: LinuxCNC's actual position at the end (FK of the feedback) off the last point by %.3g mm" % fk)
    check(fk <= 1e-9, "LinuxCNC's forward kinematics at the end is the last point (%.3g mm)" % fk)

# --- an arc that leaves the stroke between in-stroke end points ------------------------------
p, out = run(["G21 G90 G61", "G0 X0 Y0 Z700", "G1 X60 Y0 Z700 F3000", "G18 G3 X-60 Z700 I-60 K-50", "M2"], "beyond")
check(p.returncode == 3, "the arc beyond the stroke is stopped by LinuxCNC (exit %d, want 3)" % p.returncode)
check("soft limit" in p.stderr and "joint" in p.stderr, "LinuxCNC's soft-limit message: " + p.stderr.strip())
if os.path.exists(out):
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    check_kinematics(d, "beyond")
    check(np.linalg.norm(d[:, 1:4] - np.array([-60, 0, 700]), axis=1).min() > 1.0, "the arc's end is not reached")


# --- a tool table, G43 along the tilted tool's axis, joint mode --------------------------------
tools = os.path.join(work, "tools.tbl")
with open(tools, "w") as f:
    f.write("T1 P1 Z-40.000000 D10 ;40 mm longer than the config's tool\nT2 P2 Z-80.000000 D6 ;80 mm\n")
text = open(config).read()
q = np.array([0.003, -0.002, 100.004])
check("  tool: [0.003, -0.002, 100.004]\n" in text, "the deviated config's tool is the one this test lengthens")
longer = q + 40.0 * q / np.linalg.norm(q)
longer_yaml = os.path.join(work, "longer-tool.yaml")
with open(longer_yaml, "w") as f:
    f.write(text.replace("  tool: [0.003, -0.002, 100.004]\n", "  tool: [%.17g, %.17g, %.17g]\n" % tuple(longer)))
longer_machine = tricept.Machine.from_yaml(longer_yaml)
# At zero tilt (the point c + q + z e3), where G43 changes nothing but the rounding; tips in the
# cube moved 40 mm along z, tilted; back to zero tilt for G49; then joint mode.
tips = [(60, 40, 845), (-60, -50, 800), (0.009, -0.006, 825)]
tool_program = ["G21 G90 G61", "G0 X0.009 Y-0.006 Z785", "T1 M6", "G43 H1"] + \
    ["G1 X%g Y%g Z%g F1500" % t for t in tips] + \
    ["G49", "G0 X0.009 Y-0.006 Z785", "M68 E3 Q1", "M66 E0 L0", "G91 G1 X3 F300", "G90", "M68 E3 Q0", "M66 E0 L0",
     "G1 X20 Y10 Z790 F1500", "M2"]
p, out = run(tool_program, "tool", options=("--tool-table", tools))
check(p.returncode == 0, "the tool program runs to its end (exit %d)" % p.returncode)
if p.returncode == 0:
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    line, tool_z = d[:, 10].astype(int), d[:, 11]
    # Motion writes motion.tooloffset.z after its kinematics of the cycle: the module applies the
    # offset the sampler saw one cycle before (a change takes effect one servo cycle later, at rest).
    applied = np.concatenate([[0.0], tool_z[:-1]])
    with_tool = applied == -40.0
    check(with_tool.sum() > 1000 and set(np.unique(tool_z)) <= {0.0, -40.0}, "motion.tooloffset.z is -40 during G43 H1, else 0")
    tip = d[with_tool, 1:4] + np.array([0.0, 0.0, 40.0])
    ik = longer_machine.ik(tip)
    err = np.abs(ik.commanded - d[with_tool, 4:7]).max()
    print("tool: %d cycles with G43 H1: joints against the lengthened tool's IK of the tip: worst %.3g mm" % (with_tool.sum(), err))
    check(err <= 1e-8, "G43: the joints are the IK of the tip with the tool lengthened along its axis (worst %.3g mm)" % err)
    plain = machine.ik(d[with_tool, 1:4])
    check(np.abs(plain.commanded - d[with_tool, 4:7]).max() > 1.0, "G43: not the plain machine's joints of LinuxCNC's position")
    corners = [np.array([0.009, -0.006, 825.0])] + [np.array(t, float) for t in tips]

    def off_line(k, pts):
        a, b = corners[k], corners[k + 1]
        u = (b - a) / np.linalg.norm(b - a)
        rel = pts - a
        return np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)

    for k, t in enumerate(tips):
        pts = d[(line == 5 + k) & with_tool, 1:4] + np.array([0.0, 0.0, 40.0])
        # a sample carries its line's number or, within a cycle of its ends, a neighbour's
        off = np.min([off_line(j, pts) for j in range(max(0, k - 1), min(len(tips), k + 2))], axis=0).max() if len(pts) else np.inf
        reach = np.linalg.norm(d[with_tool, 1:4] + np.array([0.0, 0.0, 40.0]) - corners[k + 1], axis=1).min()
        check(off <= 1e-7 and reach <= 1e-9, "G43 line to %s: the tip on the line (worst %.3g mm), the end reached (%.3g mm)" % (t, off, reach))
    joint_mode = d[line == 12]
    check(len(joint_mode) > 100 and np.abs(joint_mode[:, 1:4] - joint_mode[:, 4:7]).max() == 0.0,
          "joint mode: the axes are the joints on every sample of G91 X3")
    if len(joint_mode):
        moved = joint_mode[-1, 4:7] - joint_mode[0, 4:7]
        check(abs(moved[0] - 3.0) < 0.01 and np.abs(moved[1:]).max() == 0.0, "joint mode: rod A0 alone moves, by 3 mm (%s)" % moved)
    back = d[line == 16]
    check(len(back) > 100, "after joint mode, the Cartesian move runs")
    if len(back):
        check_kinematics(back, "after joint mode")
        check(np.linalg.norm(d[:, 1:4] - np.array([20.0, 10.0, 790.0]), axis=1).min() <= 1e-9, "after joint mode: the Cartesian end point reached")
    print("tool: G43 along the tool's axis; joint mode for %d cycles; %d Cartesian cycles after" % (len(joint_mode), len(back)))

# --- the temperature pin set before homing -----------------------------------------------------
warm = os.path.join(work, "warm.yaml")
with open(warm, "w") as f:
    f.write(text.replace("    distribution: rectangular\n    expansion:", "    distribution: rectangular\n    sensor_uncertainty: 0.1\n    expansion:", 1))
p, out = run(["G21 G90 G61", "G1 X30 Y-20 Z800 F3000", "G1 X-40 Y30 Z760", "M2"], "warm",
             options=("--setp", "tricept-kins.temperature=26"), machine_config=warm)
check(p.returncode == 0, "the program at 26 degC runs to its end (exit %d)" % p.returncode)
if p.returncode == 0:
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    worst = 0.0
    for row in d[np.linspace(0, len(d) - 1, 6).astype(int)]:
        j = json.loads(subprocess.run([unc, "ik", "--json", "-c", warm, "--temperature", "26"] + ["%.9f" % v for v in row[1:4]],
                                      capture_output=True, text=True).stdout)
        worst = max(worst, max(abs(a - b) for a, b in zip(j["commanded"], row[4:7])))
    print("warm: %d cycles at 26 degC: joints against tricept-unc ik --temperature 26: worst %.3g mm" % (len(d), worst))
    check(worst <= 1e-8, "26 degC: the joints are ik --temperature 26's (worst %.3g mm)" % worst)
    cold = machine.ik(d[:, 1:4])
    check(np.abs(cold.commanded - d[:, 4:7]).min() > 1e-3, "26 degC: every joint moved by more than 1 um from 20 degC's")


# --- a temperature pin out of its range while the machine moves --------------------------------
p, out = run(["G21 G90 G61", "G1 X40 Y-30 Z800 F1200", "G1 X-40 Y30 Z760", "M2"], "bad-pin",
             options=("--setp-at", "1.0:tricept-kins.temperature=100"), machine_config=warm)
check(p.returncode == 3 and "kinematicsInverse failed" in p.stderr, "a temperature of 100 degC stops LinuxCNC (exit %d): %s" % (p.returncode, p.stderr.strip()))
if os.path.exists(out):
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    status = json.load(open(out[:-4] + ".json"))
    pins = status.get("pins", {})
    check(pins.get("tricept-kins.status") == "6" and int(pins.get("tricept-kins.failures", "0")) > 0,
          "the module's status is 6 (invalid input) and its failures counted: %s" % pins)
    ik = machine.ik(d[:, 1:4])
    own = np.abs(ik.commanded - d[:, 4:7]).max(axis=1) <= 1e-8
    held = np.concatenate([[False], np.abs(d[1:, 4:7] - d[:-1, 4:7]).max(axis=1) == 0.0])
    check((own | held).all(), "every sample's joints are the IK of its axes at 20 degC or the joints held (%d of %d not)" % ((~(own | held)).sum(), len(d)))
    check(np.linalg.norm(d[:, 1:4] - np.array([-40.0, 30.0, 760.0]), axis=1).min() > 1.0, "the program's end is not reached")
    print("bad-pin: stopped after %d cycles; %s failures counted" % (len(d), pins.get("tricept-kins.failures")))

# --- rtapi_app refuses a config it cannot read, saying why -------------------------------------
# rtapi_app runs as an unprivileged uid: its socket in a folder that uid can reach (/tmp), and a
# config in a folder it may not enter is "Permission denied", not "no such file".
import shutil
import tempfile
scratch = tempfile.mkdtemp(prefix="tricept-rtapi-", dir="/tmp")
os.chmod(scratch, 0o777)
private = tempfile.mkdtemp(prefix="tricept-private-", dir="/tmp")  # mode 0700, root's
shutil.copy(config, os.path.join(private, "machine.yaml"))
renv = dict(os.environ, RTAPI_UID=os.environ.get("RTAPI_UID", "65534"), RTAPI_FIFO_PATH=os.path.join(scratch, "fifo"))
for path, reason in ((os.path.join(scratch, "no-such-machine.yaml"), "(no such file)"),
                     (os.path.join(private, "machine.yaml"), "(Permission denied)")):
    p = subprocess.run(["rtapi_app", "load", "tricept_kins", "config=" + path], env=renv, capture_output=True, text=True, timeout=60)
    subprocess.run(["rtapi_app", "exit"], env=renv, capture_output=True, timeout=60)
    want = "tricept_kins: config=%s: %s: cannot open the config file %s" % (path, path, reason)
    check(p.returncode != 0 and want in p.stderr, "rtapi_app refuses the module (exit %d), want '%s': %s" % (p.returncode, want, p.stderr.strip()))
shutil.rmtree(scratch, ignore_errors=True)
shutil.rmtree(private, ignore_errors=True)

print("%d failed checks" % len(failures))
sys.exit(1 if failures else 0)
