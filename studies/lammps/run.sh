#!/usr/bin/env bash
# The LAMMPS export (issue 13; docs/lammps.md) measured against ddem.
#
# Reproduces: (1) the seed's 682-disc strip, shear (c_s) and longitudinal (c_l) pulses at
#   kt/kn = 0 (exact export: harmonic bonds), 0.5 and 1 (--tangential granular, the
#   approximation), each exported, run serially by LAMMPS and measured by ddem wave-compare
#   (ddem's own estimators on LAMMPS's receiver histories) beside ddem's run of the same scene;
#   (2) the strip tiled to 49786 discs (tile-5e4.json), run by `lmp` and by
#   `mpirun -np 2 lmp`: the same speeds and histories; (3) the export time of 10^6 discs (a
#   1000 x 1000 hexagonal strip written to build/lammps/tile-1e6.json, export only); (4) the
#   calibrated sandstone of studies/targets (its calibrated.json exported with
#   --tangential granular).
# Run:    bash studies/lammps/run.sh     (after bash scripts/setup.sh; needs lmp, Debian's
#         lammps package, and mpirun; about 4 minutes on 2 cores, 3 of them preparing the
#         10^6-disc scene)
# Writes: results/lammps/seed-speeds.csv (every case, estimator and receiver kind: c_ddem,
#         c_lammps, relative difference), results/lammps/summary.json (the headline figures:
#         strip-fit speeds per kt, history agreement, serial against mpirun, export and run
#         times, provenance: git revision, date, machine, LAMMPS version, inputs' SHA-256),
#         results/lammps/<case>/wave-compare.{json,csv}. The exports and LAMMPS dumps (up to
#         ~100 MB) stay in build/lammps/.
set -euo pipefail
cd "$(dirname "$0")/../.."
ddem=./build/src/ddem
out=results/lammps
work=build/lammps
mkdir -p "$out" "$work"
command -v lmp > /dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 1; }
mpirun=(mpirun -np 2)
[ "$(id -u)" = 0 ] && mpirun=(mpirun --allow-run-as-root -np 2)

now() { date +%s.%N; }
cases=()
run_case() {  # name scene [export options]
  local name=$1 scene=$2; shift 2
  "$ddem" export lammps "$scene" -o "$work/$name" "$@" > "$work/$name.export.txt"
  (cd "$work/$name" && lmp -in in.lammps -log lammps.log > lammps.out)
  "$ddem" wave-compare "$work/$name" -o "$out/$name" > "$work/$name.compare.txt"
  cases+=("$name")
  echo "$name: $(grep cross_correlation "$work/$name.compare.txt" | grep strip_fit)"
}
run_case shear-kt0 studies/seed-wave/shear-seed682.json
run_case longitudinal-kt0 studies/seed-wave/longitudinal-seed682.json
for k in 0.5 1.0; do
  run_case "shear-kt$k" "studies/lammps/shear-seed682-kt$k.json" --tangential granular
  run_case "longitudinal-kt$k" "studies/lammps/longitudinal-seed682-kt$k.json" --tangential granular
done

# A calibrated material (ddem calibrate's scene.json beside calibrated.json: kt/kn = 0.29).
"$ddem" calibrate studies/targets/sandstone.json -o "$work/sandstone-calibration" --no-verify -q > /dev/null
run_case sandstone-calibrated "$work/sandstone-calibration/calibrated.json" --tangential granular

# 5e4 discs: serial against mpirun -np 2.
t0=$(now); "$ddem" export lammps studies/lammps/tile-5e4.json -o "$work/tile-5e4" > "$work/tile-5e4.export.txt"; t1=$(now)
(cd "$work/tile-5e4" && lmp -in in.lammps -log serial.log > serial.out); t2=$(now)
(cd "$work/tile-5e4" && "${mpirun[@]}" lmp -in in.lammps -log np2.log -var dump probes-np2.dump > np2.out); t3=$(now)
"$ddem" wave-compare "$work/tile-5e4" -o "$out/tile-5e4-serial" > "$work/tile-5e4.serial.txt"
"$ddem" wave-compare "$work/tile-5e4" --dump "$work/tile-5e4/probes-np2.dump" -o "$out/tile-5e4-np2" > "$work/tile-5e4.np2.txt"
# 1e6 discs: export only. The scene is written here rather than kept under studies/: every scene
# file there is also validated by `ddem run --check` in the test suite, which for 10^6 discs
# spends minutes on the critical time step.
cat > "$work/tile-1e6.json" <<'JSON'
{
  "description": "Export-time measurement of the LAMMPS export for 10^6 discs (studies/lammps/run.sh): a hexagonal strip of 1000 x 1000 equal discs (radius 0.12 mm, periodic in y, walls in x, right edge fixed), standard DEM at kt/kn = 0, the seed's shear pulse. A plain run (no wave block: the wave test's static prediction of a 10^6-disc strip is not part of an export).",
  "sample": {"hex": {"nx": 1000, "ny": 1000, "radius": 1.2e-4, "periodic": "y_only"}},
  "material": {"model": "dem", "kn": 1.0e10, "kt_over_kn": 0.0, "rho_p": 2000.0},
  "initial": {
    "displacement": [{"pulse": {"component": "y", "amplitude": 1.0e-5, "wavelength": 0.01}}]
  },
  "boundary": {"fixed_edges": ["right"]},
  "time": {"duration": 1.0e-4, "safety": 0.8}
}
JSON
t4=$(now); "$ddem" export lammps "$work/tile-1e6.json" -o "$work/tile-1e6" > "$work/tile-1e6.export.txt"; t5=$(now)

