#!/usr/bin/env bash
# Installs the Debian 12 packages aakd needs. Idempotent: does nothing when they are all present.
set -euo pipefail

PACKAGES=(
  cmake g++ pkg-config ninja-build
  coinor-libipopt-dev libceres-dev liburdfdom-dev libeigen3-dev libsuitesparse-dev
  libopenblas0-serial
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev libqhull-dev libgl-dev python3-can socat
  libjs-three libjs-chart.js libpng-dev
)
# Extra packages a caller may ask for (for example the browser test): scripts/setup.sh chromium
PACKAGES+=("$@")

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
