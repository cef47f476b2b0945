#!/usr/bin/env python3
"""ddem export lammps + LAMMPS (serial) + ddem wave-compare on the seed's 682-disc strip.

Checks, at kt = 0 (the export carries normal springs only; docs/lammps.md):
  * the shear (c_s) and longitudinal (c_l) scenes export, LAMMPS runs them (its own mass check
    passes), and every estimator's speed measured on LAMMPS's histories is within 0.5 % of the
    same estimator on ddem's run of the same scene (the issue's requirement; in fact they agree to
    round-off, see below);
  * the displacement histories agree: max |u_lammps - u_ddem| over every receiver and sample
    <= 4 N ulp(x_max). Why: both codes integrate the same trajectory (velocity Verlet and ddem's
    leapfrog started with v(-dt/2) = v0 - dt/2 f0/m give identical positions in exact arithmetic)
    and differ only in the order of floating-point operations. Positions are stored absolutely, so
    every step rounds each coordinate by at most ulp(x_max)/2, force sums in another order add
    about one ulp of the bond length to the step's increment, and in an undamped stable linear
    system such differences propagate without growth and at worst add up linearly over the N
    steps: 4 N ulp(x_max) (~3.5e-15 m here, 3.6e-10 of the pulse amplitude). The dump carries 17
    significant digits, so output adds nothing. A wrong mass, stiffness (a factor 2 in K), rest
    length, time step or start-up kick shows at the 1e-3 level and fails;
  * kt > 0 and DDEM scenes are refused: exit 2, one line on stderr, no output folder.
Skipped (exit 77) when lmp is not installed. Usage: check_lammps_export.py DDEM SOURCE_DIR
"""
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile


def main():
    ddem, source = os.path.abspath(sys.argv[1]), pathlib.Path(sys.argv[2]).resolve()
    lmp = shutil.which("lmp")
    if not lmp:
        print("SKIP: lmp (Debian package lammps) is not installed")
        return 77
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for name in ("shear-seed682.json", "longitudinal-seed682.json"):
            scene = source / "studies" / "seed-wave" / name
            out = tmp / name.replace(".json", "")
            subprocess.run([ddem, "export", "lammps", str(scene), "-o", str(out)], check=True,
                           stdout=subprocess.DEVNULL)
            r = subprocess.run([lmp, "-in", "in.lammps", "-log", "none"], cwd=out,
                               capture_output=True, text=True)
            if r.returncode != 0 or "ERROR" in r.stdout:
                failures.append(f"{name}: lmp failed ({r.returncode}): {r.stdout[-400:]}")
                continue
            subprocess.run([ddem, "wave-compare", str(out)], check=True, stdout=subprocess.DEVNULL)
            result = json.loads((out / "wave-compare.json").read_text())
            manifest = json.loads((out / "export.json").read_text())
            n_checked = 0
            for row in result["speeds"]:
                cd, cl = row["c_ddem"], row["c_lammps"]
                if cd is None and cl is None:
                    continue
                n_checked += 1
                if cd is None or cl is None or abs(cl / cd - 1) > 0.005:
                    failures.append(f"{name}: {row['estimator']} {row['receivers']}: ddem {cd}, lammps {cl}")
            if n_checked < 9:
                failures.append(f"{name}: only {n_checked} of 9 estimates valid")
            x_max = 0.0
            for line in (out / "data.lammps").read_text().splitlines():
                if line.endswith("xlo xhi"):
                    x_max = max(abs(float(v)) for v in line.split()[:2])
            bound = 4 * manifest["steps"] * math.ulp(x_max)
            h = result["histories"]
            print(f"{name}: {n_checked} speeds agree; max |du| = {h['max_abs_difference']:.3e} m "
                  f"(bound {bound:.3e} m, max |u| {h['max_abs_displacement']:.3e} m)")
            if not h["max_abs_difference"] <= bound or h["samples"] != manifest["steps"] + 1:
                failures.append(f"{name}: histories differ by {h['max_abs_difference']} m > {bound} m")
        # Refused: kt > 0 and DDEM (one line, exit 2, nothing written).
        for name in ("shear-velocity-pulse.json", "ddem-shear.json"):
            out = tmp / ("refused-" + name)
            r = subprocess.run([ddem, "export", "lammps", str(source / "studies" / "seed-wave" / name),
                                "-o", str(out)], capture_output=True, text=True)
            lines = r.stderr.strip().splitlines()
            if r.returncode != 2 or not lines or os.path.exists(out) or any(
                    "partial" in p.name for p in tmp.iterdir()):
                failures.append(f"{name}: expected exit 2 and nothing written, got {r.returncode}: {r.stderr}")
            elif not any("kt_over_kn" in l or "ddem" in l for l in lines):
                failures.append(f"{name}: unexpected message {r.stderr}")
            else:
                print(f"{name}: refused: {lines[0]}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
