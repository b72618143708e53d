#!/usr/bin/env bash
# Builds the unit tests' executables in the sanitized tree, build-sanitize/ (clang,
# AddressSanitizer and UndefinedBehaviorSanitizer, -O1 -g, warnings as errors,
# scripts/sanitize-tree.sh), and runs the unit tests there (ctest -L unit, docs/architecture.md).
# A sanitizer report aborts the program, so the test that triggered it fails. The tree is the
# fuzz targets' too (scripts/fuzz.sh): after a fuzz run the runtime's objects are built already.
# Usage: scripts/test-sanitize.sh        (from any folder)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-sanitize"
"$root/scripts/sanitize-tree.sh" sanitized-unit-tests
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp:print_suppressions=0}"
ctest --test-dir "$build" -L '^unit$' --output-on-failure -j"$(nproc)"
