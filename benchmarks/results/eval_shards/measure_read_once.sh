#!/bin/bash
# Reading a scene once for all its graph variants vs once per variant: one bz2 bag (a synthetic
# scene written by make_eval_bag), 4 variants (2 graphs x 2 values of a --sweep), ROUNDS rounds
# alternating the two ways, each printing dirtflow eval's own wall time and the time spent in
# the source (decoding the bag); the reports of both ways must be byte-identical.
#
#   benchmarks/results/eval_shards/measure_read_once.sh [ROUNDS] [FRAMES] > read_once.log
#
# From the repository root, after a build in build/.
set -euo pipefail
rounds=${1:-3}
frames=${2:-40}
exe=build/bin/dirtflow
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dirtflow_read_once.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

bag="$tmp/office-paper2.bag"
offset=$(build/bin/make_eval_bag "$bag" "$frames" bz2)
echo "bag: $frames frames of 640 x 480, bz2 chunks, $(du -h "$bag" | cut -f1) ($offset)"
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) before the rounds"
study=(--compare graphs/default.yaml graphs/ipa2013.yaml --sweep lines.thickness_px=7,13
       --input "$bag" --set "source.$offset" --jobs 1 --no-plots --no-pictures --no-maps)
echo "study: dirtflow eval ${study[*]}"
for r in $(seq "$rounds"); do
  for way in separate once; do
    args=()
    [ "$way" = once ] || args=(--separate-reads)
    "$exe" eval "${study[@]}" "${args[@]}" --out "$tmp/$way" > "$tmp/$way.log" 2>&1
    echo "round $r, $way: $(grep -E '^[0-9]+ scene runs in|^frames read from' "$tmp/$way.log" | paste -sd' ' -)"
  done
  for f in summary.md curves.csv objects.csv scenes.csv items.csv eval.json; do
    cmp -s "$tmp/separate/$f" "$tmp/once/$f" || { echo "round $r: $f differs"; exit 1; }
  done
  echo "round $r: the two ways' reports are byte-identical"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
