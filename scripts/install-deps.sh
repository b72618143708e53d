#!/usr/bin/env bash
# Installs the Debian packages mbgen needs to build, test and plot, and nothing when all are there.
# Usage: scripts/install-deps.sh        (run as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libginac-dev libfmt-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  liborocos-kdl-dev
  libmujoco-dev libdart-dev libdart-utils-urdf-dev liburdfdom-tools
  gnuplot-nox
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "mbgen: installing missing packages: ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
