#!/usr/bin/env bash
# Installs what intrude needs from Debian 12 (only what is missing) and builds it in build/.
# Usage: scripts/setup.sh            (Release build in build/)
#        BUILD_DIR=build-asan CMAKE_ARGS=-DINTRUDE_SANITIZE=ON scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libtomlplusplus-dev libcli11-dev libfmt-dev
          nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
          libopenmpi-dev openmpi-bin python3 python3-numpy python3-matplotlib python3-scipy
          zlib1g-dev libassimp-dev python3-vtk9 clang-format-14)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  # Without the recommended packages (gfortran through libopenmpi-dev, Tk through matplotlib):
  # nothing here uses them, and CI installs everything on every run.
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
