#!/usr/bin/python3
"""A LinuxCNC 2.9 configuration (INI + HAL) for a Tricept driven by tricept_kins.

Usage: make_config.py --tricept-unc PATH --config CONFIG --dir DIR [--display SCRIPT]
                      [--work-offset X,Y,Z|center] [--tool-table FILE] [--setp PIN=VALUE ...]
                      [--program P --log LOG.json --samples FILE]

From the machine's config, through the command line (`cube --json`, `ik --json`):
  - joints 0-2 the commanded lengths of A0, A1, A-1; their MIN_LIMIT and MAX_LIMIT the commanded
    lengths at the stroke's ends (a calibrated machine's rod offsets and scales included), so that
    LinuxCNC refuses a move that leaves the stroke;
  - the home: every joint at its commanded length at the centre of the largest cube inside the
    workspace (homed where it stands: HOME_SEARCH_VEL = 0, as a machine with absolute encoders);
  - the axes' limits wide (the centre +- the longest stroke): the joints' are the machine's;
  - G54's origin (the work offset) in sim.var, LinuxCNC's parameter file: --work-offset X,Y,Z [mm,
    in the machine frame], or `center` for the largest cube's centre; without it the file is
    empty and G54 is the machine frame. `compensate` and `path` take the same origin from
    --work-offset X,Y,Z (or from the program's G10 L2 P1);
  - the tool table: --tool-table FILE (LinuxCNC's format, copied as DIR/tool.tbl), else empty;
    motion.tooloffset.z drives tricept-kins.tool-length, so that G43 lengthens the tool along its
    axis (docs/controller.md; a longer tool has Z = -L, the machine's z pointing to the work);
  - joint mode: motion.analog-out-03 drives motion.switchkins-type (M68 E3 Q1, then M66 E0 L0 to
    synchronise: the axes are the joints; Q0 back to the Tricept's kinematics);
  - --setp PIN=VALUE (repeatable): a tricept-kins pin set when HAL loads, before the machine is
    homed (e.g. tricept-kins.temperature=21.5); --setp-at SECONDS:PIN=VALUE: set by the display
    script that long after the program started (drive.py; [TRICEPT] SETP_AT).
Writes DIR/tricept.ini, DIR/tricept.hal, DIR/sim.var, DIR/tool.tbl.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HAL = """# tricept_kins on a simulated machine: each joint's command is its feedback.
loadrt [KINS]KINEMATICS
loadrt [EMCMOT]EMCMOT servo_period_nsec=[EMCMOT]SERVO_PERIOD num_joints=[KINS]JOINTS
addf motion-command-handler servo-thread
addf motion-controller servo-thread
net j0 joint.0.motor-pos-cmd => joint.0.motor-pos-fb
net j1 joint.1.motor-pos-cmd => joint.1.motor-pos-fb
net j2 joint.2.motor-pos-cmd => joint.2.motor-pos-fb
net estop-loop iocontrol.0.user-enable-out => iocontrol.0.emc-enable-in
net tool-prep-loop iocontrol.0.tool-prepare => iocontrol.0.tool-prepared
net tool-change-loop iocontrol.0.tool-change => iocontrol.0.tool-changed
# G43's offset along Z to the module, which applies it along the tool's axis.
net tool-offset-z motion.tooloffset.z => tricept-kins.tool-length
# Joint mode: M68 E3 Q1 (then M66 E0 L0) switches to identity kinematics, Q0 back.
net kinstype-select motion.analog-out-03 => motion.switchkins-type
"""

# Every servo cycle, after motion: the axes' commanded position, the joints' commands from the
# inverse kinematics of that very position (coarse-pos-cmd: before the joints' interpolation,
# which delays pos-cmd by a few cycles) and the joints' feedback, each in um (x 1000: halsampler
# prints 6 decimals, so the file keeps 1e-9 mm). The display script enables it for the
# program's run only. Then the program's line that motion executes (motion.program-line), and
# last the tool offset along Z in force (motion.tooloffset.z [mm]).
SAMPLER = """loadrt scale count=9
loadrt sampler depth=65536 cfg=fffffffffsf
""" + "".join("addf scale.%d servo-thread\nsetp scale.%d.gain 1000\nnet s%d-in %s => scale.%d.in\n"
              "net s%d-out scale.%d.out => sampler.0.pin.%d\n" % (k, k, k, pin, k, k, k, k)
              for k, pin in enumerate(["axis.x.pos-cmd", "axis.y.pos-cmd", "axis.z.pos-cmd",
                                       "joint.0.coarse-pos-cmd", "joint.1.coarse-pos-cmd", "joint.2.coarse-pos-cmd",
                                       "joint.0.pos-fb", "joint.1.pos-fb", "joint.2.pos-fb"])) + """net line motion.program-line => sampler.0.pin.9
