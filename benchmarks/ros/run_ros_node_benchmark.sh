#!/usr/bin/env bash
# Runs ros_node_benchmark against a real node: roscore on a free loopback port,
# `dirtflow ros GRAPH --threads THREADS`, the benchmark, then Ctrl-C to the node, whose last log
# line has its own count of drops and its stamp -> detections latency. Everything started here
# is ended by the EXIT trap.
#
#   benchmarks/ros/run_ros_node_benchmark.sh [BUILD_DIR] [GRAPH] [THREADS] [NODE_ARGS...]
#
# NODE_ARGS go to the node as they are, e.g. `_waiting_frames:=4` for a private parameter.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$here/build} graph=${2:-$here/graphs/default.yaml} threads=${3:-2}
work=$(mktemp -d "${TMPDIR:-/tmp}/dirtflow_ros_bench.XXXXXX")
groups=()
cleanup() {
  local rc=$? pid
  trap - EXIT INT TERM
  for pid in "${groups[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  sleep 2
  for pid in "${groups[@]}"; do kill -KILL -- "-$pid" 2>/dev/null || true; done
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros_home ROS_LOG_DIR=$work/log
setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
groups+=($!)
for i in $(seq 300); do rosparam get /rosdistro >/dev/null 2>&1 && break; sleep 0.1; done
setsid "$build/bin/dirtflow" ros "$graph" --threads "$threads" --out "$work/out" "${@:4}" >"$work/node.log" 2>&1 &
node=$!
groups+=($node)
# BENCHMARK_FILTER (a regex of benchmark names) runs only some cases, e.g. 'publisher_queue:10'.
"$build/bin/ros_node_benchmark" --benchmark_counters_tabular=true \
  ${BENCHMARK_FILTER:+"--benchmark_filter=$BENCHMARK_FILTER"}
kill -INT "$node"
for i in $(seq 300); do kill -0 "$node" 2>/dev/null || break; sleep 0.1; done
grep "cloud stamp -> detections published" "$work/node.log" || tail -n 20 "$work/node.log"
