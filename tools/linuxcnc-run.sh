#!/usr/bin/env bash
# tools/linuxcnc-run.sh [--setp PIN=VALUE]... [--tool-table FILE] CONFIG.yaml PROGRAM.ngc OUT.csv:
# LinuxCNC 2.9 itself, headless, runs
# PROGRAM on the simulated Tricept of CONFIG (a tricept config, or `paper`) with the kinematics
# module tricept_kins, and OUT gets what the servo thread computed in every cycle (1 ms) of the
# program's run, sampled in the thread itself (HAL's sampler and halsampler):
#   t [s], x y z: the axes' commanded position [mm] (axis.L.pos-cmd),
#   j0 j1 j2: the joints' commands from the module's inverse kinematics of that position
#     (joint.N.coarse-pos-cmd: the commanded lengths of A0 A1 A-1 [mm]),
#   fj0 fj1 fj2: the joints' feedback (joint.N.pos-fb: the command after the joints'
#     interpolation, a few cycles later: the simulated drives follow it exactly),
#   line: the program's line that motion executes (motion.program-line; 0 outside the program),
#   tool_z: the tool offset along Z in force [mm] (motion.tooloffset.z: G43's, 0 after G49).
# OUT's name with .json: the outcome and LinuxCNC's status at the end (its commanded and actual
# position: the forward kinematics of the joints' feedback).
# --setp PIN=VALUE (repeatable) sets a tricept-kins pin when HAL loads, before homing (e.g.
# tricept-kins.temperature=26); --setp-at SECONDS:PIN=VALUE sets one that long after the program
# started (run.json's "set_at"; "pins": the module's pins at the end); --tool-table FILE is
# LinuxCNC's tool table for the run (T1 M6
# G43 H1 then lengthens the tool along its axis: docs/controller.md).
# Exit 0 when the program ran to its end; 3 when LinuxCNC stopped it with an error (printed:
# e.g. a move beyond a rod's stroke); 2 for bad arguments; 1 when LinuxCNC could not run.
# Environment: TRICEPT_WORK_OFFSET (G54's origin X,Y,Z [mm] in the machine frame, or center: the
# largest cube's centre; written into LinuxCNC's sim.var; default none, G54 the machine frame),
# TRICEPT_UNC (the command line; default build/tricept-unc, else on PATH),
# TRICEPT_KINS (the module to run; default build/linuxcnc/tricept_kins.so, else the installed
# one). LinuxCNC loads modules only from its modules folder: the module is copied there (root).
# As root LinuxCNC's rtapi_app needs an unprivileged uid (RTAPI_UID, default 65534) and a socket
# folder that uid can write (RTAPI_FIFO_PATH, here in the run's scratch folder).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
usage() { echo "usage: $0 [--setp PIN=VALUE]... [--setp-at SECONDS:PIN=VALUE]... [--tool-table FILE] CONFIG.yaml|paper PROGRAM.ngc OUT.csv" >&2; exit 2; }
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --setp) [ $# -ge 2 ] || usage; extra+=(--setp "$2"); shift 2 ;;
    --setp-at) [ $# -ge 2 ] || usage; extra+=(--setp-at "$2"); shift 2 ;;
    --tool-table) [ $# -ge 2 ] || usage; [ -r "$2" ] || { echo "linuxcnc-run: --tool-table: $2: cannot read it" >&2; exit 2; }
                  extra+=(--tool-table "$2"); shift 2 ;;
    --*) echo "linuxcnc-run: $1: unknown option" >&2; usage ;;
    *) break ;;
  esac
