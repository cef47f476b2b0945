#!/usr/bin/env bash
# How the realisation scatter of Phi_E scales with the cell size near the rigidity loss (README,
# tables section: the figures quoted there).
#
# Reproduces: Phi_E's mean and packing-to-packing sd at porosity 0.17 and 0.2, kt/kn 0 and 0.5,
#   for periodic cells of 2000, 8000 and 32000 discs (6 packings each).
# Run:    bash studies/tables/scatter-scaling.sh   (after bash scripts/setup.sh; about 5.5 min on
#         2 cores; interrupted, it resumes).
# Writes: results/tables/scatter-scaling.{json,csv} (the study's table; refused cells are
#         recorded with their reasons).
set -euo pipefail
cd "$(dirname "$0")/../.."
mkdir -p build/studies results/tables
# Exit code 5: some cells are floppy or nearly singular and refused; the table records them.
./build/src/ddem study -q studies/tables/scatter-scaling.json -o build/studies/scatter-scaling || [ $? -eq 5 ]
cp build/studies/scatter-scaling/table.json results/tables/scatter-scaling.json
cp build/studies/scatter-scaling/table.csv results/tables/scatter-scaling.csv
