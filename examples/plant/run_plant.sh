#!/usr/bin/env bash
# Reruns the organisms on the ground of docs/plant.md (MuJoCo as the plant) and writes, per run,
# NAME.csv, NAME.json, NAME.png (joints), NAME_top.png (and NAME_side.png for the quadruped),
# and the table metrics.md into a folder:
#
#   examples/plant/run_plant.sh [OUT_DIR]        (default out/plant)
#
# Runs, 10 s each, computed torque with the EKF and the original's measurement noise (variance
# 0.0003), seed 1, every gain and covariance the default: on the ground the load rule's
# (docs/control.md, "Loads the model lacks"), on the fixed-base numeric plant the model's:
# - the snake (snake5.json) on its belly, then on passive wheels, and on the fixed-base numeric
#   plant for comparison: the default sine (0.3 rad, 0.25 Hz);
# - the quadruped (quadruped.json) floating on the ground and on the fixed-base numeric plant:
#   the 0.3 rad, 1 Hz gait with the knees pressed down 0.9 rad (past the +-45 degree software
#   limit, hence --no-limits; MuJoCo keeps the mechanical stops).
# The mbgen binary is $MBGEN, else build/cli/mbgen, else mbgen on PATH. Needs gnuplot and
# python3; the MuJoCo runs need an mbgen built with MuJoCo.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-out/plant}"
source "$root/examples/find_mbgen.sh" run_plant.sh
command -v python3 > /dev/null || { echo "run_plant.sh: python3 is needed for the table" >&2; exit 1; }
mkdir -p "$out"

common="--controller computed-torque --estimator ekf --noise 0.0003 --seed 1 --duration 10"
snake="$root/examples/topologies/snake5.json --trajectory sine $common"
quadruped="$root/examples/topologies/quadruped.json --trajectory gait --knee-offset 0.9 --no-limits $common"
ground="--plant mujoco --floating-base --ground"

runs=(   # name|arguments
  "snake_belly|$snake $ground"
  "snake_wheels|$snake $ground --wheels"
  "snake_numeric|$snake"
  "quadruped_ground|$quadruped $ground"
  "quadruped_numeric|$quadruped"
)
for run in "${runs[@]}"; do
  IFS='|' read -r name args <<< "$run"
  # shellcheck disable=SC2086
  "$mbgen" simulate $args --csv "$out/$name.csv" --plot "$out/$name.png" --json > "$out/$name.json"
  echo "$name"
done

python3 - "$out" "${runs[@]%%|*}" <<'PY'
import json, sys
out, names = sys.argv[1], sys.argv[2:]
lines = ["| run | RMS error per joint (rad) | distance (m) | per cycle (m) | base height (m) | tilt max (rad) | fell |",
         "| --- | --- | --- | --- | --- | --- | --- |"]
for name in names:
    d = json.load(open(f"{out}/{name}.json"))
    rms = " / ".join(f"{x:.3f}" for x in d["rms_error"])
    if d.get("plant") == "mujoco":
        h = d["base_height"]
        cells = [f"{d['distance']:.3f}", f"{d['distance_per_cycle']:.4f}",
                 f"{h['min']:.4f} .. {h['max']:.4f}", f"{d['base_tilt']['max']:.3f}",
                 "yes" if d["fell"] else "no"]
    else:
        cells = ["(fixed)"] * 4 + ["-"]
    if d["diverged"]:
        cells[-1] += " (diverged)"
    lines.append(f"| {name} | {rms} | " + " | ".join(cells) + " |")
open(f"{out}/metrics.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
