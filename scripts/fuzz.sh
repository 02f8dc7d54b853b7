#!/usr/bin/env bash
# Fuzzes the input readers with libFuzzer (clang, AddressSanitizer + UBSan), one target after
# the other, on one core:
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]   # default: 60 s for each of every target
#
# Targets (tests/fuzz/<target>_fuzzer.cpp): graph_loader labels_xml tum_lists config_yaml
# ros_bag database_index.
#
# Configures build-fuzz (CMake preset `fuzz`) if needed and builds only the fuzz targets, with
# one job. Each target starts from its committed seeds (tests/fuzz/corpus/<target>, only read)
# plus what earlier runs found (build-fuzz/tests/fuzz/corpus/<target>, where new inputs go).
# A crash, sanitizer report, unexpected exception, timeout (10 s) or excess memory (2 GiB) is
# written to tests/fuzz/crashes/<target>-<kind>-<sha1> (git-ignored); the script goes on with
# the next target and exits 1 at the end when anything was found. To keep a finding: minimise
# it (build-fuzz/bin/fuzz_<target> -minimize_crash=1 -runs=100000 FILE), add it to
# tests/fuzz/corpus/<target>/ under a name saying what it is, and fix the reader; the normal
# build's fuzz_replay.<target> test then replays it on every ctest run.
#
# Environment: BUILD_DIR (default build-fuzz), FUZZ_ARGS (more libFuzzer flags).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
seconds=${1:-60}
shift || true
all_targets=(graph_loader labels_xml tum_lists config_yaml ros_bag database_index)
targets=("$@")
((${#targets[@]})) || targets=("${all_targets[@]}")
case "$seconds" in '' | *[!0-9]*) echo "usage: $0 [SECONDS] [TARGET...]" >&2; exit 2 ;; esac
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] ||
    { echo "$0: unknown target '$t'; targets: ${all_targets[*]}" >&2; exit 2; }
done

# clang's libFuzzer runtime is in Debian's libclang-rt-14-dev.
if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null |
    grep -q "install ok installed"; then
  echo "== installing clang and libclang-rt-14-dev"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi

build_dir=${BUILD_DIR:-build-fuzz}
if [ ! -f "$build_dir/build.ninja" ]; then
  echo "== configuring $build_dir (preset fuzz)"
  cmake --preset fuzz -B "$build_dir" >/dev/null
fi
echo "== building the fuzz targets (one job)"
ninja -C "$build_dir" -j1 "${targets[@]/#/fuzz_}"

crashes=tests/fuzz/crashes
mkdir -p "$crashes"
export UBSAN_OPTIONS="suppressions=$here/tests/sanitizers/ubsan.supp:print_stacktrace=1:${UBSAN_OPTIONS:-}"
found=()
for t in "${targets[@]}"; do
  work="$build_dir/tests/fuzz/corpus/$t"
  mkdir -p "$work"
  echo "== fuzz_$t for $seconds s (log: $build_dir/fuzz_$t.log)"
  # shellcheck disable=SC2086  # FUZZ_ARGS is a list of flags
  if "$build_dir/bin/fuzz_$t" -max_total_time="$seconds" -max_len=1048576 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -dict="tests/fuzz/dict/$t.dict" \
      -artifact_prefix="$crashes/$t-" ${FUZZ_ARGS:-} "$work" "tests/fuzz/corpus/$t" \
      >"$build_dir/fuzz_$t.log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^Done [0-9]+ runs" "$build_dir/fuzz_$t.log" | tail -2 || true
  else
    found+=("$t")
    grep -E "^==[0-9]+==ERROR|runtime error|terminate called|what\(\)|^SUMMARY|Test unit written" \
      "$build_dir/fuzz_$t.log" | head -8 || true
  fi
done
if ((${#found[@]})); then
  echo "== findings in: ${found[*]} (inputs in $crashes/, logs in $build_dir/fuzz_<target>.log)"
  exit 1
fi
echo "== nothing found"
