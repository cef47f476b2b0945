#!/usr/bin/env bash
# `mpirun -np 2 ddem study` gives the same table as a local run (values, not timings).
# Usage: check_mpi.sh DDEM MPIRUN  (a CTest registered when DDEM_WITH_MPI is on)
set -euo pipefail
ddem=$1
mpirun=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/study.json" <<'JSON'
{
  "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4, "n_particles": 300}},
  "axes": {"kt_over_kn": [0, 0.3, 0.6, 1], "porosity": [0.08, 0.12]},
  "realisations": 3
}
JSON
"$ddem" study -q "$work/study.json" -o "$work/local"
# As root in a container, OpenMPI needs to be told that this is intended; allow 2 ranks on a
# machine that may report fewer slots.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# Sanitizer builds: OpenMPI's own allocations are not ddem's leaks.
export ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=0
"$mpirun" -np 2 "$ddem" study -q "$work/study.json" -o "$work/mpi" > "$work/mpi.out"
grep -q "on 2 MPI ranks" "$work/mpi.out" || { cat "$work/mpi.out"; echo "not run on 2 ranks" >&2; exit 1; }
python3 - "$work/local/table.json" "$work/mpi/table.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
keys = ["family", "axes", "columns", "rows", "points", "leave_one_out"]
bad = [k for k in keys if a[k] != b[k]]
if bad:
    sys.exit("MPI and local tables differ in: " + ", ".join(bad))
print("MPI (2 ranks) and local tables are identical:", len(a["points"]), "points")
PY
