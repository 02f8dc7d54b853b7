#!/usr/bin/env bash
# `dirtflow eval` of two graphs on 8 synthetic scenes, two scenes at a time (--jobs 2): two
# GraphRunners in one process side by side, the case that crashed in 2 of 7 runs (the likely
# cause, runners changing OpenCV's process-wide thread count behind each other's backs, is
# guarded in core/src/runner.cpp). Run under ThreadSanitizer (label `tsan`): any report makes
# dirtflow exit 66. 8 scenes keep one run to minutes under TSan (20 took 21 minutes) and still
# start and end 8 runner pairs side by side; `ctest -R tsan_eval_jobs2 --repeat until-fail:10`
# runs it ten times.
#   eval_jobs2.sh DIRTFLOW_EXE SOURCE_DIR WORK_DIR
set -euo pipefail
exe=$1 source_dir=$2 work=$3
out=$work/out
rm -rf "$work"
mkdir -p "$work"
cd "$source_dir"
# 2 floors x 4 dirt groups = 8 scenes of 2 frames each, 2 graphs: 16 scene runs.
set +e
"$exe" eval --compare graphs/ipa2013.yaml graphs/default.yaml --synthetic --floors carpet,kitchen \
  --groups clean,food,paper1,stones --frames 2 --jobs 2 --threads 2 --no-plots --out "$out" >"$work/log.txt" 2>&1
rc=$?
set -e
cat "$work/log.txt"
if [ "$rc" -ne 0 ]; then
  echo "FAIL: dirtflow eval exited $rc" >&2
  exit 1
fi
grep -q "ThreadSanitizer" "$work/log.txt" && { echo "FAIL: a ThreadSanitizer report" >&2; exit 1; }
for f in eval.json summary.md; do
  [ -s "$out/$f" ] || { echo "FAIL: $out/$f missing" >&2; exit 1; }
done
# Both graphs scored all 8 scenes.
scenes=$(python3 -c 'import json,sys; print(sorted({len(g["scenes"]) for g in json.load(open(sys.argv[1]))}))' "$out/eval.json")
[ "$scenes" = "[8]" ] || { echo "FAIL: scenes per graph in eval.json: $scenes (expected [8])" >&2; exit 1; }
echo "OK: 2 graphs x 8 scenes, no ThreadSanitizer report"
