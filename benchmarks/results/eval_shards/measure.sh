#!/bin/bash
# Wall time of one eval study run as one process (--jobs = cores) and as 2 shards on a local
# single-node Slurm (scripts/eval_slurm.sh, from submit to the merged report), alternated
# ROUNDS times; checks each merged report equals the one process's. Run from the repository
# root as root, with slurm-wlm and munge installed:
#   benchmarks/results/eval_shards/measure.sh [ROUNDS] > benchmarks/results/eval_shards/measure.log
set -euo pipefail
rounds=${1:-2}
exe=$PWD/build/bin/dirtflow
tmp=$(mktemp -d /tmp/dirtflow_eval_shards.XXXXXX)
trap 'scripts/slurm_local.sh stop "$tmp/slurm"; rm -rf "$tmp"' EXIT
study=(--compare graphs/default.yaml graphs/ipa2013.yaml --sweep lines.thickness_px=7,13
       --synthetic --floors office,kitchen --groups paper2,fuzz,food,leaves,clean --frames 10
       --no-plots --no-pictures)
echo "study: dirtflow eval ${study[*]}"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
scripts/slurm_local.sh start "$tmp/slurm" > /dev/null
. "$tmp/slurm/env.sh"
for r in $(seq "$rounds"); do
  echo "round $r: load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  t0=$(date +%s.%N)
  "$exe" eval "${study[@]}" --out "$tmp/one-$r" > "$tmp/one-$r.log" 2>&1
  t1=$(date +%s.%N)
  echo "  one process (--jobs $(nproc)): $(echo "$t1 - $t0" | bc) s"
  t0=$(date +%s.%N)
  scripts/eval_slurm.sh submit --study "$tmp/slurm-$r" --shards 2 --wait -- "${study[@]}" > "$tmp/slurm-$r.log" 2>&1
  t1=$(date +%s.%N)
  echo "  2 shards on Slurm + merge: $(echo "$t1 - $t0" | bc) s"
  for k in 1 2; do
    echo "    shard $k: $(grep -h 'scene runs in' "$tmp"/slurm-$r/logs/shard-$k.*.log)"
  done
  echo "    merge job: $(grep -h 'merged' "$tmp"/slurm-$r/logs/merge.*.log | tail -n 1)"
  for f in summary.md curves.csv objects.csv scenes.csv items.csv eval.json; do
    cmp -s "$tmp/one-$r/$f" "$tmp/slurm-$r/merged/$f" || { echo "  $f DIFFERS"; exit 1; }
  done
  echo "  merged reports byte-identical to the one process's"
done
