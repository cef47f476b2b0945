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
  * at kt/kn = 0.5 with --tangential granular (an approximation) the strip-fit c_s within 0.5 %;
  * kt > 0 without that option and DDEM scenes are refused: exit 2, one line per problem on
    stderr, no output folder; so is a dump whose samples lie at other times than the run's.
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
            x_max = 0.0  # largest coordinate: the box's bounds
            for line in (out / "data.lammps").read_text().splitlines():
                if line.endswith(("xlo xhi", "ylo yhi")):
                    x_max = max([x_max] + [abs(float(v)) for v in line.split()[:2]])
            bound = 4 * manifest["steps"] * math.ulp(x_max)
            h = result["histories"]
            print(f"{name}: {n_checked} speeds agree; max |du| = {h['max_abs_difference']:.3e} m "
                  f"(bound {bound:.3e} m, max |u| {h['max_abs_displacement']:.3e} m)")
            if not h["max_abs_difference"] <= bound or h["samples"] != manifest["steps"] + 1:
                failures.append(f"{name}: histories differ by {h['max_abs_difference']} m > {bound} m")
            # The same dump with every timestep one later (as many samples, other times): not this
            # export's run. Exit 2, one line naming the dump, nothing written.
            lines = (out / "probes.dump").read_text().splitlines()
            shifted = tmp / "shifted.dump"
            shifted.write_text("\n".join(str(int(l) + 1) if k > 0 and lines[k - 1] == "ITEM: TIMESTEP" else l
                                         for k, l in enumerate(lines)) + "\n")
            r = subprocess.run([ddem, "wave-compare", str(out), "--dump", str(shifted), "-o", str(tmp / "shifted")],
                               capture_output=True, text=True)
            err = r.stderr.strip().splitlines()
            if r.returncode != 2 or len(err) != 1 or not err[0].startswith(f"{shifted}: sample 0 at t = ") \
                    or "not this export's run" not in err[0] or os.path.exists(tmp / "shifted"):
                failures.append(f"{name}: shifted dump: expected exit 2, one line, nothing written; got "
                                f"{r.returncode}: {r.stderr}")
        # kt/kn = 0.5 through --tangential granular (the approximation, docs/lammps.md): the
        # strip-fit c_s by cross-correlation and first arrival within 0.5 % of ddem's (measured:
        # 0.08 % and 0.02 %; the waveform itself differs, so no history check).
        scene = source / "studies" / "lammps" / "shear-seed682-kt0.5.json"
        out = tmp / "granular"
        subprocess.run([ddem, "export", "lammps", str(scene), "-o", str(out), "--tangential", "granular"],
                       check=True, stdout=subprocess.DEVNULL)
        r = subprocess.run([lmp, "-in", "in.lammps", "-log", "none"], cwd=out, capture_output=True, text=True)
        if r.returncode != 0 or "ERROR" in r.stdout:
            failures.append(f"granular: lmp failed ({r.returncode}): {r.stdout[-400:]}")
        else:
            subprocess.run([ddem, "wave-compare", str(out)], check=True, stdout=subprocess.DEVNULL)
            result = json.loads((out / "wave-compare.json").read_text())
            strip = {s["estimator"]: s for s in result["speeds"] if s["receivers"] == "strip_fit"}
            for est in ("cross_correlation", "first_arrival"):
                s = strip.get(est)
                if not s or s["relative_difference"] is None or abs(s["relative_difference"]) > 0.005:
                    failures.append(f"granular kt/kn = 0.5: strip fit {est}: {s}")
                else:
                    print(f"granular kt/kn = 0.5: strip fit {est}: ddem {s['c_ddem']:.2f}, lammps "
                          f"{s['c_lammps']:.2f} m/s ({100 * s['relative_difference']:+.3f} %)")
        # Refused: kt > 0 without --tangential granular, and DDEM (one line, exit 2, nothing written).
        for name, options, expect in (
                ("shear-velocity-pulse.json", [], "/material/kt_over_kn = 0.5"),
                ("ddem-shear.json", ["--tangential", "granular"], '/material/model = "ddem"')):
            out = tmp / ("refused-" + name)
            r = subprocess.run([ddem, "export", "lammps", str(source / "studies" / "seed-wave" / name),
                                "-o", str(out)] + options, capture_output=True, text=True)
            lines = r.stderr.strip().splitlines()
            if r.returncode != 2 or not lines or os.path.exists(out) or any(
                    "partial" in p.name for p in tmp.iterdir()):
                failures.append(f"{name}: expected exit 2 and nothing written, got {r.returncode}: {r.stderr}")
            elif not any(expect in l for l in lines):
                failures.append(f"{name}: no line with {expect!r}: {r.stderr}")
            else:
                print(f"{name}: refused ({len(lines)} line(s)): " + next(l for l in lines if expect in l))
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
