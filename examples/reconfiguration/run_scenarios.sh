#!/usr/bin/env bash
# Runs the three reconfiguration scenarios of docs/reconfiguration.md and writes, per run,
# NAME.csv, NAME.json and NAME.png into a folder:
#
#   examples/reconfiguration/run_scenarios.sh [OUT_DIR]        (default out/reconfiguration)
#
# All under computed torque + EKF (sensor preset) with the original noise (variance 3e-4),
# seed 1, the controller's model as a firmware built for the first file (and --also) would have:
# - snake_docks: the 5-module snake on its sine; at t = 1 s a sixth module docks at the tail,
#   a topology the firmware has generated code for (--also snake6.json): "model": "generated";
# - quadruped_loses_leg: the quadruped walking; at t = 1 s the rear right leg (hip and knee)
#   undocks, a topology the firmware was not built with: "model": "numeric";
# - chain_branch: a 4-module chain docks a 2-module branch at a side dock at t = 1 s (a T, not
#   in the firmware: numeric) and undocks it at t = 2.5 s (the chain again: generated).
# No --bandwidth: each topology's gains take the noise-aware bandwidth (docs/control.md).
# The mbgen binary is $MBGEN, else build/cli/mbgen, else mbgen on PATH. Needs gnuplot.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-out/reconfiguration}"
source "$root/examples/find_mbgen.sh" run_scenarios.sh
mkdir -p "$out"

common=(--controller computed-torque --estimator ekf --noise 3e-4 --seed 1 --model generated)
run() {
  local name="$1"
  shift
  "$mbgen" simulate "$@" "${common[@]}" --json --csv "$out/$name.csv" --plot "$out/$name.png" \
    > "$out/$name.json"
  echo "$out/$name.json"
}

run snake_docks "$root/examples/topologies/snake5.json" --trajectory sine --duration 3 \
  --also "$here/snake6.json" --reconfigure "1:$here/snake6.json"
run quadruped_loses_leg "$root/examples/topologies/quadruped.json" --trajectory gait \
  --duration 3 --reconfigure "1:$here/quadruped_three_legs.json"
run chain_branch "$here/chain4.json" --trajectory sine --duration 3.5 \
  --reconfigure "1:$here/chain4_branch.json" --reconfigure "2.5:$here/chain4.json"
