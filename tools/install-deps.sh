#!/usr/bin/env bash
# Installs every Debian 12 package locomanip needs to build, test and run against the simulator.
# Idempotent; needs root (or sudo). Nothing is downloaded from anywhere but Debian's archive.
set -euo pipefail
packages=(
  build-essential cmake pkg-config ccache git python3
  libeigen3-dev coinor-libipopt-dev libyaml-cpp-dev libcli11-dev libsystemd-dev systemd libzstd-dev
  cyclonedds-dev cyclonedds-tools
  libmujoco-dev libqhull-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libosmesa6-dev libglfw3-dev xvfb ffmpeg
  can-utils
  libgtest-dev libgmock-dev libbenchmark-dev
  iceoryx libiceoryx-posh-dev libiceoryx-hoofs-dev
  python3-matplotlib python3-numpy
  clang-14 libclang-rt-14-dev llvm-14          # libFuzzer targets and their sanitizers (tools/fuzz.sh)
  stress-ng rt-tests                           # the suite under load; cyclictest
  nlohmann-json3-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO=sudo
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#packages[@]} packages present"
fi
