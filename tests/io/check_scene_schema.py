#!/usr/bin/env python3
"""Cross-check: schemas/scene.schema.json as read by an independent validator (Python's
jsonschema, Draft 2020-12) and by ddem itself (`ddem run --check`) agree on every scene file of
the project: the studies' scenes and the test fixtures.

Rule: a file the schema rejects must make ddem exit with code 2; a file the schema accepts must
make ddem exit 0, unless it is listed in SEMANTIC (valid JSON structure, but a rule the schema
cannot state, such as dt above the critical step), where ddem must exit 2.
Usage: check_scene_schema.py DDEM_BINARY SOURCE_DIR.  Exit 0 agree, 1 disagree, 77 no jsonschema.
"""
import json
import pathlib
import subprocess
import sys

SEMANTIC = {"bad-dt-above-critical.json"}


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
    print(f"{len(files) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
