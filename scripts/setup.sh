#!/usr/bin/env bash
# Set-up: install exactly the Debian packages earol's build needs (apt only when something is
# missing), then configure and build everything into build/. Idempotent; as root on a fresh
# Debian 12 machine, or as any user once the packages are there.
#   EAROL_BUILD_TYPE  (default Release)   EAROL_JOBS (default: nproc)
#   EAROL_CMAKE_ARGS  extra arguments for the CMake configure step
#   --cluster         also install Slurm and munge (sharded `earol bench` sweeps, the ctest
#                     label `cluster`); no daemon is configured or started
set -euo pipefail
cd "$(dirname "$0")/.."
cluster=0
for arg in "$@"; do
  case $arg in
    --cluster) cluster=1 ;;
    *) echo "setup: unknown option '$arg' (only --cluster)" >&2; exit 2 ;;
  esac
done

# Each package and why (README "Dependencies" says the same):
packages=(
  cmake g++ make pkg-config ccache   # toolchain (already on the machine; listed for fresh hosts)
  libeigen3-dev                     # linear algebra everywhere
  libyaml-cpp-dev                   # config and world files (earol::io)
  libcli11-dev                      # command-line parsing (apps/earol)
  nlohmann-json3-dev                # JSON results (apps/earol)
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and kernels
  libpcl-dev                        # RANSAC ring detection, PCD I/O, kd-tree reference
  libfcl-dev liboctomap-dev         # collision checking
  libnlopt-cxx-dev                  # NLopt L-BFGS backend of the trajectory optimizer
  librosbag-dev libsensor-msgs-dev libgeometry-msgs-dev   # ROS 1 bags without ROS
  python3-rosbag                    # independent bag check in the tests
  python3-matplotlib python3-numpy  # plots of earol sim / bench
  libstb-dev                        # PNG output of entropy images
  robin-map-dev                     # open-addressing hash map of the voxel maps
  libsqlite3-dev libzstd-dev liblz4-dev zlib1g-dev   # ROS 2 bags: rosbag2 .db3 (SQLite), MCAP chunks (zstd, lz4), CRC32 (zlib)
  libceres-dev                      # pose-graph optimisation of the relocalization
  clang-14 libfuzzer-14-dev         # fuzzing the file readers (scripts/fuzz.sh, CI)
)
if [ "$cluster" = 1 ]; then
  packages+=(slurm-wlm munge)       # --cluster: Slurm job arrays of sharded bench sweeps
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
      echo "setup: missing packages (${missing[*]}) and not root: install them, then rerun" >&2
      exit 1
    fi
  else
    SUDO=""
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

build_type=${EAROL_BUILD_TYPE:-Release}
jobs=${EAROL_JOBS:-$(nproc)}
# shellcheck disable=SC2086
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" -DPython3_EXECUTABLE=/usr/bin/python3 \
  ${EAROL_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "$jobs"
echo "setup: built into build/ ($build_type)"
