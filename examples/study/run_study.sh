#!/usr/bin/env bash
# Reruns the double-pendulum study of docs/control.md for every control strategy and writes one
# plot per run and a metrics table (metrics.md) into a folder:
#
#   examples/study/run_study.sh [OUT_DIR]        (default out/study)
#
# Runs: a 0.3 rad step; a 0.3 rad, 1 Hz sine with the two disturbances (-0.15 rad on joint 0 at
# 0.55 s, +0.15 rad on joint 1 at 1.0 s), without and with measurement noise of variance 0.0003;
# computed torque with the EKF on the sine with disturbances, with both covariance presets
# (--ekf-preset original: the original experiments' Q and R; sensor, the default: R from the
# noise variance, Q from the filter's bandwidth), with and without noise.
# The mbgen binary is $MBGEN, else build/cli/mbgen, else mbgen on PATH. Needs gnuplot (plots)
# and python3 (the table).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-out/study}"
model="$root/examples/topologies/pendulum2.json"
source "$root/examples/find_mbgen.sh" run_study.sh
command -v python3 > /dev/null || { echo "run_study.sh: python3 is needed for the table" >&2; exit 1; }
mkdir -p "$out"

disturbances=(--disturbance 0.55:0:-0.15 --disturbance 1.0:1:0.15)
sine="--trajectory sine --frequency 1"   # the original study's 1 Hz (the tool's default is 0.25)
runs=()   # name|label|arguments

for c in open-loop pd pd-gravity augmented-pd pid computed-torque local; do
  runs+=("step_$c|step|--controller $c --trajectory step")
done
for c in open-loop pd pd-gravity augmented-pd pid computed-torque local; do
  runs+=("sine_$c|sine + disturbances|--controller $c $sine ${disturbances[*]}")
done
for c in open-loop pd pd-gravity augmented-pd pid computed-torque local; do
  runs+=("noisy_$c|sine + disturbances + noise|--controller $c $sine ${disturbances[*]} --noise 0.0003")
done
for preset in original sensor; do
  ekf="--controller computed-torque --estimator ekf --ekf-preset $preset $sine ${disturbances[*]}"
  runs+=("sine_computed-torque_ekf_$preset|sine + disturbances, EKF preset $preset|$ekf")
  runs+=("noisy_computed-torque_ekf_$preset|sine + disturbances + noise, EKF preset $preset|$ekf --noise 0.0003")
done

: > "$out/runs.txt"
for run in "${runs[@]}"; do
  IFS='|' read -r name label args <<< "$run"
  # shellcheck disable=SC2086
  "$mbgen" simulate "$model" $args --seed 1 --csv "$out/$name.csv" --plot "$out/$name.png" \
    --json > "$out/$name.json"
  printf '%s|%s\n' "$name" "$label" >> "$out/runs.txt"
  echo "$name"
done

python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
rows = []
for line in open(os.path.join(out, "runs.txt")):
    name, label = line.rstrip("\n").split("|", 1)
    j = json.load(open(os.path.join(out, name + ".json")))
    f = lambda v: " / ".join("%.2e" % x if x is not None else "-" for x in v)
    rec = " / ".join("-" if d["recovery_time"] is None else "%.3f" % d["recovery_time"]
                     for d in j["disturbances"]) or ""
    rows.append("| %s | %s | %s | %s | %s | %s | %s | %s | [png](%s.png) |" % (
        label, j["controller"], j["estimator"], f(j["rms_error"]), f(j["max_error"]),
        f(j["steady_state_error"]), f(j["peak_torque"]), rec, name))
with open(os.path.join(out, "metrics.md"), "w") as t:
    t.write("# Double-pendulum study (examples/topologies/pendulum2.json)\n\n")
    t.write("Per-joint values as joint 0 / joint 1; errors in rad, torques in N m, recovery "
            "times in s (- : the error never stays below 10 % of the disturbance).\n\n")
    t.write("| scenario | controller | estimator | RMS error | max error | steady-state error "
            "| peak torque | recovery | plot |\n")
    t.write("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n")
    t.write("\n".join(rows) + "\n")
print(os.path.join(out, "metrics.md"))
PY
