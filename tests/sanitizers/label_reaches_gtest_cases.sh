#!/usr/bin/env bash
# The `sanitize` label must reach the gtest cases of the subset (tests/sanitizers/subset.cmake),
# not only the fuzz replays, and must not spread to programs outside it: `ctest -L sanitize` is
# what the sanitizer builds run.
#   label_reaches_gtest_cases.sh CTEST_COMMAND BUILD_DIR
set -euo pipefail
ctest=$1 build=$2
listing=$("$ctest" --test-dir "$build" -N -L sanitize)
fail=0
# One case of a subset program in each part: the engine (runner, graph loader), the command line,
# an io reader, and a fuzz replay.
for name in RunnerTest. GraphTest. CliTest. IoSequence. fuzz_replay.; do
  if ! grep -q "Test *#[0-9]*: ${name}" <<<"$listing"; then
    echo "FAIL: no '${name}*' test carries the label sanitize" >&2
    fail=1
  fi
done
# eval_test is outside the subset: none of its cases may carry the label.
if grep -q "Test *#[0-9]*: EvalCommand\." <<<"$listing"; then
  echo "FAIL: EvalCommand.* (eval_test, outside the subset) carries the label sanitize" >&2
  fail=1
fi
tail -n 1 <<<"$listing"
exit "$fail"
