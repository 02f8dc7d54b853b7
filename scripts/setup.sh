#!/usr/bin/env bash
# dirtflow set-up in one command, on a fresh Debian 12 machine (as root, or with sudo):
#
#   scripts/setup.sh demo   # install dependencies, build, run the default graph on a synthetic scene
#   scripts/setup.sh test   # install dependencies, build, run the test suite (CI runs this)
#   scripts/setup.sh build  # install dependencies and build only
#   scripts/setup.sh textures  # only fetch the photographic floor textures into data/textures
#
# Idempotent: installed packages are not reinstalled, the build is incremental.
# Environment: BUILD_DIR (default build), JOBS (default: all cores), CTEST_ARGS,
# DIRTFLOW_WERROR=ON (compiler warnings are errors; CI sets it).
set -euo pipefail

mode=${1:-demo}
case "$mode" in demo|test|build|textures) ;; *) echo "usage: $0 demo|test|build|textures" >&2; exit 2 ;; esac

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}

# ---- 1. Debian packages -------------------------------------------------------
packages=(
  cmake ninja-build g++ pkg-config
  libopencv-dev libopencv-contrib-dev libpcl-dev libeigen3-dev libtbb-dev
  libyaml-cpp-dev libspdlog-dev libcli11-dev nlohmann-json3-dev libtinyxml2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librosbag-storage-dev libsensor-msgs-dev libtf2-msgs-dev libtf2-dev libroslz4-dev libroscpp-core-dev
  # the ROS 1 node (plugins/ros) and its test: roscore, rosbag play, message headers, gencpp
  ros-core rosbash python3-rosbag libroscpp-dev libtf2-ros-dev libtf2-eigen-dev libnav-msgs-dev
  libvisualization-msgs-dev libstd-srvs-dev libdiagnostic-msgs-dev libgeometry-msgs-dev
  libmessage-filters-dev libcv-bridge-dev ros-geometry-msgs ros-std-msgs python3-genmsg python3-gencpp
  python3-matplotlib unzip
  # the C++ formatting check (tests/format, scripts/format.sh)
  clang-format
  # a single-node Slurm for scripts/eval_slurm.sh's test (tests/integration/eval_slurm_test.sh)
  slurm-wlm munge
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

# ---- 2. Photographic floor textures (stages/synth/photo_floors.yaml) ---------------
# Sweet Home 3D's texture catalogue and GIMP's patterns, from their Debian packages:
# downloaded as .deb files (not installed: no Java needed) and unpacked into
# data/textures/{sweethome3d,gimp}; GIMP's .pat files are converted to .ppm.
textures_dir=${DIRTFLOW_TEXTURES:-$here/data/textures}
fetch_textures() {
  if [ -f "$textures_dir/.complete" ]; then
    echo "== floor textures: present in $textures_dir"
    return
  fi
  echo "== fetching floor textures into $textures_dir (Debian packages sweethome3d, gimp-data)"
  local work
  work=$(mktemp -d)
  trap 'rm -rf "$work"' RETURN
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  (cd "$work" && apt-get download sweethome3d gimp-data >/dev/null 2>&1) ||
    { $sudo apt-get update -qq && (cd "$work" && apt-get download sweethome3d gimp-data >/dev/null 2>&1); } ||
    { echo "setup: cannot download the Debian packages sweethome3d and gimp-data" >&2; exit 1; }
  dpkg-deb -x "$work"/sweethome3d_*.deb "$work/sh3d"
  dpkg-deb -x "$work"/gimp-data_*.deb "$work/gimp"
  rm -rf "$textures_dir.partial"
  mkdir -p "$textures_dir.partial/sweethome3d" "$textures_dir.partial/gimp"
  unzip -q -j -o "$work/sh3d/usr/share/sweethome3d/sweethome3d.jar" \
    'com/eteks/sweethome3d/io/resources/textures/*' \
    'com/eteks/sweethome3d/io/DefaultTexturesCatalog.properties' -d "$textures_dir.partial/sweethome3d"
  local pat
  for pat in "$work"/gimp/usr/share/gimp/2.0/patterns/*/*.pat; do
    /usr/bin/python3 "$here/scripts/gimp_pattern_to_ppm.py" "$pat" \
      "$textures_dir.partial/gimp/$(basename "$pat" .pat).ppm"
  done
  touch "$textures_dir.partial/.complete"
  rm -rf "$textures_dir"
  mv "$textures_dir.partial" "$textures_dir"
}
fetch_textures
[ "$mode" = textures ] && exit 0

# ---- 3. Build -------------------------------------------------------------------
echo "== building in $build_dir with $jobs jobs"
# DIRTFLOW_WERROR=ON (CI sets it) makes every compiler warning an error.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDIRTFLOW_WERROR="${DIRTFLOW_WERROR:-OFF}" >/dev/null
cmake --build "$build_dir" -j "$jobs"

# ---- 4. Run -----------------------------------------------------------------------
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
