#!/usr/bin/env bash
# Fuzzes every reader of a user's file (scene, sample, study, target, table, journal, LAMMPS dump:
# tests/fuzz/fuzz_readers.cpp) with clang's libFuzzer, AddressSanitizer and UBSan, for SECONDS.
# Usage: bash scripts/fuzz.sh SECONDS [BUILD_DIR]      (default BUILD_DIR: build-fuzz)
#   BUILD_DIR may be a clang sanitizer build configured with -DDDEM_FUZZ=ON (CI reuses its own);
#   otherwise it is configured here.
# Seeds: the repository's input files (tests/data, studies, the sample in data/ is too large and
# left out) and earlier findings (tests/data/fuzz/). A dictionary of every key and enum value of
# schemas/ steers the mutations. New inputs go to BUILD_DIR/fuzz/corpus, never into the tree.
# A finding (crash, sanitizer report, unexpected exception, a problem line that is not one line
# naming its file) is written to BUILD_DIR/fuzz/ and the script exits 1: turn it into a case of
# tests/data/bad (make_corpus.py) or keep it in tests/data/fuzz/, and fix the reader. A timeout
# or memory blow-up is saved there too and counted, not fatal (below).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: bash scripts/fuzz.sh SECONDS [BUILD_DIR]}
build=${2:-build-fuzz}

if ! command -v clang++ > /dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q && apt-get install -y -q --no-install-recommends clang
fi
if ! grep -q '^DDEM_FUZZ:BOOL=ON' "$build/CMakeCache.txt" 2> /dev/null; then
  bash scripts/setup.sh "$build" -DCMAKE_CXX_COMPILER=clang++ -DDDEM_FUZZ=ON -DDDEM_SANITIZE=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
else
  cmake --build "$build" -j"$(nproc)" --target fuzz_readers
fi

work="$build/fuzz"
mkdir -p "$work/corpus" "$work/seeds"
find tests/data studies -name '*.json' -size -64k -exec cp -t "$work/seeds" --backup=numbered {} +
python3 - "$work/readers.dict" schemas/*.schema.json <<'EOF'
import json, sys
words = set()
def walk(node):
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "properties" and isinstance(v, dict):
                words.update(v.keys())
            if k == "enum" and isinstance(v, list):
                words.update(x for x in v if isinstance(x, str))
            walk(v)
    elif isinstance(node, list):
        for v in node:
            walk(v)
for path in sys.argv[2:]:
    walk(json.load(open(path)))
with open(sys.argv[1], "w") as f:
    for w in sorted(words):
        f.write(json.dumps(json.dumps(w)) + "\n")
EOF

echo "fuzz: ${seconds} s over the readers ($(ls "$work/seeds" | wc -l) seeds)"
# Fork mode: a crash, sanitizer report, leak or unexpected exception stops the run and fails;
# an input slower than 10 s or above 2 GiB (a scene whose sample is a large random packing is
# legitimately slow to build) is saved as timeout-* / oom-* in $work and reported, not fatal.
# Look at those too: an unbounded loop or allocation shows up there.
# libFuzzer's fork mode exits with the code of the last job it collected, so a last job that hit
# an ignored timeout (-timeout_exitcode, 70) or memory limit (71) ends the run with that code
# although nothing fatal was found: those two codes pass, any other non-zero code fails.
rc=0
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build/tests/fuzz_readers" -fork=1 -ignore_timeouts=1 -ignore_ooms=1 -timeout_exitcode=70 \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
  -dict="$work/readers.dict" -artifact_prefix="$work/" "$work/corpus" "$work/seeds" tests/data/fuzz \
  || rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 70 ] && [ "$rc" -ne 71 ]; then
  echo "fuzz: FINDING (libFuzzer exit $rc): the input is saved in $work/" >&2
  exit 1
fi
slow=$(find "$work" -maxdepth 1 \( -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
echo "fuzz: no finding in ${seconds} s; slow or large inputs saved so far: ${slow} (in $work)"
