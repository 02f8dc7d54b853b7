#!/bin/bash
# A throw-away single-node Slurm on this machine, for trying scripts/eval_slurm.sh without a
# cluster and for its test (tests/integration/eval_slurm_test.sh). Everything lives in one
# folder: its own munge key, socket and pid file, slurm.conf on private ports, the state and
# the logs; nothing under /etc is read or changed.
#
#   scripts/slurm_local.sh start DIR   # starts munged, slurmctld and slurmd; prints the env line
#   . DIR/env.sh                       # SLURM_CONF for sbatch, squeue, scontrol, scancel
#   scripts/slurm_local.sh stop DIR    # stops the three daemons it started (by their pids)
#
# Needs Debian's slurm-wlm and munge (apt-get install -y slurm-wlm munge) and root: slurmd
# starts jobs as their user, slurmctld runs as SlurmUser=root here. Settings that work in a
# container: proctrack/linuxproc and task/none (no cgroups), select/cons_tres, no accounting;
# the scheduler looks at pending jobs every second, so a job whose dependency was just met
# starts at once. Exit status: 0 started (or stopped), 1 a daemon did not come up (its log is
# printed), 77 slurm or munge not installed or not root (the test skips then). `stop` also
# cancels the jobs still queued or running and ends what they left behind.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
dir=$(realpath -m "$2")

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

kill_and_wait() {  # kill_and_wait PID: SIGTERM, up to 5 s, then SIGKILL
  local pid=$1
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}

stop() {
  # The jobs first, while slurmctld can still cancel them; then the daemons by their pid files.
  if [ -s "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --quiet --user="$(id -un)" 2>/dev/null || true
  fi
  for d in slurmd slurmctld munged; do
    local pidfile="$dir/$d.pid"
    [ -s "$pidfile" ] || continue
    kill_and_wait "$(cat "$pidfile")"
    rm -f "$pidfile"
  done
  # What the jobs ran, if a job step outlived its killed slurmd: processes whose environment
  # names this instance's slurm.conf and that are a job step (slurmstepd) or a job's process
  # (SLURM_JOB_ID), never this script or its callers.
  local ancestors=" " p=$$ env pid
  while [ "$p" -gt 1 ] 2>/dev/null; do
    ancestors+="$p "
    p=$(awk '/^PPid:/ { print $2 }' "/proc/$p/status" 2>/dev/null || echo 0)
  done
  for env in $(grep -lzxF "SLURM_CONF=$dir/slurm.conf" /proc/[0-9]*/environ 2>/dev/null || true); do
    pid=${env#/proc/}
    pid=${pid%/environ}
    [[ "$ancestors" != *" $pid "* ]] || continue
    if grep -qz '^SLURM_JOB_ID=' "$env" 2>/dev/null ||
       [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = slurmstepd ]; then
      kill_and_wait "$pid"
    fi
  done
}

case "$cmd" in
  stop) stop; exit 0 ;;
  start) ;;
  *) usage ;;
esac

for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
  if ! command -v "$tool" >/dev/null; then
    echo "$0: $tool not found: install Debian's slurm-wlm and munge (apt-get install -y slurm-wlm munge)" >&2
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "$0: slurmd must run as root to start jobs; run as root" >&2
  exit 77
fi

mkdir -p "$dir"/{state,spool,log}
chmod 700 "$dir"
trap 'stop' ERR

# munge: its own key, socket, pid and seed files.
[ -s "$dir/munge.key" ] || mungekey --create --keyfile="$dir/munge.key" --bits=1024
chmod 600 "$dir/munge.key"
munged --socket="$dir/munge.sock" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
  --log-file="$dir/log/munged.log" --seed-file="$dir/munge.seed" --force 2>>"$dir/log/munged.log"

node=$(hostname -s)
cpus=$(nproc)
ctld_port=$(free_port)
slurmd_port=$(free_port)
: > "$dir/plugstack.conf"
cat > "$dir/slurm.conf" <<EOF
# Written by scripts/slurm_local.sh: one node, this machine, private ports.
ClusterName=dirtflow-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
echo "export SLURM_CONF='$dir/slurm.conf'" > "$dir/env.sh"
export SLURM_CONF="$dir/slurm.conf"

slurmctld -f "$dir/slurm.conf" -i 2>>"$dir/log/slurmctld.log"
slurmd -f "$dir/slurm.conf" -N "$node" 2>>"$dir/log/slurmd.log"

# Up when the node is idle.
for _ in $(seq 100); do
  state=$(sinfo -h -n "$node" -o %t 2>/dev/null || true)
  if [ "$state" = "idle" ]; then
    echo "local Slurm up in $dir (node $node, $cpus CPUs, slurmctld port $ctld_port): . $dir/env.sh"
    trap - ERR
    exit 0
  fi
  sleep 0.2
done
echo "$0: the node did not become idle (state '${state:-none}'); logs:" >&2
tail -n 20 "$dir"/log/*.log >&2 || true
stop
exit 1
