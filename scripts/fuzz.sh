#!/usr/bin/env bash
# Builds the libFuzzer targets in the sanitized tree, build-sanitize/ (clang, ASan and UBSan,
# scripts/sanitize-tree.sh), and runs each for SECONDS (default 60) from its seed corpus in
# tests/data/fuzz/ plus the examples and test topologies. A crash, a leak, a sanitizer report or
# a broken contract stops the run with the input saved in out/fuzz/<target>/; copy it into
# tests/data/fuzz/regressions/ (a test reads every file there). docs/fuzzing.md.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
#        (targets: topology resolved_model descriptor cli_values disturbance)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(topology resolved_model descriptor cli_values disturbance)

build="$root/build-sanitize"
"$root/scripts/sanitize-tree.sh" "${targets[@]/#/fuzz_}"

for target in "${targets[@]}"; do
  corpus="$root/out/fuzz/$target/corpus"
  artifacts="$root/out/fuzz/$target/"
  mkdir -p "$corpus"
  cp "$root"/tests/data/fuzz/"$target"/* "$corpus"/ 2>/dev/null || true
  if [ "$target" = topology ]; then
    cp "$root"/examples/topologies/*.json "$corpus"/
    find "$root/tests/data/topologies" -name '*.json' -exec cp {} "$corpus"/ \;
  fi
  if [ "$target" = resolved_model ]; then cp "$root"/examples/models/*.json "$corpus"/; fi
  echo "== fuzz_$target for ${seconds} s"
  log="$root/out/fuzz/$target.log"
  status=0
  "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" \
    >"$log" 2>&1 || status=$?
  grep -E "^(#[0-9]+ +DONE|SUMMARY|stat::number_of_executed_units|==[0-9]+==ERROR)" "$log" || true
  if [ "$status" -ne 0 ]; then
    echo "fuzz.sh: fuzz_$target failed (exit $status); the input is in $artifacts, the log in $log" >&2
    tail -n 40 "$log" >&2
    exit 1
  fi
done
echo "fuzz.sh: no failure in ${targets[*]} (${seconds} s each)"
