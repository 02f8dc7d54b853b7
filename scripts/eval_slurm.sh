#!/bin/bash
# Runs a `dirtflow eval` study on a Slurm cluster: the shards as one job array, the merge as a
# job that starts when every shard succeeded (--dependency=afterok), a log per shard, and a
# resubmission of only the shards that failed.
#
#   scripts/eval_slurm.sh submit --study DIR --shards N [--max-parallel M] [--dirtflow EXE]
#                         [--sbatch OPTION]... [--wait] -- EVAL_ARGS...
#   scripts/eval_slurm.sh resubmit --study DIR [--wait]   # only the shards without results
#   scripts/eval_slurm.sh status --study DIR
#   scripts/eval_slurm.sh wait --study DIR                # until the last submission is done
#
# EVAL_ARGS are those of one `dirtflow eval` run of the whole study, less --out and --shard
# (for example: --compare graphs/default.yaml graphs/ipa2013.yaml --sweep lines.votes=60,80
# --input /data/ipa/dirt_database.txt --no-plots). Array task K runs
#   dirtflow eval EVAL_ARGS --shard K/N --jobs <the CPUs Slurm gave it> --threads 1 --out DIR/shard-K
# in the folder `submit` was called from, and the merge job
#   dirtflow eval merge DIR/shard-1 ... DIR/shard-N --out DIR/merged
# so DIR/merged holds what one process would have written. --sbatch passes an option to both
# sbatch calls (--sbatch=--partition=short --sbatch=--time=02:00:00 --sbatch=--cpus-per-task=4).
#
# The study folder: study.env (the command, for resubmission), job.sh (the batch script),
# jobs (every submission: "array <job id> <indices>", "merge <job id>"), shard-K/ (each shard's
# eval_shard.json and map files), logs/shard-K.<array job id>.log (one per attempt),
# logs/merge.<job id>.log, merged/ and merged.rc (the merge's exit status).
#
# A shard has succeeded when DIR/shard-K/eval_shard.json exists: dirtflow writes it atomically
# as its last step, so it never exists half written, whatever the scheduler's accounting says,
# and only when every scene of the shard was counted (a shard with a scene it could not
# evaluate writes eval_shard.incomplete.json instead, names the scene and exits 1).
# When a shard fails (its node died, its time ran out, a bag could not be read), Slurm cancels
# the merge (--kill-on-invalid-dep=yes); `resubmit` then submits an array of only the shards
# without a result and a new merge. `wait` exits 0 when the merge succeeded, 1 when a shard
# failed (naming it and the end of its log) or the merge did.
set -euo pipefail

me=$(basename "$0")
die() { echo "$me: $*" >&2; exit 2; }
usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2; }

[ $# -ge 1 ] || usage
cmd=$1
shift
study="" shards="" max_parallel="" dirtflow="" wait=0
sbatch_opts=() eval_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --study) study=$2; shift 2 ;;
    --study=*) study=${1#*=}; shift ;;
    --shards) shards=$2; shift 2 ;;
    --shards=*) shards=${1#*=}; shift ;;
    --max-parallel) max_parallel=$2; shift 2 ;;
    --max-parallel=*) max_parallel=${1#*=}; shift ;;
    --dirtflow) dirtflow=$2; shift 2 ;;
    --dirtflow=*) dirtflow=${1#*=}; shift ;;
    --sbatch) sbatch_opts+=("$2"); shift 2 ;;
    --sbatch=*) sbatch_opts+=("${1#*=}"); shift ;;
    --wait) wait=1; shift ;;
    -h|--help) usage ;;
    --) shift; eval_args=("$@"); break ;;
    *) die "unknown option '$1' (eval's own options go after --)" ;;
  esac
done
[ -n "$study" ] || die "--study DIR is required"
study=$(realpath -m "$study")

for tool in sbatch squeue; do
  command -v "$tool" >/dev/null || die "$tool not found: this needs a Slurm cluster (or scripts/slurm_local.sh)"
done

# ---- the study's state -------------------------------------------------------------------

load_study() {
  [ -f "$study/study.env" ] || die "$study is not a study folder (no study.env; start one with submit)"
  # shellcheck source=/dev/null
  . "$study/study.env"
}

missing_shards() {  # the shards without a result, one per line
  local k
  for k in $(seq 1 "$N"); do
    [ -f "$study/shard-$k/eval_shard.json" ] || echo "$k"
  done
}

