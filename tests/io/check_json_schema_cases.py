#!/usr/bin/env python3
"""Cross-check of ddem's C++ JSON-schema validator (src/io/json_schema.cpp) against an
independent implementation, Python's jsonschema (Draft 2020-12; Debian: python3-jsonschema).

Usage:
  check_json_schema_cases.py [--cases FILE]   the expected verdicts of the shared cases
                                              (default: json_schema_cases.json beside this script)
  check_json_schema_cases.py --verdicts FILE  verdicts the C++ validator gave, written by
                                              tests/io/test_json_schema.cpp as a JSON array of
                                              {"description", "schema", "instance", "valid"}

Only verdicts (valid or not) are compared, not the wording of problems.
Exit status: 0 all agree, 1 some disagree (each is listed), 77 jsonschema is not installed
(CTest's SKIP_RETURN_CODE).
"""
import argparse
import json
import pathlib
import sys


def load_validator_class():
    try:
        import jsonschema
    except ImportError:
        print("python module jsonschema not installed (apt-get install python3-jsonschema)")
        sys.exit(77)
    cls = getattr(jsonschema, "Draft202012Validator", None)
    if cls is None:
        print("jsonschema is too old for draft 2020-12 (needs 4.0 or newer)")
        sys.exit(77)
    return cls


def verdict(validator_class, schema, instance):
    validator_class.check_schema(schema)
    return validator_class(schema).is_valid(instance)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = pathlib.Path(__file__).resolve().parent
    parser.add_argument("--cases", type=pathlib.Path, default=here / "json_schema_cases.json")
    parser.add_argument("--verdicts", type=pathlib.Path)
    args = parser.parse_args()
    validator_class = load_validator_class()

    checks = []  # (description, schema, instance, expected verdict)
    if args.verdicts:
        for entry in json.loads(args.verdicts.read_text(encoding="utf-8")):
            checks.append((entry["description"], entry["schema"], entry["instance"], entry["valid"]))
    else:
        for case in json.loads(args.cases.read_text(encoding="utf-8")):
            for kind, expected in (("valid", True), ("invalid", False)):
                for instance in case[kind]:
                    checks.append((case["description"], case["schema"], instance, expected))

    disagreements = 0
    for description, schema, instance, expected in checks:
        actual = verdict(validator_class, schema, instance)
        if actual != expected:
            disagreements += 1
            print(f"{description}: {json.dumps(instance)}: jsonschema says "
                  f"{'valid' if actual else 'invalid'}, expected {'valid' if expected else 'invalid'}")
    print(f"{len(checks)} verdicts compared, {disagreements} disagree")
    return 1 if disagreements else 0


if __name__ == "__main__":
    sys.exit(main())
