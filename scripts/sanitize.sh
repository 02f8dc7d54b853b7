#!/usr/bin/env bash
# Sanitizer builds and runs:
#
#   scripts/sanitize.sh asan [CTEST_ARGS...]   # AddressSanitizer + UBSan (preset asan-ubsan) on the
#                                             # code that reads untrusted input (label `sanitize`)
#   scripts/sanitize.sh tsan [CTEST_ARGS...]   # ThreadSanitizer (preset tsan) on the runner and eval
#                                             # (label `tsan`), against an instrumented oneTBB
#   scripts/sanitize.sh tsan-build             # only build build-tsan (and its oneTBB)
#   scripts/sanitize.sh onetbb                 # only build the instrumented oneTBB
#
# ThreadSanitizer must see every synchronisation, and the flow graph hands frames from thread to
# thread inside libtbb: Debian's libtbb12 is not instrumented, so TSan reports its hand-offs as
# races. `onetbb` therefore builds Debian's own oneTBB source package (the version of the
# installed libtbb-dev, with Debian's patches) with oneTBB's CMake option TBB_SANITIZE=thread
# into build-tsan/onetbb/prefix; the tsan preset finds TBB there (TBB_DIR), so both the flow
# graph's headers and libtbb are instrumented. Only libtbb is built (no tbbmalloc: with no
# libtbbmalloc beside it, libtbb allocates with malloc, which TSan watches).
#
# The source comes from `apt-get source` and needs a deb-src line. Debian 12 (as root):
#   printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm bookworm-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
#     > /etc/apt/sources.list.d/debian-src.sources && apt-get update
#
# A report fails the test it comes from (TSan and ASan exit 66 / 1, UBSan aborts). Suppressions:
# tests/sanitizers/{tsan,ubsan}.supp, each with the reason it is outside dirtflow.
# Environment: JOBS (default: all cores), ONETBB_SOURCE (a folder with the onetbb_*.dsc and its
# tarballs, instead of apt-get source).
set -euo pipefail

mode=${1:-}
shift || true
case "$mode" in asan|tsan|tsan-build|onetbb) ;; *)
  echo "usage: $0 asan|tsan|tsan-build|onetbb [CTEST_ARGS...]" >&2; exit 2 ;;
esac

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
jobs=${JOBS:-$(nproc)}
supp=$here/tests/sanitizers
# The asan-ubsan and tsan presets compile through ccache; without it installed, configure without.
preset_launcher=()
command -v ccache >/dev/null ||
  preset_launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER= -DCMAKE_C_COMPILER_LAUNCHER=)

build_onetbb() {
  local root=$here/build-tsan/onetbb
  local prefix=$root/prefix
  if [ -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ]; then
    echo "== instrumented oneTBB: present in $prefix"
    return
  fi
  # The version of the installed headers and library, so that the instrumented build is the same code.
  local version
  version=$(dpkg-query -W -f='${Version}' libtbb-dev 2>/dev/null) ||
    { echo "$0: libtbb-dev is not installed (scripts/setup.sh build installs it)" >&2; exit 1; }
  command -v dpkg-source >/dev/null ||
    { echo "$0: dpkg-source is missing: apt-get install dpkg-dev" >&2; exit 1; }
  rm -rf "$root/src" "$root/build"
  mkdir -p "$root/download"
  if [ -n "${ONETBB_SOURCE:-}" ]; then
    cp "$ONETBB_SOURCE"/onetbb_* "$root/download/"
  elif ! ls "$root/download"/onetbb_"${version#*:}".dsc >/dev/null 2>&1; then
    echo "== fetching Debian's source of onetbb $version"
    (cd "$root/download" && apt-get source --download-only -qq "onetbb=$version") || {
      echo "$0: apt-get source onetbb=$version failed: is a deb-src line enabled? (see the head of $0)" >&2
      exit 1
    }
  fi
  dpkg-source --no-check -x "$root/download"/onetbb_"${version#*:}".dsc "$root/src" >/dev/null
  echo "== building oneTBB $version with TBB_SANITIZE=thread into $prefix"
  # A compiler cache where one is installed (the presets use it too): a rebuild is then minutes.
  local launcher=()
  command -v ccache >/dev/null &&
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # TBB_STRICT off: gcc warns that TSan does not model atomic_thread_fence, which -Werror would
  # turn into an error. IPO off: the sanitizer's instrumentation stays per object.
  cmake -S "$root/src" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBBMALLOC_BUILD=OFF \
    -DTBB_STRICT=OFF -DTBB_ENABLE_IPO=OFF "${launcher[@]}" \
    -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib >/dev/null
  cmake --build "$root/build" -j "$jobs"
  cmake --install "$root/build" >/dev/null
}

# The programs the tsan tests run: the engine, the plugins the eval graphs name, runner_test.
tsan_targets=(dirtflow runner_test dirtflow_tsan_targets)

build_tsan() {
  build_onetbb
  if [ ! -f build-tsan/build.ninja ]; then
    echo "== configuring build-tsan (preset tsan)"
    cmake --preset tsan "${preset_launcher[@]}" >/dev/null
  fi
  echo "== building ${tsan_targets[*]} in build-tsan"
  cmake --build build-tsan -j "$jobs" --target "${tsan_targets[@]}"
}

case "$mode" in
  onetbb) build_onetbb ;;
  tsan-build) build_tsan ;;
  tsan)
    build_tsan
    echo "== ThreadSanitizer: ctest -L tsan"
    ctest --preset tsan --output-on-failure "$@"
    ;;
  asan)
    if [ ! -f build-asan/build.ninja ]; then
      echo "== configuring build-asan (preset asan-ubsan)"
      cmake --preset asan-ubsan "${preset_launcher[@]}" >/dev/null
    fi
    echo "== building the sanitize subset in build-asan"
    cmake --build build-asan -j "$jobs" --target dirtflow_sanitize_targets
    echo "== AddressSanitizer + UBSan: ctest -L sanitize"
    ctest --preset asan-ubsan -L sanitize -j "$jobs" --output-on-failure "$@"
    ;;
esac
