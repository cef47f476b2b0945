#!/usr/bin/env bash
# A/B of the explicit stepper against another revision's, in one process (studies/bench/
# ab_stepper.cpp says how and why): for a change to src/solve/stepper.cpp, on a machine whose
# load drifts.
# Run:    bash studies/bench/ab-stepper.sh REV [slice_s rounds case tiles_x threads]
#         (after bash scripts/setup.sh; REV: a git revision, e.g. HEAD for the working tree's
#         change). REV's src/solve/stepper.cpp must compile against this tree's headers.
# Writes: nothing in the tree; build/ab/ holds REV's stepper, the build/ tree the executable
#         (target ab_stepper, made only with -DDDEM_AB_BASE). Prints the figures.
set -euo pipefail
cd "$(dirname "$0")/../.."
rev=${1:?usage: ab-stepper.sh REV [slice_s rounds case tiles_x threads]}
shift
mkdir -p build/ab
base=$PWD/build/ab/stepper_base.cpp
# REV's stepper in namespace ddem::ab_base, its public functions renamed (an unqualified call
# with ddem's types would otherwise find this tree's by argument-dependent lookup too).
git show "$rev:src/solve/stepper.cpp" | python3 -c '
import re, sys
s = sys.stdin.read()
for name in ("make_stepper", "required_features", "stepper_isa"):
    s = re.sub(r"\b%s\b" % name, "base_" + name, s)
s = s.replace("double bytes_per_particle(const System&", "double base_bytes_per_particle(const System&")
head = "namespace ddem {\nnamespace {"
assert head in s, "no anonymous namespace at the start of namespace ddem"
s = s.replace(head, "namespace ddem {\nnamespace ab_base {\n"
              "std::unique_ptr<Stepper> base_make_stepper(System&, const StepperOptions&, const Features&);\n"
              "namespace {", 1)
tail = s.rindex("}  // namespace ddem")
print(s[:tail] + "}  // namespace ab_base\n}  // namespace ddem")
' > "$base"
cmake -S . -B build -DDDEM_AB_BASE="$base" > /dev/null
cmake --build build -j"$(nproc)" --target ab_stepper > /dev/null
./build/src/ab_stepper "$@"
