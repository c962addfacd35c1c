#!/usr/bin/env bash
# Installs shadelab's build and test dependencies from Debian 12's archive.
# Idempotent: runs apt-get update and install only when a package is missing.
# Usage: scripts/install-deps.sh [--test]   (--test adds what the test suite needs)
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libglm-dev libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgbm1
  libglfw3-dev libstb-dev nlohmann-json3-dev libcli11-dev libtbb-dev
  libimgui-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
if [[ "${1:-}" == "--test" ]]; then
  packages+=(xvfb xauth xdotool imagemagick clang-14 libclang-rt-14-dev chromium)
fi
# CI's checks of the house's habits (scripts/check-vectorization.sh, function-sizes.py).
[[ "${1:-}" == "--test" ]] && packages+=(python3)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
