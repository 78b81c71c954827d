#!/usr/bin/env bash
# Runs every command of tricept-unc on the paper's and the full config and stores what each prints
# (stdout, and the files `maps` writes) in OUT, one file per command; tools/compare-outputs.py
# then compares two such folders (byte-identical, or numbers within 1e-12 relative).
#   tools/capture-outputs.sh BINARY OUT
set -euo pipefail
bin=$(realpath "$1"); mkdir -p "$2"; out=$(realpath "$2")
cd "$(dirname "$0")/.."  # the configs by their paths in the repository: outputs name them
paper=data/tricept-paper.yaml
full=data/tricept-full.yaml
run() {  # name, args...
  local name=$1; shift
  local rc=0
  "$bin" "$@" > "$out/$name.out" 2> "$out/$name.err" || rc=$?
  echo "$rc" > "$out/$name.rc"
}
for cfg in paper full; do
  c=${!cfg}
  run "$cfg-ik" ik 2 0 685 -c "$c"
  run "$cfg-ik-json" ik 30 -20 700 -c "$c" --json
  run "$cfg-fk" fk 700 700 700 -c "$c"
  run "$cfg-fk-json" fk 650 720 690 -c "$c" --json
  run "$cfg-point" point 2 0 685 -c "$c"
  run "$cfg-point-json" point 30 -20 700 -c "$c" --json
  run "$cfg-point-bad" point 0 300 0 -c "$c"
  run "$cfg-sweep" sweep -c "$c" --threads 2
  run "$cfg-sweep-json" sweep -c "$c" --json --grid 24 --threads 2
  run "$cfg-sweep-base" sweep -c "$c" --method base --json --grid 16 --threads 2
  run "$cfg-cube" cube -c "$c"
  run "$cfg-cube-json" cube -c "$c" --json
  run "$cfg-cube-check" cube -c "$c" --check --json
  run "$cfg-mc" mc 2 0 685 -c "$c" --trials 20000 --json
  run "$cfg-mc-adaptive" mc 30 -20 700 -c "$c" --json
  run "$cfg-mc-cube" mc -c "$c" --cube --trials 5000 --json
  run "$cfg-budget" budget 2 0 685 -c "$c" --json
  run "$cfg-budget-cube" budget -c "$c" --cube --json --grid 5
  maps="$out/$cfg-maps.d"; rm -rf "$maps"
  run "$cfg-maps" maps -c "$c" --out "$maps" --grid 12 --face-grid 9 --no-plots --json --threads 2
  sed -i "s#$maps#MAPS#g" "$out/$cfg-maps.out"
done
run paper-certify certify -c "$paper" --tol 1e-2 --json --threads 2
run paper-certify-table certify -c "$paper" --tol 1e-2 --threads 2
# certify's timing fields change from run to run
for f in "$out"/paper-certify*.out; do sed -i -E 's/("seconds": )[0-9.e+-]+/\1T/; s/("boxes_per_second": )[0-9.e+-]+/\1T/; s/[0-9.]+ s, [0-9.]+ boxes\/s/T/; s/[0-9.]+ k?boxes\/s/T/; s/ in [0-9.]+ s / in T s /' "$f"; done
# path: a CSV with a tolerance (the column `over` and the worst stretch) and G-code with arcs
# (the fuzz corpus' files without their two option bytes, at a fixed place: outputs name them).
inputs=/tmp/tricept-capture-inputs
mkdir -p "$inputs"
tail -c +3 fuzz/corpus/path/csv-basic > "$inputs/basic.csv"
tail -c +3 fuzz/corpus/path/gcode-arcs > "$inputs/arcs.nc"
run paper-path-csv path "$inputs/basic.csv" --tolerance 10.17 --densify 5
run paper-path-gcode path "$inputs/arcs.nc" --tolerance 10.17 --json -o "$out/paper-path-gcode.csv"
run full-path-csv path "$inputs/basic.csv" -c "$full" --tolerance 12
# calibration: plan, simulate (machine and instrument frames, a tracker, temperatures), calibrate
# (text and JSON, the calibrated config), and the report on the paper machine with a calibration.
run paper-plan plan --poses 12 --candidates 300 --random-plans 3 -o "$out/paper-plan.csv"
run paper-plan-json plan --poses 10 --candidates 200 --random-plans 2 --frame instrument --json
run full-simulate simulate -c "$full" --truth data/tricept-full-deviated.yaml --poses 40 --noise 0.002 -o "$out/full-sim.csv"
run full-simulate-inst simulate -c "$full" --truth data/tricept-full-deviated.yaml --plan "$out/paper-plan.csv" \
  --frame instrument --registration 0.001,-0.002,0.0005,3,-2,1 --tracker 1500,0,600 --tracker-range 10,0.4 \
  --tracker-transverse 5,5 --temperature-range 18,24
run full-calibrate calibrate "$out/full-sim.csv" -c "$full" -o "$out/full-calibrated.yaml"
run full-calibrate-json calibrate "$out/full-sim.csv" -c "$full" --json --prior --loss huber:3
run full-calibrate-inst calibrate "$out/full-simulate-inst.out" -c "$full" --frame instrument --json
run paper-calibrate-bad calibrate /nonexistent.csv
run paper-report report --out "$out/paper-report.html" --mc-trials 2000 --calibration "$out/full-calibrate-json.out"
# the report's provenance: the time, the host and the command line change from run to run
sed -i -E "s#$out#OUT#g; s/[0-9]{4}-[0-9]{2}-[0-9]{2}[T ][0-9:]+(Z| UTC)?/DATE/g; s/[0-9.]+ s\b/T s/g" "$out/paper-report.html" "$out/paper-report.out"
# timings change from run to run; the output folder is named in some outputs
sed -i -E 's/("(seconds|solve|covariance)": )[0-9.e+-]+,?$/\1T/; s/^solve [0-9.]+ s, covariance [0-9.]+ s$/solve T s, covariance T s/; s/ exchanges, [0-9.]+ s$/ exchanges, T s/' \
  "$out"/paper-plan*.out "$out"/full-calibrate*.out
grep -rlF "$out" "$out" | xargs -r sed -i "s#$out#OUT#g"
