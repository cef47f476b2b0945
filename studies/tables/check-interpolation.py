#!/usr/bin/env python3
"""Held-out check of a shipped table's interpolation: every aggregated row of a check study
(points between the table's nodes) against the table interpolated there by `ddem table query`.

Usage: check-interpolation.py DDEM TABLE.json CHECK_TABLE.json OUT.csv
Writes OUT.csv (one line per row and column: the computed mean and its standard error, the
interpolated value, its leave-one-out error estimate, the table's realisation scatter there, and
the difference) with the provenance of both tables in its header, and prints per column the RMS
and largest difference beside the RMS realisation standard deviation and standard error.
"""
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile

COLUMNS = ["phi_E_plane_strain", "phi_nu_plane_strain", "c_s_over_sqrt_kn_rho",
           "c_l_over_sqrt_kn_rho"]


def query(ddem, table, points):
    """The interpolated COLUMNS at every point (a list of {axis: value}), by one ddem call."""
    axes = sorted(points[0])
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write(",".join(axes) + "\n")
        for p in points:
            f.write(",".join(repr(p[a]) for a in axes) + "\n")
    try:
        args = [ddem, "table", "query", table, "--points", f.name]
        for c in COLUMNS:
            args += ["-c", c]
        out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    finally:
        os.unlink(f.name)
    lines = list(csv.DictReader(io.StringIO(out)))
    values = [{} for _ in points]
    for k, line in enumerate(lines):  # one line per point and column, in that order
        values[k // len(COLUMNS)][line["column"]] = tuple(
            float(line[x]) for x in ("value", "interp_err", "sd", "se"))
    return values


def main():
    ddem, table, check, out = sys.argv[1:5]
    t = json.load(open(table))
    c = json.load(open(check))
    index = {col["name"]: k for k, col in enumerate(c["columns"])}
    rows = []
    held_out = [row for row in c["rows"] if row["n"] > 0]
    answers = query(ddem, table, [row["coords"] for row in held_out])
    for row, got in zip(held_out, answers):
        for col in COLUMNS:
            k = index[col]
            mean, se = row["mean"][k], row["se"][k]
            value, err, sd, tse = got[col]
            rows.append({**{a: row["coords"][a] for a in sorted(row["coords"])},
                         "column": col, "computed": mean, "computed_se": se,
                         "interpolated": value, "loo_error_estimate": err, "table_sd": sd,
                         "difference": value - mean})
    with open(out, "w", newline="") as f:
        f.write("# check-interpolation.py " + " ".join(sys.argv[2:4]) + "; table provenance " +
                json.dumps(t["provenance"]) + "; check provenance " +
                json.dumps(c["provenance"]) + "\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print(f"{check} against {table} ({len(c['rows'])} held-out points):")
    porosities = sorted({x.get("porosity", 0) for x in rows})  # a summary per porosity
    for por, col in [(p, c) for p in porosities for c in COLUMNS]:
        r = [x for x in rows if x["column"] == col and x.get("porosity", 0) == por]
        col_label = f"{col} @ {por}" if len(porosities) > 1 else col
        rms = math.sqrt(sum(x["difference"] ** 2 for x in r) / len(r))
        worst = max(abs(x["difference"]) for x in r)
        sd = math.sqrt(sum(x["table_sd"] ** 2 for x in r) / len(r))
        se = math.sqrt(sum(x["computed_se"] ** 2 for x in r) / len(r))
        loo = math.sqrt(sum(x["loo_error_estimate"] ** 2 for x in r) / len(r))
        print(f"  {col_label:30s} rms difference {rms:.2e}, largest {worst:.2e}; rms realisation sd "
              f"{sd:.2e}, se {se:.2e}; rms LOO estimate {loo:.2e}")


if __name__ == "__main__":
    main()
