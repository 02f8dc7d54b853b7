#!/usr/bin/env bash
# clang-format over the C++ files git tracks, with the repository's .clang-format.
#
#   scripts/format.sh            reformat them in place
#   scripts/format.sh --check    change nothing; list the files that are not formatted and exit 1
#
# --root DIR works on another checkout (the format tests use a scratch one). Outside a git
# checkout (a source tarball) there is no list of tracked files: --check says so and exits 77,
# which CTest reports as skipped.
set -euo pipefail

mode=apply
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --check) mode=check ;;
    --root) root="$2"; shift ;;
    *) echo "usage: $0 [--check] [--root DIR]" >&2; exit 2 ;;
  esac
  shift
done

# Debian installs the versioned binary and, with the clang-format package, the plain name.
clang_format=""
for candidate in clang-format clang-format-14; do
  if command -v "$candidate" >/dev/null; then clang_format="$candidate"; break; fi
done
if [[ -z "$clang_format" ]]; then
  echo "format: clang-format not found (scripts/setup.sh installs Debian's clang-format)" >&2
  exit 1
fi

if ! git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "format: $root is not a git checkout: no list of tracked files to check" >&2
  exit 77
fi

mapfile -t files < <(git -C "$root" ls-files -- '*.cpp' '*.h' '*.hpp' '*.cc')
if [[ ${#files[@]} -eq 0 ]]; then
  echo "format: no C++ files tracked in $root" >&2
  exit 1
fi

cd "$root"
if [[ "$mode" == apply ]]; then
  "$clang_format" -i --style=file "${files[@]}"
  exit 0
fi

# One clang-format over every file (one process per file costs half a minute); each
# difference is reported as "FILE:LINE:COL: error: code should be clang-formatted".
report=$("$clang_format" --dry-run -Werror --style=file "${files[@]}" 2>&1 >/dev/null) || true
mapfile -t unformatted < <(printf '%s\n' "$report" |
  sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
if [[ ${#unformatted[@]} -eq 0 ]] && grep -q "error:" <<<"$report"; then
  echo "format: clang-format failed:" >&2
  printf '%s\n' "$report" >&2
  exit 1
fi
if [[ ${#unformatted[@]} -gt 0 ]]; then
  echo "format: ${#unformatted[@]} of ${#files[@]} C++ files are not clang-formatted:" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  echo "format: run scripts/format.sh to fix them" >&2
  exit 1
fi
echo "format: all ${#files[@]} C++ files are clang-formatted"
