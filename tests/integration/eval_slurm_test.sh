#!/bin/bash
# scripts/eval_slurm.sh on a real single-node Slurm (scripts/slurm_local.sh: munged, slurmctld
# and slurmd on this machine, in a temporary folder, started and stopped here): a small study
# (2 graphs x 2 synthetic scenes, 4 frames) as one `dirtflow eval` process and as 2 shards in a
# job array + the dependent merge, where shard 2 cannot count a scene on its first attempt (it
# exits 1 naming it); `wait` must name the shard and the scene, the merge must not run,
# `resubmit` must run only shard 2 and the merge, and the merged reports must equal the one
# process's byte for byte.
#
#   eval_slurm_test.sh DIRTFLOW_EXE SOURCE_DIR
#
# Exit 77 (CTest: skipped) when slurm-wlm or munge is not installed or not running as root,
# except under CI (CI=true), where scripts/setup.sh installs them and a skip would hide a
# broken set-up: there it fails.
#
# Every daemon and job it starts is stopped on every way out: the EXIT trap on success,
# failure or a signal, each wait bounded by `timeout` (well inside CTest's TIMEOUT), and a
# watcher in its own session that stops the local Slurm if this script is killed outright
# (SIGKILL, as CTest does on its timeout) before the trap could run.
set -euo pipefail

exe=$1
src=$2
cd "$src"

skip() {
  if [ "${CI:-}" = true ]; then
    echo "FAILED: $* (under CI the set-up must provide it)"
    exit 1
  fi
  echo "SKIPPED: $*"
  exit 77
}
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null ||
    skip "$tool not found; this test needs Debian's slurm-wlm and munge (apt-get install -y slurm-wlm munge)"
done
[ "$(id -u)" -eq 0 ] || skip "a local slurmd must run as root"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/dirtflow_slurm_test.XXXXXX")
ok=0
cleanup() {
  trap - EXIT INT TERM
  scripts/slurm_local.sh stop "$tmp/slurm" || true
  [ -z "${watcher:-}" ] || kill "$watcher" 2>/dev/null || true
  if [ "$ok" = 1 ]; then rm -rf "$tmp"; else echo "left for inspection: $tmp"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM
setsid bash -c 'while kill -0 "$1" 2>/dev/null; do sleep 1; done; "$2" stop "$3"' \
  watcher "$$" "$PWD/scripts/slurm_local.sh" "$tmp/slurm" </dev/null >/dev/null 2>&1 &
watcher=$!
fail() {
  echo "FAILED: $*"
  for f in "$tmp"/study/logs/*.log "$tmp"/slurm/log/slurmctld.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
  done
  exit 1
}

start_rc=0
timeout 30 scripts/slurm_local.sh start "$tmp/slurm" || start_rc=$?
[ "$start_rc" = 0 ] || { [ "$start_rc" = 77 ] && exit 77; fail "the local Slurm did not start"; }
# shellcheck source=/dev/null
. "$tmp/slurm/env.sh"

study=(--compare graphs/default.yaml graphs/ipa2013.yaml --synthetic --floors office,kitchen
       --groups paper2 --frames 4 --thresholds 0.1,0.15 --no-plots --no-pictures)

timeout 40 "$exe" eval "${study[@]}" --out "$tmp/one" > "$tmp/one.log" 2>&1 || { cat "$tmp/one.log"; fail "one process"; }

# Shard 2 (kitchen-paper2 of both graphs) fails on its first attempt as a shard does whose
# scene cannot be evaluated: a file stands where its default graph's scene folder goes, so
# dirtflow cannot write that scene, does not count it, and exits 1 without a result.
cat > "$tmp/dirtflow-flaky" <<EOF
#!/bin/bash
blocker="$tmp/study/shard-2/default"
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ -e "$tmp/fail-once" ]; then
  rm -f "$tmp/fail-once"
  mkdir -p "\$(dirname "\$blocker")"
  echo "a file, not a folder" > "\$blocker"
elif [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ -f "\$blocker" ]; then
  rm -f "\$blocker"
fi
exec "$exe" "\$@"
EOF
chmod +x "$tmp/dirtflow-flaky"
touch "$tmp/fail-once"

rc=0
timeout 60 scripts/eval_slurm.sh submit --study "$tmp/study" --shards 2 --dirtflow "$tmp/dirtflow-flaky" \
  --wait -- "${study[@]}" > "$tmp/submit.log" 2>&1 || rc=$?
cat "$tmp/submit.log"
[ "$rc" = 1 ] || fail "submit --wait exited $rc, expected 1 (shard 2 failed)"
grep -q "shard(s) without a result: 2 (of 2); the merge did not run" "$tmp/submit.log" || fail "shard 2 not named"
grep -q "dirtflow eval: shard 2/2 failed: 1 scene run(s) not counted" "$tmp/submit.log" || fail "shard 2's failure not shown"
grep -q "^  default kitchen-paper2: " "$tmp/submit.log" || fail "shard 2's uncounted scene not named"
[ -f "$tmp/study/shard-2/eval_shard.incomplete.json" ] || fail "shard 2 left no incomplete result"
[ ! -e "$tmp/study/shard-2/eval_shard.json" ] || fail "shard 2 has a result although a scene was not counted"
[ -f "$tmp/study/shard-1/eval_shard.json" ] || fail "shard 1 has no result"
[ ! -e "$tmp/study/merged" ] || fail "the merge ran although shard 2 failed"

timeout 40 scripts/eval_slurm.sh resubmit --study "$tmp/study" --wait > "$tmp/resubmit.log" 2>&1 || { cat "$tmp/resubmit.log"; fail "resubmit"; }
cat "$tmp/resubmit.log"
grep -q "shard(s) 2 again as array job" "$tmp/resubmit.log" || fail "resubmit did not submit shard 2 alone"
[ "$(ls "$tmp"/study/logs/shard-1.*.log | wc -l)" = 1 ] || fail "shard 1 ran again"
[ "$(ls "$tmp"/study/logs/shard-2.*.log | wc -l)" = 2 ] || fail "shard 2 has not two attempts' logs"

for f in summary.md curves.csv objects.csv scenes.csv items.csv eval.json; do
  cmp "$tmp/one/$f" "$tmp/study/merged/$f" || fail "$f differs between one process and the Slurm study"
done
grep -q "2 of 2 scenes counted" "$tmp/study/merged/summary.md" || fail "summary.md: scenes not counted"
scripts/eval_slurm.sh status --study "$tmp/study"
ok=1
echo "PASSED: 2 shards on Slurm (one failed once, resubmitted alone) merged equal one process"
