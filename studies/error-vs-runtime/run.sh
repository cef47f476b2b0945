#!/usr/bin/env bash
# Elastic constants and wave speeds: error against run time (static vs quasi-static path; wave
# speed vs refinement and time step).
#
# Reproduces: for random periodic packings of 250 to 16000 discs (4 packings each, kt/kn 0 and
#   0.5) the run time and the deviation of E, nu (both readings) of the static path and of the
#   quasi-static path from the converged value (static.json, quasi-static.json); and for the
#   seed-like strip at refinement 1, 2, 4 and dt = 0.2 to 0.95 dt_cr the shear-wave speed error
#   of every estimator against the strip's own continuum prediction (waves.json).
# Run:    bash studies/error-vs-runtime/run.sh   (after bash scripts/setup.sh; ~6 min on 2 cores)
# Writes: results/error-vs-runtime/{static,quasi-static,waves}/ (study folders: table.csv,
#         points.csv, table.json with provenance), error-vs-runtime.png, waves.png.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/error-vs-runtime
for s in static quasi-static waves; do ./build/src/ddem study --fresh "studies/error-vs-runtime/$s.json" -o "$out/$s"; done
gnuplot -e "static='$out/static/points.csv'; qs='$out/quasi-static/points.csv'; png='$out/error-vs-runtime.png'" \
  studies/error-vs-runtime/plot.gp
gnuplot -e "csv='$out/waves/points.csv'; png='$out/waves.png'" studies/error-vs-runtime/waves.gp
