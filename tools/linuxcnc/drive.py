#!/usr/bin/python3
"""The display of a headless LinuxCNC run (tools/linuxcnc-run.sh): reset the estop, machine on,
home, run [TRICEPT] PROGRAM in AUTO to its end with the servo thread's sampler enabled (HAL,
[TRICEPT] SAMPLES = 1), then write [TRICEPT] LOG (JSON): "outcome" ("ok", or "error: " and
LinuxCNC's messages), the status at the end (commanded and actual positions, the joints) and the
module's pins ("pins": tricept-kins.* by name). [TRICEPT] SETP_AT = "SECONDS PIN=VALUE" (lines
of the INI, repeatable): the pin set that long after the program started (a sensor's reading
that changes while the machine moves).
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
    scheduled = []
    for item in ini.findall("TRICEPT", "SETP_AT") or []:
        seconds, assignment = item.split(None, 1)
        pin, value = assignment.split("=", 1)
        scheduled.append([float(seconds), pin, value])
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
        for item in scheduled:
            if item[0] is not None and time.monotonic() - t0 >= item[0]:
                subprocess.run(["halcmd", "setp", item[1], item[2]], check=True)
                state.setdefault("set_at", []).append({"pin": item[1], "value": item[2], "seconds": time.monotonic() - t0})
                item[0] = None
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
    shown = subprocess.run(["halcmd", "-s", "show", "pin", "tricept-kins."], capture_output=True, text=True).stdout
    state["pins"] = {f[4]: f[3] for f in (line.split() for line in shown.splitlines()) if len(f) >= 5}
    return finish("error: " + "; ".join(errors) if errors else "ok")


if __name__ == "__main__":
    sys.exit(main())
