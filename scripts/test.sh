#!/usr/bin/env bash
# Sets up, builds and runs the tests: the source format (scripts/format.sh --check), every CTest
# test but those labelled `slow`, then the unit and physics tests once more in an
# AddressSanitizer + UndefinedBehaviorSanitizer build.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/format.sh --check
ctest --test-dir build -LE slow --output-on-failure -j2
BUILD_DIR=build-asan CMAKE_ARGS="-DINTRUDE_SANITIZE=ON -DINTRUDE_BUILD_BENCH=OFF" scripts/setup.sh
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan -L 'unit|physics' --output-on-failure -j2