net tool-offset-z => sampler.0.pin.10
addf sampler.0 servo-thread
setp sampler.0.enable 0
loadusr sh %s
"""


def run_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0,):
        sys.exit("make_config: %s: %s" % (" ".join(cmd), (p.stderr.strip() or "exit %d" % p.returncode)))
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tricept-unc", required=True)
    ap.add_argument("--config", required=True, help="the machine's config (YAML), or paper")
    ap.add_argument("--dir", required=True)
    ap.add_argument("--display", default="")
    ap.add_argument("--work-offset", default="", help="G54's origin X,Y,Z [mm] in the machine frame, or center")
    ap.add_argument("--tool-table", default="", help="LinuxCNC's tool table to copy as tool.tbl")
    ap.add_argument("--setp", action="append", default=[], help="PIN=VALUE: a module pin set when HAL loads")
    ap.add_argument("--setp-at", action="append", default=[], help="SECONDS:PIN=VALUE: set by the display that long after the program starts")
    ap.add_argument("--program", default="")
    ap.add_argument("--log", default="")
    ap.add_argument("--samples", default="", help="sample the servo thread into this file (halsampler)")
    a = ap.parse_args()
    config = a.config if a.config == "paper" else os.path.abspath(a.config)
    c_opt = [] if config == "paper" else ["-c", config]
    cube = run_json([a.tricept_unc, "cube", "--json"] + c_opt)
    centre = cube["cube"]["center"]
    stroke = cube["stroke"]
    limits = cube.get("commanded_stroke", [stroke, stroke, stroke])
    ik = run_json([a.tricept_unc, "ik", "--json"] + c_opt + ["%.17g" % v for v in centre])
    home = ik.get("commanded", ik["rods"])
    offset = None
    if a.work_offset == "center":
        offset = centre
    elif a.work_offset:
        try:
            offset = [float(v) for v in a.work_offset.split(",")]
        except ValueError:
            offset = []
        if len(offset) != 3 or not all(math.isfinite(v) and abs(v) <= 1e6 for v in offset):
            sys.exit("make_config: --work-offset: expected X,Y,Z [mm] (finite, within 1e6) or center, got '%s'" % a.work_offset)
    def assignment(item, flag):
        pin, eq, value = item.partition("=")
        try:
            ok = eq and pin.startswith("tricept-kins.") and " " not in pin and math.isfinite(float(value))
        except ValueError:
            ok = False
        if not ok:
            sys.exit("make_config: %s: expected tricept-kins.PIN=VALUE (a finite number), got '%s'" % (flag, item))
        return pin, value

    setp = [assignment(item, "--setp") for item in a.setp]
    setp_at = []
    for item in a.setp_at:
        seconds, colon, rest = item.partition(":")
        try:
            ok = colon and math.isfinite(float(seconds)) and float(seconds) >= 0
        except ValueError:
            ok = False
        if not ok:
            sys.exit("make_config: --setp-at: expected SECONDS:tricept-kins.PIN=VALUE, got '%s'" % item)
        setp_at.append((float(seconds), "%s=%s" % assignment(rest, "--setp-at")))
    tools = ""
    if a.tool_table:
        try:
            tools = open(a.tool_table).read()
        except OSError as e:
            sys.exit("make_config: --tool-table: %s: %s" % (a.tool_table, e.strerror))
    reach = stroke[1]
    lines = []
    w = lines.append
    w("# LinuxCNC 2.9: a Tricept with the kinematics module tricept_kins (docs/controller.md).")
    w("# Written by tools/linuxcnc/make_config.py from %s." % config)
    w("[EMC]\nVERSION = 1.1\nMACHINE = tricept\n")
    w("[DISPLAY]\nDISPLAY = %s\n" % (a.display or "axis"))
    w("[TASK]\nTASK = milltask\nCYCLE_TIME = 0.001\n")
    w("[RS274NGC]\nPARAMETER_FILE = sim.var\n")
    w("[EMCIO]\nEMCIO = io\nCYCLE_TIME = 0.100\nTOOL_TABLE = tool.tbl\n")
    w("[EMCMOT]\nEMCMOT = motmod\nSERVO_PERIOD = 1000000\nCOMM_TIMEOUT = 1.0\n")
    w("[HAL]\nHALFILE = tricept.hal\n")
    w("[TRAJ]\nCOORDINATES = XYZ\nLINEAR_UNITS = mm\nANGULAR_UNITS = degree\n"
      "DEFAULT_LINEAR_VELOCITY = 20\nMAX_LINEAR_VELOCITY = 50\nMAX_LINEAR_ACCELERATION = 500\n")
    w("[KINS]\nJOINTS = 3\nKINEMATICS = tricept_kins config=%s\n" % config)
    for k, axis in enumerate("XYZ"):
        w("[AXIS_%s]\nMIN_LIMIT = %.6f\nMAX_LIMIT = %.6f\nMAX_VELOCITY = 50\nMAX_ACCELERATION = 500\n"
          % (axis, centre[k] - reach, centre[k] + reach))
    for i in range(3):
        w("[JOINT_%d]\n# rod %s: commanded lengths [mm]; the limits are the stroke's ends\nTYPE = LINEAR\n"
          "MIN_LIMIT = %.9f\nMAX_LIMIT = %.9f\nMAX_VELOCITY = 100\nMAX_ACCELERATION = 1000\n"
          "FERROR = 1\nMIN_FERROR = 1\nHOME = %.9f\nHOME_OFFSET = %.9f\nHOME_SEARCH_VEL = 0\n"
          "HOME_LATCH_VEL = 0\nHOME_SEQUENCE = 0\n" % (i, ["A0", "A1", "A-1"][i], limits[i][0], limits[i][1], home[i], home[i]))
    if a.program or a.log:
        w("[TRICEPT]\n# read by the display script tools/linuxcnc/drive.py\nPROGRAM = %s\nLOG = %s\nSAMPLES = %d\n"
          % (os.path.abspath(a.program), os.path.abspath(a.log), 1 if a.samples else 0)
          + "".join("SETP_AT = %g %s\n" % (t, rest) for t, rest in setp_at))
    os.makedirs(a.dir, exist_ok=True)
    with open(os.path.join(a.dir, "tricept.ini"), "w") as f:
        f.write("\n".join(lines))
    with open(os.path.join(a.dir, "tricept.hal"), "w") as f:
        f.write(HAL)
        for pin, value in setp:
            f.write("setp %s %s\n" % (pin, value))
        if a.samples:
            script = os.path.join(os.path.abspath(a.dir), "sampler.sh")
            f.write(SAMPLER % script)
    if a.samples:
        with open(script, "w") as f:  # halcmd keeps the quotes of a loadusr argument: a script
            f.write("exec halsampler -t > '%s'\n" % os.path.abspath(a.samples))
    with open(os.path.join(a.dir, "sim.var"), "w") as f:
        if offset is not None:  # 5220: the coordinate system in use (1 = G54); 5221-5223: G54's X, Y, Z
            f.write("5220\t1.000000\n" + "".join("%d\t%.6f\n" % (5221 + k, offset[k]) for k in range(3)))
    with open(os.path.join(a.dir, "tool.tbl"), "w") as f:
        f.write(tools)


if __name__ == "__main__":
    main()
