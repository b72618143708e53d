#!/usr/bin/env bash
# Builds mbgen with AddressSanitizer and UndefinedBehaviorSanitizer, warnings as errors, into
# build-sanitize/ and runs the unit tests there (ctest -L unit, docs/architecture.md). A
# sanitizer report aborts the program, so the test that triggered it fails. Only the unit
# tests' executables are built, at -O1 (the sanitizers' usual level, quicker to compile than
# -O3, with readable stack traces).
# Usage: scripts/test-sanitize.sh        (from any folder)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-sanitize"
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" -DMBGEN_SANITIZE=address,undefined -DMBGEN_WERROR=ON \
  -DMBGEN_BUILD_BENCH=OFF -DMBGEN_INSTALL=OFF
cmake --build "$build" -j"$(nproc)" --target unit-tests
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
ctest --test-dir "$build" -L '^unit$' --output-on-failure -j"$(nproc)"
