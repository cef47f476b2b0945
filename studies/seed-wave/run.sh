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
# Writes: results/seed-wave/fig2-table.csv, longitudinal-table.csv (the DEM table's curves),
#         results/seed-wave/fig1-run/ (the ddem run folder: snapshot_*.vtp + snapshots.pvd for
#         ParaView, snapshot_*.csv, wave.json, summary.json), results/seed-wave/fig1.png,
#         results/seed-wave/fig2.csv, results/seed-wave/fig2.png,
#         results/seed-wave/longitudinal.csv, results/seed-wave/longitudinal.png,
#         results/seed-wave/{dem,ddem}-elastic.json, results/seed-wave/ddem-{shear,longitudinal}/.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/seed-wave
mkdir -p "$out" build/studies
./build/src/ddem run -q studies/seed-wave/shear-seed682.json -o "$out/fig1-run"
# Fig. 2 and its longitudinal counterpart: the studies fig2-{shear,longitudinal}.json over kt/kn
# (study folders in build/studies/; their table.csv is shipped).
for w in shear longitudinal; do
  ./build/src/ddem study -q --fresh "studies/seed-wave/fig2-$w.json" -o "build/studies/seed-fig2-$w"
done
cp build/studies/seed-fig2-shear/table.csv "$out/fig2.csv"
cp build/studies/seed-fig2-longitudinal/table.csv "$out/longitudinal.csv"
gnuplot -e "dir='$out/fig1-run'; png='$out/fig1.png'" studies/seed-wave/fig1.gp
# The paper's analytical curve: Eq. 1 (plane-strain reading) with Phi_E, Phi_nu of the shipped
# DEM table at the seed's porosity, i.e. the table's continuum speeds, times sqrt(kn / rho) of the
# seed scene (kn = 1e10 Pa, rho = 2000 (1 - 0.1013) kg/m^3).
table_curve() {  # column -> CSV kt_over_kn,c
  local col=$1
  echo "# ddem table query results/tables/phi-dem.json --porosity 0.1013 -c $col, times sqrt(1e10 / 1797.4)"
  echo "kt_over_kn,c"
  for k in 0 0.05 0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9 1; do
    v=$(./build/src/ddem table query results/tables/phi-dem.json --porosity 0.1013 --kt-over-kn "$k" -c "$col" | awk 'NR == 2 {print $2}')
    awk -v k="$k" -v v="$v" 'BEGIN {printf "%s,%.6f\n", k, v * sqrt(1e10 / (2000 * (1 - 0.1013)))}'
  done
}
table_curve c_s_over_sqrt_kn_rho > "$out/fig2-table.csv"
table_curve c_l_over_sqrt_kn_rho > "$out/longitudinal-table.csv"
gnuplot -e "csv='$out/fig2.csv'; png='$out/fig2.png'; table='$out/fig2-table.csv'" studies/seed-wave/fig2.gp
gnuplot -e "csv='$out/longitudinal.csv'; png='$out/longitudinal.png'; wave='longitudinal'; table='$out/longitudinal-table.csv'" \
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
