#!/usr/bin/env bash
# dirtflow set-up in one command, on a fresh Debian 12 machine (as root, or with sudo):
#
#   scripts/setup.sh demo   # install dependencies, build, run the default graph on a synthetic scene
#   scripts/setup.sh test   # install dependencies, build, run the test suite (CI runs this)
#   scripts/setup.sh build  # install dependencies and build only
#
# Idempotent: installed packages are not reinstalled, the build is incremental.
# Environment: BUILD_DIR (default build), JOBS (default: all cores), CTEST_ARGS.
set -euo pipefail

mode=${1:-demo}
case "$mode" in demo|test|build) ;; *) echo "usage: $0 demo|test|build" >&2; exit 2 ;; esac

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}

# ---- 1. Debian packages -------------------------------------------------------
packages=(
  cmake ninja-build g++ pkg-config
  libopencv-dev libopencv-contrib-dev libpcl-dev libeigen3-dev libtbb-dev
  libyaml-cpp-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librosbag-storage-dev libsensor-msgs-dev libtf2-msgs-dev libtf2-dev libroslz4-dev libroscpp-core-dev
  python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "== Debian packages: all present"
fi

# ---- 2. Build -------------------------------------------------------------------
echo "== building in $build_dir with $jobs jobs"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" -j "$jobs"

# ---- 3. Run -----------------------------------------------------------------------
case "$mode" in
  demo)
    out=out/demo
    echo "== running graphs/default.yaml on the built-in synthetic scene"
    "$build_dir/bin/dirtflow" run graphs/default.yaml --out "$out" --stats "$out/stats.json"
    echo
    echo "Dirt map picture: $out/map.png   (map_server map: $out/dirt_map.yaml)"
    ;;
  test)
    echo "== running the test suite (long evaluations excluded: ctest -L eval runs them)"
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE eval ${CTEST_ARGS:-}
    ;;
esac
