#!/usr/bin/env python3
"""Joins the extreme-case study tables into one CSV, one row per case, and classifies each:
  bounded             stable at the default safety 0.8 (and the reported dt_cr is safe); for
                      the finite-amplitude wave studies: the run reached its end
  blows_up_at_default accepted by ddem, but a run at 0.8 dt_cr is unstable (a defect to fix)
  dt_cr_above_limit   stable at 0.8, unstable at 0.999 dt_cr: dt_cr is above the true limit
  unstable_any_dt     unstable even at 0.25 dt_cr (the lagged scheme above its kn/Ep limit)
  rejected            ddem refuses the case as input (its reason is in the row)
Usage: classify.py STUDY_FOLDERS_PARENT OUT.csv; prints the count per class and the smallest
measured limit over dt_cr.
"""
import collections
import csv
import json
import pathlib
import sys


def main():
    root, out = pathlib.Path(sys.argv[1]), sys.argv[2]
    rows, provenance = [], {}
    for folder in sorted(p for p in root.iterdir() if (p / "table.json").exists()):
        t = json.loads((folder / "table.json").read_text())
        provenance[folder.name] = t["provenance"]
        names = [c["name"] for c in t["columns"]]
        for p in t["points"]:
            c = p["coords"]
            row = {"study": folder.name,
                   "kt_over_kn": c.get("kt_over_kn", t["study"]["material"].get("kt_over_kn", 0)),
                   "kn_over_ep": c.get("kn_over_ep", 0), "nu_p": c.get("nu_p", ""),
                   "strain_scheme": c.get("strain_scheme", "")}
            wave = t["study"]["experiment"] in ("shear_wave", "longitudinal_wave")
            if wave:
                # A finite-amplitude run at the default safety: bounded if it ran to its end, a
                # blow-up if the watchdog stopped it (numerical failure), else rejected.
                row["strain_scheme"] = c.get("strain_scheme", t["study"]["material"].get("strain_scheme", ""))
                if p["ok"]:
                    v = dict(zip(names, p["values"]))
                    row["particles"] = v["particles"]
                    cls, row["reason"] = "bounded", ""
                else:
                    numerical = p["reason"].startswith("numerical failure")
                    cls = "blows_up_at_default" if numerical else "rejected"
                    row["reason"] = p["reason"]
            elif p["ok"]:
                v = dict(zip(names, p["values"]))
                for k in ("dt_cr", "measured_over_reported", "stable_at_default",
                          "stable_just_below", "unstable_below", "particles"):
                    row[k] = v[k]
                if v["unstable_below"]:
                    cls = "unstable_any_dt"
                elif not v["stable_at_default"]:
                    cls = "blows_up_at_default"
                elif not v["stable_just_below"]:
                    cls = "dt_cr_above_limit"
                else:
                    cls = "bounded"
                row["reason"] = ""
            else:
                cls = "rejected"
                row["reason"] = p["reason"]
            row["class"] = cls
            rows.append(row)
    fields = ["study", "kt_over_kn", "kn_over_ep", "nu_p", "strain_scheme", "class", "dt_cr",
              "measured_over_reported", "stable_at_default", "stable_just_below", "unstable_below",
              "particles", "reason"]
    with open(out, "w", newline="") as f:
        f.write("# classify.py " + sys.argv[1] + "; provenance of each study: " +
                json.dumps(provenance) + "\n")
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    counts = collections.Counter(r["class"] for r in rows)
    print(f"{len(rows)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    measured = [r["measured_over_reported"] for r in rows if "measured_over_reported" in r and
                r["class"] in ("bounded", "dt_cr_above_limit", "blows_up_at_default")]
    if measured:
        print(f"smallest measured limit / reported dt_cr: {min(measured):.5f} (bisection to 0.1 %)")


if __name__ == "__main__":
    main()
