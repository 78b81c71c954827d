#!/usr/bin/python3
"""The display of a headless LinuxCNC run (tools/linuxcnc-run.sh): reset the estop, machine on,
home, run [TRICEPT] PROGRAM in AUTO to its end, sampling the commanded and the actual positions of
the axes and the joints at every change of the status (about every servo cycle), then write
[TRICEPT] OUT as CSV and the outcome to [TRICEPT] LOG: "ok", or "error: " and LinuxCNC's message.
LinuxCNC runs this as `drive.py -ini FILE` and stops when it returns."""
import os
import sys
import time

import linuxcnc

TIMEOUT = 600.0  # s: a run that takes longer is stopped (a hung run must not hang CI)


def main():
    ini_path = sys.argv[sys.argv.index("-ini") + 1]
    ini = linuxcnc.ini(ini_path)
    program, out, log = (ini.find("TRICEPT", k) for k in ("PROGRAM", "OUT", "LOG"))
    s, c, e = linuxcnc.stat(), linuxcnc.command(), linuxcnc.error_channel()
    errors = []

    def drain():
        while True:
            m = e.poll()
            if not m:
                return
            kind, text = m
            if kind in (linuxcnc.NML_ERROR, linuxcnc.OPERATOR_ERROR):
                errors.append(text.strip())

    def finish(outcome):
        with open(log + ".part", "w") as f:
            f.write(outcome + "\n")
        os.replace(log + ".part", log)
        c.state(linuxcnc.STATE_ESTOP)
        return 0

    def wait(cond, what, limit=30.0):
        t0 = time.monotonic()
        while time.monotonic() - t0 < limit:
            s.poll()
            drain()
            if cond():
                return True
            time.sleep(0.002)
        errors.append("timed out: " + what)
        return False

    c.state(linuxcnc.STATE_ESTOP_RESET)
    c.state(linuxcnc.STATE_ON)
    if not wait(lambda: s.task_state == linuxcnc.STATE_ON, "machine on"):
        return finish("error: " + "; ".join(errors))
    c.mode(linuxcnc.MODE_MANUAL)
    c.wait_complete()
    c.home(-1)
    if not wait(lambda: all(s.homed[i] for i in range(s.joints)), "homing"):
        return finish("error: " + "; ".join(errors))
    c.mode(linuxcnc.MODE_AUTO)
    c.wait_complete()
    c.program_open(program)
    c.wait_complete()
    drain()
    if errors:
        return finish("error: " + "; ".join(errors))
    rows = []
    t0 = time.monotonic()
    c.auto(linuxcnc.AUTO_RUN, 0)
    started = False
    last = None
    while time.monotonic() - t0 < TIMEOUT:
        s.poll()
        drain()
        sample = (tuple(s.position[:3]), tuple(s.joint_position[:3]), tuple(s.actual_position[:3]),
                  tuple(s.joint_actual_position[:3]))
        if sample != last:
            rows.append((time.monotonic() - t0,) + sample[0] + sample[1] + sample[2] + sample[3])
            last = sample
        if s.interp_state != linuxcnc.INTERP_IDLE:
            started = True
        elif started or time.monotonic() - t0 > 2.0:
            break
        if errors:
            break
        time.sleep(0.0005)
    else:
        errors.append("timed out: the program ran beyond %g s" % TIMEOUT)
    s.poll()
    drain()
    with open(out + ".part", "w") as f:
        f.write("t,x,y,z,j0,j1,j2,ax,ay,az,aj0,aj1,aj2\n")
        for r in rows:
            f.write("%.6f," % r[0] + ",".join("%.17g" % v for v in r[1:]) + "\n")
    os.replace(out + ".part", out)
    return finish("error: " + "; ".join(errors) if errors else "ok")


if __name__ == "__main__":
    sys.exit(main())
