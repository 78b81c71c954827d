#!/usr/bin/python3
"""The display of a headless LinuxCNC run (tools/linuxcnc-run.sh): reset the estop, machine on,
home, run [TRICEPT] PROGRAM in AUTO to its end with the servo thread's sampler enabled (HAL,
[TRICEPT] SAMPLES = 1), then write [TRICEPT] LOG (JSON): "outcome" ("ok", or "error: " and
LinuxCNC's messages) and the status at the end (commanded and actual positions, the joints).
LinuxCNC runs this as `drive.py -ini FILE` and stops when it returns."""
import json
import os
import subprocess
import sys
import time

import linuxcnc

TIMEOUT = 600.0  # s: a run that takes longer is stopped (a hung run must not hang CI)


def main():
    ini_path = sys.argv[sys.argv.index("-ini") + 1]
    ini = linuxcnc.ini(ini_path)
    program, log = (ini.find("TRICEPT", k) for k in ("PROGRAM", "LOG"))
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

    state = {}

    def finish(outcome):
        state["outcome"] = outcome
        with open(log + ".part", "w") as f:
            json.dump(state, f, indent=1)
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
    sampling = ini.find("TRICEPT", "SAMPLES") == "1"
    if sampling:
        subprocess.run(["halcmd", "setp", "sampler.0.enable", "1"], check=True)
    t0 = time.monotonic()
    c.auto(linuxcnc.AUTO_RUN, 0)
    started = False
    while time.monotonic() - t0 < TIMEOUT:
        s.poll()
        drain()
        if s.interp_state != linuxcnc.INTERP_IDLE:
            started = True
        elif started or time.monotonic() - t0 > 2.0:
            break
        if errors:
            break
        time.sleep(0.002)
    else:
        errors.append("timed out: the program ran beyond %g s" % TIMEOUT)
    time.sleep(0.05)  # the last cycles into the sampler
    if sampling:
        subprocess.run(["halcmd", "setp", "sampler.0.enable", "0"], check=True)
    s.poll()
    drain()
    state["position"] = list(s.position[:3])
    state["actual_position"] = list(s.actual_position[:3])
    state["joint_actual_position"] = list(s.joint_actual_position[:3])
    return finish("error: " + "; ".join(errors) if errors else "ok")


if __name__ == "__main__":
    sys.exit(main())
