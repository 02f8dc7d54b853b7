#!/usr/bin/env bash
# scripts/format.sh --check on a scratch git checkout: it passes on a formatted file, and fails
# naming the file once that file is put out of format.
set -euo pipefail
format="$1"
clang_format_config="$2"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

cp "$clang_format_config" "$scratch/.clang-format"
mkdir -p "$scratch/src"
printf 'int add(int a, int b) { return a + b; }\n' >"$scratch/src/good.cpp"
printf 'int twice(int a) { return 2 * a; }\n' >"$scratch/src/bad.cpp"
git -C "$scratch" init -q
git -C "$scratch" add .clang-format src

if ! "$format" --check --root "$scratch" >"$scratch/ok.log" 2>&1; then
  echo "FAIL: formatted files refused:"; cat "$scratch/ok.log"; exit 1
fi

printf 'int   twice( int a ){return 2*a;}\n' >"$scratch/src/bad.cpp"
if "$format" --check --root "$scratch" >"$scratch/bad.log" 2>&1; then
  echo "FAIL: an unformatted file passed:"; cat "$scratch/bad.log"; exit 1
fi
if ! grep -qx '  src/bad.cpp' "$scratch/bad.log" || grep -q 'good.cpp' "$scratch/bad.log"; then
  echo "FAIL: the message does not name exactly the unformatted file:"; cat "$scratch/bad.log"
  exit 1
fi

# Outside a git checkout the check is skipped (77), not passed.
rm -rf "$scratch/.git"
set +e
"$format" --check --root "$scratch" >"$scratch/nogit.log" 2>&1
rc=$?
set -e
if [[ $rc -ne 77 ]]; then
  echo "FAIL: outside git the check returned $rc, not 77 (skipped)"; cat "$scratch/nogit.log"; exit 1
fi
echo "ok: formatted passes, unformatted fails naming src/bad.cpp, no git checkout skips"
