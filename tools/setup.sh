#!/usr/bin/env bash
# Installs what gausshand needs on Debian 12 (bookworm): build tools, the libraries from
# Debian's packages, and the npm glTF validator used by the export tests. Idempotent and
# quick when everything is already there. Run as root or with sudo available.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git ccache
  libeigen3-dev libceres-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libtinygltf-dev nlohmann-json3-dev libcli11-dev liblo-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev libomp-dev
  clang libclang-rt-14-dev
  # camera backends of the sources module (docs/sources.md); libfreenect's package also
  # ships fakenect, its playback library, which the kinect1 tests run on
  libfreenect-dev libopenni2-dev
  # the hands module's k-d tree (header-only; src/hands/)
  libnanoflann-dev
  # gausshand live: the window (highgui, only the program links it) and its test under Xvfb
  libopencv-highgui-dev xvfb xauth
  # The Python bindings (src/python/, docs/python.md) and their tests, for /usr/bin/python3.
  pybind11-dev python3-dev python3-numpy python3-pytest
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The Khronos glTF validator (npm package gltf-validator), installed into tools/node/.
if [ ! -f tools/node/node_modules/gltf-validator/package.json ]; then
  echo "setup: installing gltf-validator (npm)"
  mkdir -p tools/node
  npm install --no-audit --no-fund --loglevel=error --prefix tools/node \
      gltf-validator@2.0.0-dev.3.10 >/dev/null
  [ -f tools/node/node_modules/gltf-validator/package.json ] || {
    echo "setup: npm could not install gltf-validator" >&2; exit 1; }
fi
echo "setup: all dependencies present"