last_job() {  # last_job array|merge: the id of the latest such submission
  awk -v kind="$1" '$1 == kind { id = $2 } END { print id }' "$study/jobs"
}

queued() {  # the jobs (ids) of the latest submission that Slurm still holds
  local ids
  ids=$(awk '{ print $2 }' "$study/jobs" | tail -n 2 | paste -sd, -)
  [ -n "$ids" ] || return 0
  squeue -h -j "$ids" -o '%i %T' 2>/dev/null || true
}

# ---- submission --------------------------------------------------------------------------

submit_array() {  # submit_array INDICES: prints the array job id
  local indices=$1 id
  id=$(sbatch --parsable --job-name=dirtflow-eval-shard \
         --array="$indices${MAX_PARALLEL:+%$MAX_PARALLEL}" \
         --output="$study/logs/shard-%a.%A.log" "${SBATCH_OPTS[@]}" "$study/job.sh" shard)
  id=${id%%;*}
  echo "array $id $indices" >> "$study/jobs"
  echo "$id"
}

submit_merge() {  # submit_merge [ARRAY_ID]: prints the merge job id
  local dep=() id
  [ -z "${1:-}" ] || dep=(--dependency="afterok:$1" --kill-on-invalid-dep=yes)
  rm -f "$study/merged.rc"
  id=$(sbatch --parsable --job-name=dirtflow-eval-merge "${dep[@]}" \
         --output="$study/logs/merge.%j.log" "${SBATCH_OPTS[@]}" "$study/job.sh" merge)
  id=${id%%;*}
  echo "merge $id" >> "$study/jobs"
  echo "$id"
}

write_job_script() {
  # Slurm runs a copy of the batch script from its spool folder, so the study folder is
  # written into it rather than found from $0.
  cat > "$study/job.sh" <<EOF
#!/bin/bash
# Written by scripts/eval_slurm.sh: one shard of the study in $study
# (array task K = SLURM_ARRAY_TASK_ID) with "shard", the merge with "merge".
set -uo pipefail
study=$(printf '%q' "$study")
. "\$study/study.env"
cd "\$WORKDIR" || exit 2
case "\$1" in
  shard)
    k=\$SLURM_ARRAY_TASK_ID
    jobs=()
    # A shard runs as many scenes at a time as Slurm gave it CPUs, one thread each: without
    # CPU binding (task/none) dirtflow would otherwise count every core of the node.
    cpus=\${SLURM_CPUS_PER_TASK:-\${SLURM_CPUS_ON_NODE:-}}
    if [ -n "\$cpus" ] && ! printf '%s\n' "\${EVAL_ARGS[@]}" | grep -qE '^(--jobs|-j|--threads)(=|\$)'; then
      jobs=(--jobs "\$cpus" --threads 1)
    fi
    # An earlier attempt's result must not outlive a failed retry.
    rm -f "\$study/shard-\$k/eval_shard.json"
    echo "shard \$k/\$N on \$(hostname) at \$(date -Is)"
    exec "\$DIRTFLOW" eval "\${EVAL_ARGS[@]}" "\${jobs[@]}" --shard "\$k/\$N" --out "\$study/shard-\$k"
    ;;
  merge)
    dirs=()
    for k in \$(seq 1 "\$N"); do dirs+=("\$study/shard-\$k"); done
    "\$DIRTFLOW" eval merge "\${dirs[@]}" "\${MERGE_ARGS[@]}" --out "\$study/merged"
    rc=\$?
    echo "\$rc" > "\$study/merged.rc"
    exit "\$rc"
    ;;
esac
echo "job.sh: shard or merge" >&2
exit 2
EOF
  chmod +x "$study/job.sh"
}

# ---- waiting -----------------------------------------------------------------------------

