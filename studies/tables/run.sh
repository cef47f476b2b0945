#!/usr/bin/env bash
# The shipped micro-macro tables (issue: study runner): the embedded defaults of ddem-calibrate.
#
# Reproduces: Phi_E = E/kn and Phi_nu = nu of the standard DEM against kt/kn for 14 porosities
#   (phi-dem), of the DDEM against kt/kn, kn/Ep, nu_p for 9 porosities (phi-ddem), with the
#   realisation scatter and the leave-one-out interpolation error of each table.
# Run:    bash studies/tables/run.sh   (after bash scripts/setup.sh; 17:07 in all on 2 cores, --fresh:
#         phi-dem 3:45 (1596 points), phi-ddem 11:37 (26730 points), waves 0:06, DDEM waves 1:02,
#         held-out checks 0:32).
#         Interrupted, it resumes where it stopped (the study folders in build/studies/ keep their
#         journals); --fresh as first argument starts over, --extend keeps the points of a changed study that its new version still has.
# Writes: results/tables/phi-dem.{json,csv}, phi-ddem.{json,csv} (tables with provenance and
#         leave-one-out statistics), results/tables/{phi-dem,phi-ddem}-interpolation-check.csv
#         (held-out points between the nodes against the interpolated tables),
#         results/tables/waves-{shear,longitudinal}.{json,csv} and waves-ddem-{shear,longitudinal}.{json,csv}
#         (measured wave speeds, DEM and DDEM), results/tables/phi-dem.png, phi-ddem.png (by the .gp files
#         beside this script).
set -euo pipefail
cd "$(dirname "$0")/../.."
fresh=${1:-}
mkdir -p build/studies results/tables
for t in phi-dem phi-ddem; do
  # Exit code 5: the study finished with failed points (e.g. floppy networks at kt = 0 and high
  # porosity); the table records them, so it is shipped all the same.
  ./build/src/ddem study $fresh "studies/tables/$t.json" -o "build/studies/$t" || [ $? -eq 5 ]
  cp "build/studies/$t/table.json" "results/tables/$t.json"
  cp "build/studies/$t/table.csv" "results/tables/$t.csv"
done
# The waves tables: measured speeds at 20, 40, 80 diameters per wavelength (DEM, and DDEM at the
# seed porosity).
for t in waves-shear waves-longitudinal waves-ddem-shear waves-ddem-longitudinal; do
  ./build/src/ddem study $fresh -q "studies/tables/$t.json" -o "build/studies/$t" || [ $? -eq 5 ]
  cp "build/studies/$t/table.json" "results/tables/$t.json"
  cp "build/studies/$t/table.csv" "results/tables/$t.csv"
done
# Held-out interpolation check: points between the nodes, on the same packing seeds.
for t in phi-dem phi-ddem; do
  ./build/src/ddem study $fresh -q "studies/tables/$t-check.json" -o "build/studies/$t-check" || [ $? -eq 5 ]
  python3 studies/tables/check-interpolation.py ./build/src/ddem "results/tables/$t.json" \
    "build/studies/$t-check/table.json" "results/tables/$t-interpolation-check.csv"
done
gnuplot -e "csv='results/tables/phi-dem.csv'; png='results/tables/phi-dem.png'" studies/tables/phi-dem.gp
gnuplot -e "csv='results/tables/phi-ddem.csv'; png='results/tables/phi-ddem.png'" studies/tables/phi-ddem.gp
