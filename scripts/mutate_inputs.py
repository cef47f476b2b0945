#!/usr/bin/env python3
"""Semantic mutation fuzzing of ddem's commands: valid input files, one to three of their values
changed (extreme numbers, wrong types, emptied or grown arrays, removed keys), each run by the
command with a timeout. Where scripts/fuzz.sh mutates bytes to test the readers, this keeps the
files valid JSON so that the mutations reach validation, the experiments and the solver.

A run is flagged when it
  - dies by a signal, reports an internal error (exit 1) or an exit code README does not list;
  - refuses its input (exit 2) without a line naming the input file;
  - refuses (exit 2 or 3) but leaves its output folder (a calibration's tables/ cache, which a
    rerun reuses, excepted);
  - succeeds but writes NaN or Infinity into a JSON output;
  - outlives the timeout (a large sample may be legitimate: read the case).
Flagged inputs are kept in OUT (default: a folder mutate-findings in the working folder).

Usage: python3 scripts/mutate_inputs.py BIN_DIR SEED COUNT [--kind KIND] [--timeout S]
                                        [--out OUT] FILE...
  BIN_DIR: the folder of the ddem and ddem-calibrate executables (e.g. build/src)
  KIND: run (default), study, calibrate, export, elastic or sample: how each FILE is run
e.g. python3 scripts/mutate_inputs.py build/src 1 300 studies/seed-wave/*.json
"""
import argparse
import copy
import json
import pathlib
import random
import shutil
import subprocess
import sys
import tempfile

NUMBERS = [0, -1, 1, -0.0, 1e-300, 1e300, -1e300, 5e-324, 2**31, 2**63, -2**63, 0.5, 1e-12, 1e12,
           1.7976931348623157e308]
COMMANDS = {
    "run": ["{bin}/ddem", "run", "in.json", "-o", "out"],
    "study": ["{bin}/ddem", "study", "in.json", "-o", "out"],
    "calibrate": ["{bin}/ddem-calibrate", "in.json", "-o", "out"],
    "export": ["{bin}/ddem", "export", "lammps", "in.json", "-o", "out"],
    "elastic": ["{bin}/ddem", "elastic", "in.json", "-o", "out"],
    "sample": ["{bin}/ddem", "sample", "in.json", "-o", "out"],
}
DOCUMENTED_EXITS = {0, 2, 3, 4, 5, 6}


def leaves(node, path=()):
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from leaves(v, path + (i,))


def replaced(root, path, value):
    if not path:
        return value
    node = root
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return root


def mutation(rnd, value):
    """A new value for a leaf (or subtree) `value`."""
    if isinstance(value, bool):
        return rnd.choice([not value, 0, "true", None])
    if isinstance(value, (int, float)):
        c = rnd.random()
        if c < 0.4:
            return rnd.choice(NUMBERS)
        if c < 0.7:
            return value * rnd.choice([1e-9, 1e-3, 0.1, 10, 1e3, 1e9, -1])
        if c < 0.8:
            return value + rnd.choice([-1, 1])
        return rnd.choice([None, "1", [], {}, True])
    if isinstance(value, str):
        return rnd.choice(["", "x", value * 2, value.upper(), None, 1, "../" + value, "/dev/null",
                           "/proc/self/mem", "a" * 5000])
    if isinstance(value, list):
        c = rnd.random()
        if c < 0.3 or not value:
            return []
        if c < 0.6:
            return value + [copy.deepcopy(rnd.choice(value))]
        if c < 0.8:
            return value[: len(value) // 2]
        return [value[0]] * 50
    if isinstance(value, dict):
        new = dict(value)
        if value and rnd.random() < 0.6:
            del new[rnd.choice(list(value))]
        else:
            new["zz_unknown"] = 1
        return new
    return rnd.choice([0, "", [], {}])


def absolute_paths(node, base):
    """File references made absolute, so the mutated copy runs from a scratch folder."""
    if isinstance(node, dict):
        for k, v in node.items():
            if isinstance(v, str) and (k == "file" or v.endswith(".json")) and (base / v).exists():
                node[k] = str((base / v).resolve())
            else:
                absolute_paths(v, base)
    elif isinstance(node, list):
        for v in node:
            absolute_paths(v, base)


def problems_of(code, stderr, scratch, kind):
    out = pathlib.Path(scratch, "out")
    if code == "timeout":
        return ["timeout"]
    if code < 0:
        return [f"signal {-code}"]
    found = []
    if code == 1 or "internal error" in stderr:
        found.append("internal error")
    elif code not in DOCUMENTED_EXITS:
        found.append(f"exit {code} is not documented")
    lines = [l for l in stderr.splitlines() if l.strip()]
    if code == 2 and not any("in.json" in l for l in lines):
        found.append("refused without a line naming in.json")
    if code in (2, 3) and out.exists():
        kept = {p.name for p in out.iterdir()}
        if not (kind == "calibrate" and kept <= {"tables", "target.json", ".ddem-output"}):  # README: Calibration
            found.append(f"refused but left {sorted(kept)}")
    if code == 0 and out.exists():
        for f in out.rglob("*.json"):
            text = f.read_text(errors="replace")
            if "NaN" in text or "Infinity" in text:
                found.append(f"non-finite number in {f.relative_to(out)}")
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bin")
    ap.add_argument("seed", type=int)
    ap.add_argument("count", type=int)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--kind", choices=sorted(COMMANDS), default="run")
    ap.add_argument("--timeout", type=float, default=40)
    ap.add_argument("--out", default="mutate-findings")
    a = ap.parse_args()
    rnd = random.Random(a.seed)
    bin_dir = str(pathlib.Path(a.bin).resolve())
    findings = pathlib.Path(a.out)
    flagged = 0
    for it in range(a.count):
        source = pathlib.Path(rnd.choice(a.files)).resolve()
        doc = json.loads(source.read_text())
        absolute_paths(doc, source.parent)
        changes = []
        for _ in range(rnd.choice([1, 1, 1, 2, 3])):
            path, value = rnd.choice(list(leaves(doc)))
            new = mutation(rnd, value)
            doc = replaced(doc, path, new)
            shown = json.dumps(new)
            changes.append(("/" + "/".join(map(str, path)), shown if len(shown) < 40 else shown[:37] + "..."))
        with tempfile.TemporaryDirectory(prefix="ddem-mutate-") as scratch:
            pathlib.Path(scratch, "in.json").write_text(json.dumps(doc))
            args = [s.replace("{bin}", bin_dir) for s in COMMANDS[a.kind]]
            try:
                p = subprocess.run(args, cwd=scratch, capture_output=True, text=True, timeout=a.timeout)
                code, stderr = p.returncode, p.stderr
            except subprocess.TimeoutExpired:
                code, stderr = "timeout", ""
            found = problems_of(code, stderr, scratch, a.kind)
            if found:
                flagged += 1
                findings.mkdir(parents=True, exist_ok=True)
                keep = findings / f"{a.kind}-{a.seed}-{it}.json"
                shutil.copy(pathlib.Path(scratch, "in.json"), keep)
                print(f"[{it}] {source.name} {changes}: exit {code}: {'; '.join(found)} -> {keep}")
                for line in stderr.splitlines()[-3:]:
                    print("    " + line[:300])
                sys.stdout.flush()
    print(f"{a.count} mutated inputs, {flagged} flagged")
    return 1 if flagged else 0


if __name__ == "__main__":
    sys.exit(main())