do_wait() {
  while [ -n "$(queued)" ]; do sleep 2; done
  local missing
  missing=$(missing_shards | paste -sd' ' -)
  if [ -n "$missing" ]; then
    local array k log
    array=$(last_job array)
    echo "$me: shard(s) without a result: $missing (of $N); the merge did not run" >&2
    for k in $missing; do
      log=$(ls -t "$study/logs/shard-$k".*.log 2>/dev/null | head -n 1 || true)
      if [ -n "$log" ]; then
        echo "--- $log (end):" >&2
        tail -n 5 "$log" >&2
      else
        echo "--- shard $k: no log (it never started: see squeue/sacct for array job $array)" >&2
      fi
    done
    echo "$me: after fixing the cause: $me resubmit --study $study" >&2
    return 1
  fi
  if [ ! -f "$study/merged.rc" ]; then
    echo "$me: every shard has a result but the merge did not run (cancelled?): $me resubmit --study $study" >&2
    return 1
  fi
  local rc
  rc=$(cat "$study/merged.rc")
  if [ "$rc" = 0 ]; then
    echo "$me: merged: $study/merged/summary.md"
  else
    echo "$me: the merge exited $rc: see $(ls -t "$study"/logs/merge.*.log | head -n 1)" >&2
  fi
  return "$rc"
}

# ---- commands ----------------------------------------------------------------------------

case "$cmd" in
  submit)
    [[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "--shards N (a positive number) is required"
    [ -z "$max_parallel" ] || [[ "$max_parallel" =~ ^[1-9][0-9]*$ ]] || die "--max-parallel must be a positive number"
    [ ${#eval_args[@]} -gt 0 ] || die "no eval arguments (give them after --)"
    for a in "${eval_args[@]}"; do
      case "$a" in
        --out|--out=*|-o|--shard|--shard=*) die "give eval's arguments without $a: the script chooses them" ;;
      esac
    done
    [ ! -e "$study/study.env" ] || die "$study already holds a study: use resubmit, or another folder"
    if [ -z "$dirtflow" ]; then
      dirtflow=$(command -v dirtflow || true)
      [ -n "$dirtflow" ] || dirtflow="$(dirname "$(realpath "$0")")/../build/bin/dirtflow"
    fi
    [ -x "$dirtflow" ] || die "no dirtflow executable at $dirtflow (give --dirtflow)"
    mkdir -p "$study/logs"
    merge_args=()
    for a in "${eval_args[@]}"; do [ "$a" != --no-plots ] || merge_args+=(--no-plots); done
    {
      echo "# The study, as scripts/eval_slurm.sh submit was given it."
      echo "N=$shards"
      echo "MAX_PARALLEL=$max_parallel"
      echo "DIRTFLOW=$(printf '%q' "$(realpath "$dirtflow")")"
      echo "WORKDIR=$(printf '%q' "$PWD")"
      declare -p eval_args | sed 's/^declare -a eval_args=/EVAL_ARGS=/'
      declare -p merge_args | sed 's/^declare -a merge_args=/MERGE_ARGS=/'
      declare -p sbatch_opts | sed 's/^declare -a sbatch_opts=/SBATCH_OPTS=/'
    } > "$study/study.env"
    : > "$study/jobs"
    load_study
    write_job_script
    array=$(submit_array "1-$N")
    merge=$(submit_merge "$array")
    echo "$me: $N shard(s) as array job $array, merge as job $merge (after every shard succeeded); logs in $study/logs"
    [ "$wait" = 0 ] || do_wait
    ;;
  resubmit)
    load_study
    busy=$(queued)
    [ -z "$busy" ] || die "the last submission is still queued or running (job state: $(echo "$busy" | paste -sd' ' -)): wait for it or scancel it"
    missing=$(missing_shards | paste -sd, -)
    if [ -n "$missing" ]; then
      array=$(submit_array "$missing")
      merge=$(submit_merge "$array")
      echo "$me: shard(s) $missing again as array job $array, merge as job $merge"
    elif [ "$(cat "$study/merged.rc" 2>/dev/null || true)" = 0 ]; then
      echo "$me: nothing to resubmit: every shard has a result and the merge succeeded"
      exit 0
    else
      merge=$(submit_merge)
      echo "$me: every shard has a result; merge as job $merge"
    fi
    [ "$wait" = 0 ] || do_wait
    ;;
  status)
    load_study
    missing=$(missing_shards | paste -sd' ' -)
    echo "study $study: $N shard(s), without a result: ${missing:-none}"
    echo "submissions:"
    sed 's/^/  /' "$study/jobs"
    busy=$(queued)
    echo "queued or running: ${busy:-nothing}" | paste -sd' ' -
    [ ! -f "$study/merged.rc" ] || echo "merge exit status: $(cat "$study/merged.rc") ($study/merged)"
    ;;
  wait)
    load_study
    do_wait
    ;;
  *) usage ;;
esac
