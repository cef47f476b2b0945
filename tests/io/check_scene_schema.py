#!/usr/bin/env python3
"""Cross-check: schemas/scene.schema.json and schemas/sample.schema.json as read by an
independent validator (Python's jsonschema, Draft 2020-12) and by ddem itself (`ddem run
--check`) agree on every scene file of the project (the studies' scenes and the test fixtures)
and on every sample file (data/, the bad-input corpus's samples, the fuzzer's seed).

Rule for scenes: a file the schema rejects must make ddem exit with code 2; a file the schema
accepts must make ddem exit 0, unless it is listed in SEMANTIC (valid JSON structure, but a rule
the schema cannot state, such as dt above the critical step), where ddem must exit 2.
Rule for samples (read through a scene that names the file): a file the schema rejects must make
ddem exit 2; the bad-input corpus's samples must all exit 2 (those the schema accepts break a
rule it cannot state: bond ends, stress-free rest lengths, ...); the others must pass both.
Usage: check_scene_schema.py DDEM_BINARY SOURCE_DIR.  Exit 0 agree, 1 disagree, 77 no jsonschema.
"""
import json
import pathlib
import subprocess
import sys
import tempfile

SEMANTIC = {"bad-dt-above-critical.json", "bad-stiffness-overflow.json", "bad-mass-underflow.json",
            "bad-ddem-ep-tiny.json", "bad-cell-motion-inverts.json",
            "bad-all-fixed.json"}


def main():
    binary, source = sys.argv[1], pathlib.Path(sys.argv[2])
    try:
        import jsonschema
    except ImportError:
        print("python3-jsonschema is not installed")
        return 77
    schema = json.loads((source / "schemas" / "scene.schema.json").read_text())
    validator = jsonschema.Draft202012Validator(schema)
    files = sorted((source / "studies").rglob("*.json")) + sorted(
        (source / "tests" / "data" / "scenes").glob("*.json"))
    files = [f for f in files if f.name != "study.json"]
    failures = 0
    for f in files:
        try:
            schema_ok = not list(validator.iter_errors(json.loads(f.read_text())))
        except json.JSONDecodeError:
            schema_ok = False
        run = subprocess.run([binary, "run", "--check", str(f)], capture_output=True, text=True)
        expected = 0 if schema_ok and f.name not in SEMANTIC else 2
        verdict = "ok" if run.returncode == expected else "DISAGREE"
        print(f"{verdict}: {f.relative_to(source)}: jsonschema {'accepts' if schema_ok else 'rejects'},"
              f" ddem exit {run.returncode} (expected {expected})")
        if run.returncode != expected:
            failures += 1
            print(run.stdout + run.stderr)
    sample_schema = jsonschema.Draft202012Validator(
        json.loads((source / "schemas" / "sample.schema.json").read_text()))
    samples = (sorted((source / "data").glob("*.json")) +
               sorted(f for f in (source / "tests" / "data" / "bad" / "sample").glob("*.json")
                      if not f.name.startswith("scene-")) +
               sorted((source / "tests" / "data" / "fuzz").glob("seed-sample*.json")))
    with tempfile.TemporaryDirectory() as tmp:
        for f in samples:
            try:
                schema_ok = not list(sample_schema.iter_errors(json.loads(f.read_text())))
            except json.JSONDecodeError:
                schema_ok = False
            scene = pathlib.Path(tmp) / "scene.json"
            scene.write_text(json.dumps({"sample": {"file": str(f.resolve())},
                                         "material": {"kn": 1e10, "kt_over_kn": 0.5, "rho_p": 2000},
                                         "time": {"steps": 1}}))
            run = subprocess.run([binary, "run", "--check", str(scene)], capture_output=True,
                                 text=True)
            bad = f.parent.name == "sample" and f.parent.parent.name == "bad"
            expected = 2 if bad or not schema_ok else 0
            ok = run.returncode == expected and (bad or schema_ok)
            print(f"{'ok' if ok else 'DISAGREE'}: {f.relative_to(source)}: jsonschema "
                  f"{'accepts' if schema_ok else 'rejects'}, ddem exit {run.returncode} "
                  f"(expected {expected})")
            if not ok:
                failures += 1
                print(run.stdout + run.stderr)
        files += samples
    print(f"{len(files) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
