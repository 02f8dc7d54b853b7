#!/usr/bin/env bash
# The `sanitize` label must reach the gtest cases of the subset (tests/sanitizers/subset.cmake),
# not only the fuzz replays, and must not spread to programs outside it: `ctest -L sanitize` is
# what the sanitizer builds run.
#   label_reaches_gtest_cases.sh CTEST_COMMAND BUILD_DIR
set -euo pipefail
ctest=$1 build=$2
listing=$("$ctest" --test-dir "$build" -N -L sanitize)
fail=0
# One case of a subset program in each part: the engine (runner, graph loader, plugin loader), an
# io reader, and a fuzz replay.
for name in RunnerTest. GraphTest. PluginLoader. IoSequence. fuzz_replay.; do
  if ! grep -q "Test *#[0-9]*: ${name}" <<<"$listing"; then
    echo "FAIL: no '${name}*' test carries the label sanitize" >&2
    fail=1
  fi
done
# cli_test is outside the subset: none of its cases may carry the label.
if grep -q "Test *#[0-9]*: CliTest\." <<<"$listing"; then
  echo "FAIL: CliTest.* (cli_test, outside the subset) carries the label sanitize" >&2
  fail=1
fi
tail -n 1 <<<"$listing"
exit "$fail"
