#!/usr/bin/env bash
# The calibration examples (issue: ddem-calibrate): each target file's description says what it is.
#
# Reproduces: calibrations of a sandstone-like rock, of the seed sample's own material (kt/kn = 0.5
#   recovered), of a nu = 0.35 target that needs DDEM (a family, picked with kt/kn known), of an
#   infeasible target (exit 4, reachable range), and of a target given by wave speeds; each
#   verified by direct simulation (static cells and wave tests), with the time of each stage.
# Run:    bash studies/targets/run.sh   (after the build; uses the shipped tables in results/tables,
#         or the folder given as first argument)
# Writes: results/calibrate/<target>/ (calibrated.json, scene.json, target.json; infeasible.json for
#         the infeasible one) and prints each summary.
set -uo pipefail
cd "$(dirname "$0")/../.."
tables=()
[ $# -ge 1 ] && tables=(--tables "$1")
mkdir -p results/calibrate
for t in sandstone seed-material ddem-nu035 wave-speeds infeasible; do
  echo "== $t"
  ./build/src/ddem-calibrate "studies/targets/$t.json" -o "results/calibrate/$t" "${tables[@]}"
  code=$?
  expected=0
  [ "$t" = infeasible ] && expected=4
  if [ "$code" -ne "$expected" ]; then
    echo "$t: exit code $code, expected $expected" >&2
    exit 1
  fi
done
