#!/usr/bin/env bash
# Installs every Debian 12 package locomanip needs to build, test and run against the simulator, and the npm
# packages of the MCAP reference reader test (tests/record/mcap_reference: the MCAP project's own reader, pinned
# by its package-lock.json). Idempotent; needs root (or sudo). Everything else comes from Debian's archive.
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

# node and npm for the MCAP reference reader (record_mcap_reference_test), from Debian; a node already installed
# with its own npm (a vendor's package that bundles npm conflicts with Debian's npm) is kept.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO=sudo
  echo "install-deps: installing nodejs npm"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
# The reader's packages, exactly as locked; again only when the lock file changed since the last install.
reference="$(cd "$(dirname "$0")/.." && pwd)/tests/record/mcap_reference"
stamp="$reference/node_modules/.locomanip-package-lock.json"
if ! cmp -s "$reference/package-lock.json" "$stamp"; then
  echo "install-deps: npm ci --prefix tests/record/mcap_reference"
  npm ci --prefix "$reference" --no-audit --no-fund --loglevel=error
  cp "$reference/package-lock.json" "$stamp"
else
  echo "install-deps: tests/record/mcap_reference packages present"
fi
