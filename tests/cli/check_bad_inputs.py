#!/usr/bin/env python3
"""Replays the bad-input corpus (tests/data/bad/cases.json, written by make_corpus.py beside it).

For every case: run ddem with its arguments in a fresh scratch folder and require
  * the expected exit code (2 invalid input, 3 numerical failure, ...; README "Exit codes");
  * a line of stderr matching the case's pattern ({case}, {dir}, {out} substituted);
  * no "internal error", no signal, nothing on stderr longer than one line per problem's worth
    (at most 50 lines);
  * for a refusal (exit 2 input, 3 numerical failure) nothing left behind: the output path as it
    was before (absent, or the same file/folder content) and no partial folders beside it. An
    answer of another kind (0; 4, the calibration's report of an infeasible target) writes its
    output and is not checked for that.
Usage: check_bad_inputs.py DDEM_BINARY SOURCE_DIR.  Exit 0 all pass, 1 otherwise.
"""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

TIMEOUT = 120  # s; every case is rejected before any long computation


def snapshot(path):
    """What is at `path` (to compare before and after)."""
    if not os.path.lexists(path):
        return None
    if os.path.isdir(path):
        return sorted((str(p.relative_to(path)), p.read_bytes() if p.is_file() else b"")
                      for p in pathlib.Path(path).rglob("*"))
    return pathlib.Path(path).read_bytes()


def main():
    binary, source = os.path.abspath(sys.argv[1]), pathlib.Path(sys.argv[2]).resolve()
    corpus = source / "tests" / "data" / "bad"
    cases = json.loads((corpus / "cases.json").read_text())["cases"]
    failures = []
    for case in cases:
        with tempfile.TemporaryDirectory(prefix="ddem-bad-") as scratch:
            out = os.path.join(scratch, "out")
            if case.get("setup") == "out-is-file":
                pathlib.Path(out).write_text("a user's file\n")
            elif case.get("setup") == "out-is-foreign-folder":
                os.mkdir(out)
                pathlib.Path(out, "notes.txt").write_text("a user's notes\n")
            file = str(corpus / case["file"]) if "file" in case else ""
            folder = str(corpus / case["file"]).rsplit("/", 1)[0] if "file" in case else str(corpus / case["name"].split("/")[0])
            subst = {"{case}": file, "{dir}": folder, "{out}": out}

            def fill(text):
                for k, v in subst.items():
                    text = text.replace(k, v)
                return text

            args = [fill(a) for a in case["args"]]
            targets = [a for a in args if a.startswith(scratch) or a == file or a == folder + "/output"]
            before = {t: snapshot(t) for t in targets}
            corpus_before = snapshot(str(corpus))
            try:
                r = subprocess.run([binary] + args, capture_output=True, text=True,
                                   errors="replace", timeout=TIMEOUT, cwd=scratch)
            except subprocess.TimeoutExpired:
                failures.append(f"{case['name']}: no answer within {TIMEOUT} s")
                continue
            lines = r.stderr.splitlines()
            problems = []
            if r.returncode != case["exit"]:
                problems.append(f"exit {r.returncode}, expected {case['exit']}")
            regex = case["stderr"]
            for k, v in subst.items():
                regex = regex.replace(k, re.escape(v))
            if regex and not any(re.search(regex, l) for l in lines):
                problems.append(f"no stderr line matches {regex!r}")
            if any("internal error" in l for l in lines):
                problems.append("reports an internal error")
            if len(lines) > 50:
                problems.append(f"{len(lines)} stderr lines")
            if case["exit"] in (2, 3):
                for t in targets:
                    if snapshot(t) != before[t]:
                        problems.append(f"{t} changed")
                if snapshot(str(corpus)) != corpus_before:
                    problems.append("the corpus folder changed")
                left = [p for p in os.listdir(scratch) if ".partial." in p or ".tmp." in p or (p.startswith(".ddem-") and (p.endswith(".tmp") or p.endswith(".partial")))]
                if left:
                    problems.append(f"left behind: {left}")
            if problems:
                failures.append(f"{case['name']}: " + "; ".join(problems) +
                                "\n    args: " + " ".join(args) +
                                "\n    stderr: " + "\n            ".join(lines[:8]))
    print(f"bad-input corpus: {len(cases) - len(failures)} of {len(cases)} cases pass")
    for f in failures:
        print("FAIL " + f)
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
