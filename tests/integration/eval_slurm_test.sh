#!/bin/bash
# scripts/eval_slurm.sh on a real single-node Slurm (scripts/slurm_local.sh: munged, slurmctld
# and slurmd on this machine, in a temporary folder, started and stopped here): a small study
# (2 graphs x 2 synthetic scenes, 4 frames) as one `dirtflow eval` process and as 2 shards in a
# job array + the dependent merge, where shard 2 fails on its first attempt; `wait` must name
# it, the merge must not run, `resubmit` must run only shard 2 and the merge, and the merged
# reports must equal the one process's byte for byte.
#
#   eval_slurm_test.sh DIRTFLOW_EXE SOURCE_DIR
#
# Exit 77 (CTest: skipped) when slurm-wlm or munge is not installed or not running as root.
set -euo pipefail

exe=$1
src=$2
cd "$src"

for tool in munged slurmctld slurmd sbatch; do
  if ! command -v "$tool" >/dev/null; then
    echo "SKIPPED: $tool not found; this test needs Debian's slurm-wlm and munge (apt-get install -y slurm-wlm munge)"
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIPPED: a local slurmd must run as root"
  exit 77
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/dirtflow_slurm_test.XXXXXX")
ok=0
cleanup() {
  scripts/slurm_local.sh stop "$tmp/slurm" || true
  if [ "$ok" = 1 ]; then rm -rf "$tmp"; else echo "left for inspection: $tmp"; fi
}
trap cleanup EXIT
fail() {
  echo "FAILED: $*"
  for f in "$tmp"/study/logs/*.log "$tmp"/slurm/log/slurmctld.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
  done
  exit 1
}

start_rc=0
scripts/slurm_local.sh start "$tmp/slurm" || start_rc=$?
[ "$start_rc" = 0 ] || { [ "$start_rc" = 77 ] && exit 77; fail "the local Slurm did not start"; }
# shellcheck source=/dev/null
. "$tmp/slurm/env.sh"

study=(--compare graphs/default.yaml graphs/ipa2013.yaml --synthetic --floors office,kitchen
       --groups paper2 --frames 4 --thresholds 0.1,0.15 --no-plots --no-pictures)

"$exe" eval "${study[@]}" --out "$tmp/one" > "$tmp/one.log" 2>&1 || { cat "$tmp/one.log"; fail "one process"; }

# A dirtflow whose shard 2 fails once, as a node that dies would.
cat > "$tmp/dirtflow-flaky" <<EOF
#!/bin/bash
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ -e "$tmp/fail-once" ]; then
  rm -f "$tmp/fail-once"
  echo "shard 2: failing on purpose" >&2
  exit 3
fi
exec "$exe" "\$@"
EOF
chmod +x "$tmp/dirtflow-flaky"
touch "$tmp/fail-once"

rc=0
scripts/eval_slurm.sh submit --study "$tmp/study" --shards 2 --dirtflow "$tmp/dirtflow-flaky" \
  --wait -- "${study[@]}" > "$tmp/submit.log" 2>&1 || rc=$?
cat "$tmp/submit.log"
[ "$rc" = 1 ] || fail "submit --wait exited $rc, expected 1 (shard 2 failed)"
grep -q "shard(s) without a result: 2 (of 2); the merge did not run" "$tmp/submit.log" || fail "shard 2 not named"
grep -q "shard 2: failing on purpose" "$tmp/submit.log" || fail "shard 2's log not shown"
[ -f "$tmp/study/shard-1/eval_shard.json" ] || fail "shard 1 has no result"
[ ! -e "$tmp/study/merged" ] || fail "the merge ran although shard 2 failed"

scripts/eval_slurm.sh resubmit --study "$tmp/study" --wait > "$tmp/resubmit.log" 2>&1 || { cat "$tmp/resubmit.log"; fail "resubmit"; }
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