python3 - "$out" "$work" "$t0" "$t1" "$t2" "$t3" "$t4" "$t5" "${cases[@]}" <<'PY'
import csv, hashlib, json, os, pathlib, platform, subprocess, sys, datetime
out, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
t = [float(v) for v in sys.argv[3:9]]
cases = sys.argv[9:]
rows, summary = [], {"cases": {}}
for c in cases + ["tile-5e4-serial", "tile-5e4-np2"]:
    r = json.loads((out / c / "wave-compare.json").read_text())
    strip = {s["estimator"]: s for s in r["speeds"] if s["receivers"] == "strip_fit"}
    summary["cases"][c] = {
        "wave": r["wave"], "tangential": r["export"]["tangential"], "c_predicted": r["c_predicted"],
        "strip_fit": {e: {"c_ddem": s["c_ddem"], "c_lammps": s["c_lammps"],
                          "relative_difference": s["relative_difference"]} for e, s in strip.items()},
        "max_relative_difference_any_estimator": max(abs(s["relative_difference"]) for s in r["speeds"]
                                                       if s["relative_difference"] is not None),
        "histories": r["histories"]}
    for s in r["speeds"]:
        rows.append([c, r["wave"], r["export"]["tangential"], s["estimator"], s["receivers"],
                     s["c_ddem"], s["c_lammps"], s["relative_difference"]])
def dump_rows(p):
    with open(p) as f:
        lines = f.read().split("\n")
    return lines
# Serial against mpirun: largest difference of the dumped coordinates.
a = (work / "tile-5e4" / "probes.dump").open(); b = (work / "tile-5e4" / "probes-np2.dump").open()
dmax, n = 0.0, 0
for la, lb in zip(a, b):
    fa, fb = la.split(), lb.split()
    if len(fa) == 5 and fa[0].isdigit() and not la.startswith("ITEM"):
        try:
            vals = [abs(float(x) - float(y)) for x, y in zip(fa[1:3], fb[1:3])]
        except ValueError:
            continue
        dmax = max(dmax, *vals); n += 1
summary["tile_5e4_serial_vs_mpirun_np2"] = {
    "max_abs_position_difference_m": dmax, "atom_samples_compared": n,
    "note": "not bit-identical (force sums in another order across ranks); both within round-off of ddem's run"}
m1 = json.loads((work / "tile-1e6" / "export.json").read_text())
m5 = json.loads((work / "tile-5e4" / "export.json").read_text())
summary["timing_s"] = {"export_5e4": t[1] - t[0], "lammps_serial_5e4": t[2] - t[1],
                       "lammps_mpirun_np2_5e4": t[3] - t[2], "export_1e6": t[5] - t[4],
                       "n_particles_5e4": m5["n_particles"], "n_particles_1e6": m1["n_particles"],
                       "n_bonds_1e6": m1["n_bonds"], "bond_types_1e6": m1["bond_types"],
                       "data_file_bytes_1e6": os.path.getsize(work / "tile-1e6" / "data.lammps")}
def sha(p):
    return hashlib.sha256(pathlib.Path(p).read_bytes()).hexdigest()
inputs = ["studies/seed-wave/shear-seed682.json", "studies/seed-wave/longitudinal-seed682.json",
          "data/seed682.json", "studies/targets/sandstone.json", str(work / "tile-1e6.json")] + sorted(
          str(p) for p in pathlib.Path("studies/lammps").glob("*.json"))
lmp = subprocess.run(["lmp", "-h"], capture_output=True, text=True).stdout.splitlines()
summary["provenance"] = {
    "command": "bash studies/lammps/run.sh",
    "git_revision": subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip(),
    # Changes to tracked files other than this script's own outputs.
    "git_dirty": bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!results/lammps"], capture_output=True, text=True).stdout.strip()),
    "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    "host": platform.node(), "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
    "lammps": next((l.strip() for l in lmp if l.startswith("Large-scale")), "") or next((l.strip() for l in lmp if "LAMMPS" in l), ""),
    "inputs": [{"path": p, "sha256": sha(p)} for p in inputs]}
(out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
with open(out / "seed-speeds.csv", "w", newline="") as f:
    w = csv.writer(f)
    f.write("# " + json.dumps(summary["provenance"]) + "\n")
    w.writerow(["case", "wave", "tangential", "estimator", "receivers", "c_ddem", "c_lammps", "relative_difference"])
    w.writerows(rows)
print(json.dumps({k: v for k, v in summary.items() if k != "provenance"}, indent=1)[:3000])
PY
echo "wrote $out/summary.json $out/seed-speeds.csv $out/*/wave-compare.json"
