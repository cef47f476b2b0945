#!/usr/bin/env bash
# ddem against LAMMPS on the same scene (issue: speed campaign): the explicit kernel's speed.
#
# Reproduces: the seed's 682-disc strip and its 49786-disc tiling (scene-*.json beside this
#   script), standard DEM, kt/kn = 0 (LAMMPS: harmonic bonds, the exact export) and kt/kn = 0.5
#   (LAMMPS: `ddem export lammps --tangential granular`, granular contacts with tangential
#   history springs standing for ddem's tangential bond springs; docs/lammps.md), the same
#   sample, bonds, initial pulse and time step, undamped, no output during the run. Each case is
#   exported once, then LAMMPS and ddem run alternately, REPS times each; every run's own loop
#   time (LAMMPS: "Loop time" of its log; ddem: summary.json wall_seconds, the stepping loop)
#   and its whole-process time are kept; the figures are the medians.
# Run:    bash studies/bench/run.sh [REPS]   (after bash scripts/setup.sh; needs lmp, Debian's
#         lammps package; REPS = 3 by default, about 4 minutes). Without lmp it says so and
#         exits 0 having written nothing (LAMMPS is an optional dependency).
# Writes: results/bench/lammps.json (per case: particles, steps, loop and process seconds of
#         each run, particle-steps/s, the ratio LAMMPS / ddem; provenance: git revision, date,
#         machine, load average, LAMMPS version, inputs' SHA-256). Exports and runs stay in
#         build/bench/.
set -euo pipefail
cd "$(dirname "$0")/../.."
reps=${1:-3}
ddem=./build/src/ddem
work=build/bench
out=results/bench
if ! command -v lmp > /dev/null; then
  echo "studies/bench/run.sh: lmp not found (apt-get install lammps): the LAMMPS benchmark is skipped" >&2
  exit 0
fi
mkdir -p "$work" "$out"
now() { date +%s.%N; }
records=$work/runs.txt  # one line per run: case rep lammps_start lammps_end ddem_end lammps_loop ddem_loop
: > "$records"
for scene in studies/bench/scene-*.json; do
  name=$(basename "$scene" .json)
  opts=()
  case "$name" in *kt0.5) opts=(--tangential granular) ;; esac
  "$ddem" export lammps "$scene" -o "$work/$name-lammps" "${opts[@]}" > "$work/$name.export.txt"
  for rep in $(seq 1 "$reps"); do
    t0=$(now); (cd "$work/$name-lammps" && lmp -in in.lammps -log "run$rep.log" > "run$rep.out"); t1=$(now)
    "$ddem" run -q "$scene" -o "$work/$name-ddem" > /dev/null; t2=$(now)
    loop=$(awk '/^Loop time of/ {print $4}' "$work/$name-lammps/run$rep.log")
    wall=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$work/$name-ddem/summary.json")
    echo "$name $rep $t0 $t1 $t2 $loop $wall" >> "$records"
    echo "$name rep $rep: LAMMPS loop $loop s, ddem loop $wall s"
  done
done
python3 - "$out/lammps.json" "$work" "$records" <<'PY'
import datetime, hashlib, json, os, pathlib, platform, statistics, subprocess, sys
dest, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
runs = {}
for line in pathlib.Path(sys.argv[3]).read_text().split("\n"):
    if not line.strip():
        continue
    name, rep, t0, t1, t2, lmp_loop, ddem_loop = line.split()
    runs.setdefault(name, []).append({"rep": int(rep), "lammps_loop_s": float(lmp_loop),
                                      "lammps_process_s": float(t1) - float(t0),
                                      "ddem_loop_s": float(ddem_loop), "ddem_process_s": float(t2) - float(t1)})
cases = {}
for name, rs in sorted(runs.items()):
    scene = json.loads(pathlib.Path(f"studies/bench/{name}.json").read_text())
    summary = json.loads((work / f"{name}-ddem" / "summary.json").read_text())
    export = json.loads((work / f"{name}-lammps" / "export.json").read_text())
    n, steps = export["n_particles"], export["steps"]
    med = {k: statistics.median(r[k] for r in rs) for k in ("lammps_loop_s", "lammps_process_s", "ddem_loop_s", "ddem_process_s")}
    cases[name] = {"n_particles": n, "n_bonds": export["n_bonds"], "steps": steps,
                   "kt_over_kn": scene["material"]["kt_over_kn"], "lammps_tangential": export["tangential"],
                   "median": med,
                   "particle_steps_per_s": {"ddem": n * steps / med["ddem_loop_s"], "lammps": n * steps / med["lammps_loop_s"]},
                   "lammps_over_ddem_loop": med["lammps_loop_s"] / med["ddem_loop_s"],
                   "lammps_over_ddem_process": med["lammps_process_s"] / med["ddem_process_s"],
                   "runs": rs, "ddem_kernel": summary.get("kernel", "")}
def sha(p):
    return hashlib.sha256(pathlib.Path(p).read_bytes()).hexdigest()
inputs = sorted(str(p) for p in pathlib.Path("studies/bench").glob("*.json")) + ["data/seed682.json"]
lmp = subprocess.run(["lmp", "-h"], capture_output=True, text=True).stdout.splitlines()
doc = {"description": "ddem against LAMMPS on the same scenes, one core each, run alternately (studies/bench/run.sh); "
                      "loop: the stepping loop's own time; process: the whole command (reading, preparing, writing).",
       "cases": cases,
       "provenance": {
           "command": "bash studies/bench/run.sh",
           "git_revision": subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip(),
           "git_dirty": bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!results/bench"],
                                            capture_output=True, text=True).stdout.strip()),
           "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "host": platform.node(), "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
           "load_average": os.getloadavg(),
           "lammps": next((l.strip() for l in lmp if l.startswith("Large-scale")), "") or next((l.strip() for l in lmp if "LAMMPS" in l), ""),
           "inputs": [{"path": p, "sha256": sha(p)} for p in inputs]}}
dest.write_text(json.dumps(doc, indent=2) + "\n")
for name, c in cases.items():
    print(f"{name}: {c['n_particles']} discs x {c['steps']} steps: ddem {c['particle_steps_per_s']['ddem']:.3g}, "
          f"LAMMPS {c['particle_steps_per_s']['lammps']:.3g} particle-steps/s; LAMMPS / ddem loop time {c['lammps_over_ddem_loop']:.2f}")
PY
echo "wrote $out/lammps.json"
