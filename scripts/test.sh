#!/usr/bin/env bash
# Sets everything up and runs the whole test suite through CTest.
# Usage: bash scripts/test.sh [BUILD_DIR] [extra cmake args...]
#   e.g. bash scripts/test.sh build-asan -DDDEM_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
bash scripts/setup.sh "$build" -DDDEM_BUILD_TESTS=ON "$@"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
