#!/usr/bin/env bash
# Installs the Debian 12 packages ratsim needs (idempotent), then configures and builds.
#   ./setup.sh              install + Release build in ./build
#   ./setup.sh --no-build   install only
#   BUILD_DIR=... CMAKE_ARGS=... ./setup.sh   other build folder / extra CMake options
#   RATSIM_EXTRA_PACKAGES="a b" ./setup.sh     more Debian packages (e.g. clang for .ci/fuzz.sh)
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev zlib1g-dev
  libopencv-dev
  libmujoco-dev libosmesa6-dev libqhull-dev
  libegl-dev  # EGL headers; the EGL render backend loads libEGL (libegl1, libegl-mesa0) at run time
  nlohmann-json3-dev libcli11-dev libfmt-dev libyaml-cpp-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  parallel  # GNU parallel: runs the job lists of `ratsim sweep --emit gnu-parallel`
  slurm-wlm munge  # the slurm.sweep test starts a private single-node Slurm (tests/slurm/)
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/) and its tests
  chromium  # headless browser of the report test (ctest -L browser); its driver comes from npm
  # ROS 1 bags: `export --format rosbag` and replay of bags (librosbag-dev brings rosbag_storage)
  # with the messages they hold; python3-rosbag and python3-opencv write the interop test's bag.
  librosbag-dev librosbag-storage-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libtf2-msgs-dev libstd-msgs-dev
  python3-rosbag python3-sensor-msgs python3-nav-msgs python3-geometry-msgs python3-opencv
)
# The report test runs playwright-core (npm, pinned in tests/browser/package-lock.json) on Node.js
# >= 20; Debian's nodejs (18) only where the machine has none, and the test says if it is too old.
command -v node > /dev/null || packages+=(nodejs npm)

# shellcheck disable=SC2206
packages+=(${RATSIM_EXTRA_PACKAGES:-})
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

[ "${1:-}" = "--no-build" ] && exit 0

build_dir=${BUILD_DIR:-build}
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$(nproc)"
echo "setup: built into $build_dir (ratsim: $build_dir/ratsim)"
