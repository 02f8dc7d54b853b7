#!/bin/bash
# scripts/param_tables.py on a copy of a README: a hand-edited parameter table fails `check`
# with the file, the plugin and the differing row; `update` restores the generated table; a
# table without its end marker is an error naming the line.
#   param_tables_test.sh PYTHON param_tables.py DIRTFLOW README
set -u
python=$1 script=$2 dirtflow=$3 readme=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
check() { "$python" "$script" check --dirtflow "$dirtflow" "$@"; }

copy=$tmp/README.md
cp "$readme" "$copy"
check "$copy" >"$tmp/out" || fail "the unchanged README fails: $(cat "$tmp/out")"

# A wrong table: one description changed by hand.
sed -i 's/smallest blob kept/smallest blob written by hand/' "$copy"
grep -q 'written by hand' "$copy" || fail "the README has no min_area_px row to change"
check "$copy" >"$tmp/out"
rc=$?
[ "$rc" -eq 1 ] || fail "check of a wrong table exited $rc, want 1: $(cat "$tmp/out")"
grep -q "^$copy:[0-9]*: the parameter table of 'dirt_threshold' differs" "$tmp/out" ||
  fail "the message does not name the file and the plugin: $(cat "$tmp/out")"
grep -q '^-| `min_area_px` .*written by hand' "$tmp/out" || fail "no diff of the row: $(cat "$tmp/out")"

# update writes the generated table back.
"$python" "$script" update --dirtflow "$dirtflow" "$copy" >/dev/null || fail "update failed"
cmp -s "$copy" "$readme" || fail "update did not restore the generated table"

# A begin marker without its end.
grep -v '^<!-- params:dirt_threshold end -->$' "$readme" >"$copy"
check "$copy" >"$tmp/out" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "a table without end marker exited $rc, want 2"
grep -q "$copy:[0-9]*: table of 'dirt_threshold' has no end marker" "$tmp/out" ||
  fail "the message does not name the line: $(cat "$tmp/out")"
echo "ok"