done
[ $# -eq 3 ] || usage
config=$1 program=$2 out=$3
[ "$config" = paper ] || [ -r "$config" ] || { echo "linuxcnc-run: $config: cannot read the config" >&2; exit 2; }
[ -r "$program" ] || { echo "linuxcnc-run: $program: cannot read the program" >&2; exit 2; }
[ -d "$(dirname "$out")" ] || { echo "linuxcnc-run: $out: no such folder" >&2; exit 2; }
command -v linuxcnc > /dev/null || { echo "linuxcnc-run: linuxcnc not found (Debian: apt-get install linuxcnc-uspace)" >&2; exit 1; }
unc=${TRICEPT_UNC:-$root/build/tricept-unc}
[ -x "$unc" ] || unc=$(command -v tricept-unc) || { echo "linuxcnc-run: tricept-unc not found (TRICEPT_UNC)" >&2; exit 1; }
modules=/usr/lib/linuxcnc/modules
kins=${TRICEPT_KINS:-$root/build/linuxcnc/tricept_kins.so}
if [ -f "$kins" ]; then
  if ! cmp -s "$kins" "$modules/tricept_kins.so"; then
    install -m 644 "$kins" "$modules/tricept_kins.so.part" && mv "$modules/tricept_kins.so.part" "$modules/tricept_kins.so" \
      || { echo "linuxcnc-run: cannot install $kins into $modules (root?)" >&2; exit 1; }
  fi
elif [ ! -f "$modules/tricept_kins.so" ]; then
  echo "linuxcnc-run: no tricept_kins.so (TRICEPT_KINS, or cmake --install with the prefix /usr)" >&2; exit 1
fi
work=$(mktemp -d /tmp/tricept-linuxcnc.XXXXXX)
[ -n "${TRICEPT_LINUXCNC_KEEP:-}" ] || trap 'rm -rf "$work"' EXIT  # TRICEPT_LINUXCNC_KEEP=1: keep the scratch folder
chmod 755 "$work"
abs() { case $1 in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
# The module reads the config as rtapi_app's unprivileged uid, which may not enter the folder it is
# in: a copy in the scratch folder, readable by all, is what the INI names.
machine=paper
if [ "$config" != paper ]; then
  machine=$work/machine.yaml
  cp "$config" "$machine" && chmod 644 "$machine"
fi
/usr/bin/python3 "$here/linuxcnc/make_config.py" --tricept-unc "$unc" --config "$machine" \
  ${TRICEPT_WORK_OFFSET:+--work-offset "$TRICEPT_WORK_OFFSET"} ${extra[@]+"${extra[@]}"} --dir "$work" --display "$here/linuxcnc/drive.py" --program "$(abs "$program")" --log "$work/run.json" --samples "$work/samples.txt"
chmod 777 "$work"  # rtapi_app (uid RTAPI_UID) binds its socket here
export RTAPI_UID=${RTAPI_UID:-65534} RTAPI_FIFO_PATH=$work/rtapi_fifo
# A run's own home folder: the linuxcnc script keeps its print and debug files there on failure.
( cd "$work" && HOME=$work timeout 900 linuxcnc "$work/tricept.ini" > "$work/linuxcnc.out" 2>&1 ) || true
if [ ! -f "$work/run.json" ]; then
  echo "linuxcnc-run: LinuxCNC did not run the program; its output:" >&2
  tail -n 30 "$work/linuxcnc.out" >&2
  for f in "$work/linuxcnc_print.txt" "$work/linuxcnc_debug.txt"; do [ -f "$f" ] && tail -n 20 "$f" >&2; done
  exit 1
fi
# halsampler's lines "N x y z j0 j1 j2 fj0 fj1 fj2 [um] LINE TOOL_Z [mm]", one per servo cycle
# (1 ms), into the CSV [mm], to 1e-9 mm.
/usr/bin/python3 - "$work/samples.txt" "$out.part" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
with open(sys.argv[2], "w") as f:
    f.write("t,x,y,z,j0,j1,j2,fj0,fj1,fj2,line,tool_z\n")
    n0 = int(rows[0][0]) if rows else 0
    for r in rows:
        if len(r) != 12:
            sys.exit("linuxcnc-run: a sample line of %d fields" % len(r))
        f.write("%.3f," % ((int(r[0]) - n0) * 1e-3) + ",".join("%.9f" % (float(v) * 1e-3) for v in r[1:10]) + "," + r[10] + "," + r[11] + "\n")
PY
mv "$out.part" "$out"
cp "$work/run.json" "${out%.csv}.json"
outcome=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["outcome"])' "$work/run.json")
if [ "$outcome" = ok ]; then
  echo "linuxcnc-run: $program ran to its end: $(($(wc -l < "$out") - 1)) servo cycles in $out"
  exit 0
fi
echo "linuxcnc-run: $program: LinuxCNC stopped: ${outcome#error: }" >&2
exit 3
