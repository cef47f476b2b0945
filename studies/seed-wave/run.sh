#!/usr/bin/env bash
# The seed paper's wave experiment (Rojek, Madan, Nosewicz; docs/seed-paper.md).
#
# Reproduces: Fig. 1, the shear pulse's y-displacement at t = 0, 6.04e-6, 1.175e-5, 1.47e-5 s
#   (kt/kn = 0, 682-disc strip), as ParaView snapshots and as an image; Fig. 2, the shear-wave
#   velocity against kt/kn = 0, 0.1, ..., 1 by the seed's peak-to-peak method (four receiver
#   pairs) beside the continuum prediction of the same sample (its strip moduli and bulk
#   density, the plane-strain reading of the seed's Eq. 1) and beside the other estimators;
#   the longitudinal counterpart the paper announces (c_l against kt/kn, same presentation);
#   and DDEM with soft, nearly incompressible particles whose strip Poisson ratio exceeds the
#   DEM limit, c_s and c_l against the continuum values.
# Run:    bash studies/seed-wave/run.sh       (after bash scripts/setup.sh; ~10 s)
# Writes: results/seed-wave/fig1-run/ (the ddem run folder: snapshot_*.vtp + snapshots.pvd for
#         ParaView, snapshot_*.csv, wave.json, summary.json), results/seed-wave/fig1.png,
#         results/seed-wave/fig2.csv, results/seed-wave/fig2.png,
#         results/seed-wave/longitudinal.csv, results/seed-wave/longitudinal.png,
#         results/seed-wave/{dem,ddem}-elastic.json, results/seed-wave/ddem-{shear,longitudinal}/.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/seed-wave
mkdir -p "$out"
./build/src/ddem run -q studies/seed-wave/shear-seed682.json -o "$out/fig1-run"
./build/src/ddem wave-sweep studies/seed-wave/shear-seed682.json \
  --kt-over-kn 0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0 -o "$out/fig2.csv"
gnuplot -e "dir='$out/fig1-run'; png='$out/fig1.png'" studies/seed-wave/fig1.gp
gnuplot -e "csv='$out/fig2.csv'; png='$out/fig2.png'" studies/seed-wave/fig2.gp
./build/src/ddem wave-sweep studies/seed-wave/longitudinal-seed682.json \
  --kt-over-kn 0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0 -o "$out/longitudinal.csv"
gnuplot -e "csv='$out/longitudinal.csv'; png='$out/longitudinal.png'; wave='longitudinal'" \
  studies/seed-wave/fig2.gp
# DDEM beyond the DEM Poisson limit: the sample's elastic constants (DEM at kt/kn = 0 for the
# limit, DDEM) and both waves against their continuum predictions.
./build/src/ddem elastic studies/seed-wave/shear-seed682.json -o "$out/dem-elastic.json"
./build/src/ddem elastic studies/seed-wave/ddem-shear.json -o "$out/ddem-elastic.json"
./build/src/ddem run -q studies/seed-wave/ddem-shear.json -o "$out/ddem-shear"
./build/src/ddem run -q studies/seed-wave/ddem-longitudinal.json -o "$out/ddem-longitudinal"
# The receivers' raw histories (every step, every band member: several MB) stay out of results/;
# wave.json carries the measurements, and the command above regenerates them.
rm -f "$out"/ddem-shear/probes.csv "$out"/ddem-longitudinal/probes.csv "$out"/fig1-run/probes.csv
echo "wrote $out/fig1.png $out/fig2.png $out/longitudinal.png $out/ddem-*"
