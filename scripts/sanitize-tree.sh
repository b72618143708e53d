#!/usr/bin/env bash
# Configures the one sanitized build tree, build-sanitize/ (clang, AddressSanitizer and
# UndefinedBehaviorSanitizer, -O1 -g, warnings as errors, the libFuzzer targets too), and
# builds the given targets in it. scripts/fuzz.sh builds fuzz-targets there and
# scripts/test-sanitize.sh unit-tests, so the objects both need are compiled once
# (docs/fuzzing.md, docs/architecture.md).
# Usage: scripts/sanitize-tree.sh TARGET...
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-sanitize"
"$root/scripts/install-deps.sh"
# -O1: the sanitizers' usual level, far quicker to compile than -O3, readable stack traces.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DMBGEN_SANITIZE=address,undefined -DMBGEN_FUZZ=ON -DMBGEN_WERROR=ON \
  -DMBGEN_BUILD_BENCH=OFF -DMBGEN_INSTALL=OFF >/dev/null
# A report aborts the program; the build runs the test executables (gtest_discover_tests), so
# the options hold from here on. lsan.supp lists third-party leaks only.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp:print_suppressions=0}"
cmake --build "$build" -j"$(nproc)" --target "$@"
