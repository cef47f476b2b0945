#!/usr/bin/env bash
# Elastic constants: error against run time, static and quasi-static paths (issue 4, "Error
# against run time").
#
# Reproduces: for random periodic packings (seed radii U[1.003e-4, 1.449e-4] m, porosity 0.10132,
#   square cells periodic in x and y) of about 250, 1000, 4000 and 16000 discs, 4 seeds each, plus
#   one 10^4-disc sample (the timing target), and kt/kn = 0.5 and 0: the run time of the static
#   path (periodic homogenisation, sparse LDL^T) and of the quasi-static path (damped uniaxial
#   compression of the periodic cell along x and along y), and the deviation of E, nu (both plane
#   readings) from the converged value, the static path's mean over the seeds at 16000 discs.
#   Every option of both paths is in the CSV's provenance (first line).
# Run:    bash studies/error-vs-runtime/run.sh   (after bash scripts/setup.sh; ~5 min on 2 cores)
#         DDEM=path/to/ddem bash studies/error-vs-runtime/run.sh   to use another build.
# Writes: results/error-vs-runtime/error-vs-runtime.csv (one row per sample, kt/kn and path;
#         provenance in its first line) and results/error-vs-runtime/error-vs-runtime.png
#         (by plot.gp beside this script).
set -euo pipefail
cd "$(dirname "$0")/../.."
DDEM="${DDEM:-./build/src/ddem}"
"$DDEM" error-vs-runtime -o results/error-vs-runtime
gnuplot -e "csv='results/error-vs-runtime/error-vs-runtime.csv'; png='results/error-vs-runtime/error-vs-runtime.png'" \
  studies/error-vs-runtime/plot.gp
echo "wrote results/error-vs-runtime/error-vs-runtime.png"
