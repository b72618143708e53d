#!/usr/bin/env bash
# Builds mbgen, then runs the main job on a topology: check and describe it, write its firmware
# folder (`mbgen TOPO.json`: generated model, controller and EKF, HAL, host build) into
# out/firmware/<name>, build the folder's host program and run the firmware against the plant
# beside `mbgen simulate`, cross-compile it for a Cortex-M4F when the ARM toolchain is there, and
# profile what the control step costs on the module processors.
# Usage: scripts/run.sh [TOPO.json [CONTROLLER OPTIONS...]]
#   default: examples/topologies/quadruped.json --trajectory gait (the organism walks)
#   CONTROLLER OPTIONS are those of `mbgen firmware` / `mbgen simulate` (--trajectory sine, ...)
# A relative TOPO.json is taken relative to the current folder.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ $# -eq 0 ]; then
  set -- "$root/examples/topologies/quadruped.json" --trajectory gait
fi
topology="$1"
shift
scenario=("$@")
[ -f "$topology" ] || { echo "run.sh: no such file: $topology" >&2; exit 2; }
topology="$(cd "$(dirname "$topology")" && pwd)/$(basename "$topology")"

"$root/scripts/build.sh" mbgen
mbgen="$root/build/cli/mbgen"

echo
echo "== mbgen check $topology   (validate the file, one-line summary)"
"$mbgen" check "$topology"

echo
echo "== mbgen describe $topology   (the resolved model: modules, joints, axes at q = 0)"
"$mbgen" describe "$topology"

out="$root/out/firmware/$(basename "$topology" .json)"
echo
echo "== mbgen $topology -o $out ${scenario[*]}"
echo "   (the firmware folder: computed torque with the EKF at 1 kHz, float; docs/firmware.md)"
"$mbgen" "$topology" -o "$out" "${scenario[@]}"
# The prefix of the folder's programs: the model's name as a C identifier (mbgen_firmware.cmake).
prefix="$(sed -n 's/^set(MBGEN_FW_PREFIX \(.*\))$/\1/p' "$out/mbgen_firmware.cmake")"

echo
echo "== host build of the folder, run against the plant for 2 s, beside mbgen simulate"
echo "   (float firmware against the double simulator: they agree to float precision unless"
echo "   the loop saturates and bounces between limits, which amplifies any rounding)"
cmake -S "$out" -B "$out/build-host" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out/build-host" -j2 >/dev/null
"$out/build-host/${prefix}_host" --duration 2 --csv "$out/host.csv"
# The firmware's defaults, unless the scenario names its own.
defaults=()
[[ " ${scenario[*]-} " == *" --controller "* ]] || defaults+=(--controller computed-torque)
[[ " ${scenario[*]-} " == *" --estimator "* ]] || defaults+=(--estimator ekf)
"$mbgen" simulate "$topology" "${defaults[@]}" --duration 2 "${scenario[@]}" \
  --csv "$out/simulate.csv" >/dev/null
# The largest difference over all samples and columns.
paste -d, "$out/host.csv" "$out/simulate.csv" | awk -F, '
  NR == 1 { half = NF / 2; next }
  { for (i = 1; i <= half; i++) { d = $i - $(i + half); if (d < 0) d = -d; if (d > m) m = d } }
  END { printf "host firmware against mbgen simulate: %d samples, largest difference %.2g\n",
        NR - 1, m }'

if command -v arm-none-eabi-gcc >/dev/null; then
  echo
  echo "== cross build for an ARM Cortex-M4F (-Os, hard float; docs/targets.md)"
  cmake -S "$out" -B "$out/build-m4" -DMBGEN_BOARD=cortex-m4 \
    -DCMAKE_TOOLCHAIN_FILE="$out/targets/cortex-m4/arm-none-eabi.cmake" >/dev/null
  cmake --build "$out/build-m4" -j2 >/dev/null
  arm-none-eabi-size "$out/build-m4/targets/cortex-m4/${prefix}_firmware.elf"
else
  echo
  echo "== no arm-none-eabi-gcc: cross build skipped (scripts/install-deps.sh installs it)"
fi

echo
echo "== mbgen profile $topology   (operations, host time, Blackfin and Cortex-M4F cycles)"
"$mbgen" profile "$topology"
