#!/usr/bin/env bash
# The ROS node end to end, over a real ROS master on loopback:
#   1. make_scene_bag writes a synthetic scene as a bag (the project's bag writer);
#   2. `dirtflow run graphs/default.yaml --input` that bag: the reference map;
#   3. roscore on a free port, `dirtflow ros graphs/default.yaml`;
#      a second node reading depth + colour + camera info (_input:=images), and a third in
#      given grid cells with an exclusion mask;
#   4. ros_node_client_test plays the bag with rosbag play and asserts over ROS (topics,
#      services, /diagnostics) - see that file;
#   5. a problem is logged once however often it happens; Ctrl-C ends the node cleanly and its
#      sinks write the map.
# Every process started here runs in its own process group and is ended by the EXIT trap,
# whatever happens; every wait is bounded.
#
#   ros_node_test.sh DIRTFLOW MAKE_SCENE_BAG CLIENT SOURCE_DIR
set -euo pipefail
dirtflow=$1 make_bag=$2 client=$3 src=$4
frames=${DIRTFLOW_ROS_TEST_FRAMES:-48}

work=$(mktemp -d "${TMPDIR:-/tmp}/dirtflow_ros_test.XXXXXX")
groups=()
cleanup() {
  local rc=$? pid i alive
  trap - EXIT INT TERM
  for pid in "${groups[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  for i in $(seq 50); do
    alive=0
    for pid in "${groups[@]}"; do kill -0 -- "-$pid" 2>/dev/null && alive=1; done
    ((alive)) || break
    sleep 0.1
  done
  for pid in "${groups[@]}"; do kill -KILL -- "-$pid" 2>/dev/null || true; done
  if ((rc != 0)); then
    echo "--- node log (last 60 lines)"; tail -n 60 "$work/node.log" 2>/dev/null || true
    echo "--- roscore log (last 20 lines)"; tail -n 20 "$work/roscore.log" 2>/dev/null || true
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Starts "$@" in a new process group (setsid execs it: its pid is the group's id).
start_group() {
  local log=$1
  shift
  setsid "$@" >"$log" 2>&1 &
  groups+=($!)
}

# Waits at most $1 seconds for the command after it to succeed.
wait_for() {
  local seconds=$1 i
  shift
  for ((i = 0; i < seconds * 10; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  return 1
}

echo "== bag of $frames frames, and dirtflow run's map of it"
"$make_bag" "$work/scene.bag" "$frames" 30
DIRTFLOW_LOG_LEVEL=warn "$dirtflow" run "$src/graphs/default.yaml" --input "$work/scene.bag" \
  --out "$work/reference" --threads 2 --quiet

port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros_home
export ROS_LOG_DIR=$work/ros_log
unset ROS_HOSTNAME
echo "== roscore on $ROS_MASTER_URI"
start_group "$work/roscore.log" roscore -p "$port"
wait_for 30 rosparam get /rosdistro || { echo "roscore did not come up in 30 s"; exit 1; }

echo "== a private parameter out of its range is refused by name (exit 2)"
bad_rc=0
timeout -k 5 60 "$dirtflow" ros "$src/graphs/default.yaml" --out "$work/bad_out" \
  __name:=dirtflow_bad _waiting_frames:=0 >"$work/bad_node.log" 2>&1 || bad_rc=$?
((bad_rc == 2)) || { echo "~waiting_frames 0: expected exit 2, got $bad_rc"; cat "$work/bad_node.log"; exit 1; }
grep -q "~waiting_frames" "$work/bad_node.log" ||
  { echo "~waiting_frames 0: the message does not name it"; cat "$work/bad_node.log"; exit 1; }

bad_rc=0
timeout -k 5 60 "$dirtflow" ros "$src/graphs/default.yaml" --out "$work/bad_out" \
  __name:=dirtflow_bad_nice _processing_nice:=-1 >"$work/bad_node.log" 2>&1 || bad_rc=$?
((bad_rc == 2)) || { echo "~processing_nice -1: expected exit 2, got $bad_rc"; cat "$work/bad_node.log"; exit 1; }
grep -q "~processing_nice" "$work/bad_node.log" ||
  { echo "~processing_nice -1: the message does not name it"; cat "$work/bad_node.log"; exit 1; }

echo "== a --set for the source goes to ros_topic and is checked there (exit 2, named)"
bad_rc=0
timeout -k 5 60 "$dirtflow" ros "$src/graphs/default.yaml" --out "$work/bad_out" \
  --set source.receive_queue=0 __name:=dirtflow_bad >"$work/bad_set.log" 2>&1 || bad_rc=$?
((bad_rc == 2)) || { echo "--set source.receive_queue=0: expected exit 2, got $bad_rc"; cat "$work/bad_set.log"; exit 1; }
# ros_topic's own range: the graph file's source (synthetic) has no such parameter at all.
grep -F -- "--set 'source.receive_queue=0'" "$work/bad_set.log" | grep -qF "below the minimum 1" ||
  { echo "--set source.receive_queue=0: not refused by ros_topic's range, by name"; cat "$work/bad_set.log"; exit 1; }

echo "== dirtflow ros graphs/default.yaml"
start_group "$work/node.log" "$dirtflow" ros "$src/graphs/default.yaml" --threads 2 --out "$work/node_out"
node=${groups[-1]}
# Another node in the cells of a given grid, with a map_server exclusion mask occupied (black)
# where x < 1.8 m (across the observed floor): 100 x 120 cells of 5 cm from (-1, -3), the
# mask's first 56 columns black.
/usr/bin/python3 - "$work/mask.pgm" <<'PY'
import sys
width, height = 100, 120
row = bytes([0] * 56 + [254] * (width - 56))
with open(sys.argv[1], "wb") as f:
    f.write(b"P5\n%d %d\n255\n" % (width, height) + row * height)
PY
printf 'image: mask.pgm\nresolution: 0.05\norigin: [-1.0, -3.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' \
  >"$work/mask.yaml"
rosparam set /dirtflow_aligned/grid_origin "[-1.0, -3.0]"
rosparam set /dirtflow_aligned/grid_size "[100, 120]"
rosparam set /dirtflow_aligned/grid_resolution 0.05
rosparam set /dirtflow_aligned/exclusion_mask "$work/mask.yaml"
# Nodes lock their memory by default (~lock_memory); this one's is checked below, and the
# images node runs with the lock off.
start_group "$work/aligned_node.log" "$dirtflow" ros "$src/graphs/default.yaml" --threads 1 \
  --out "$work/aligned_out" __name:=dirtflow_aligned
aligned=${groups[-1]}
start_group "$work/images_node.log" "$dirtflow" ros "$src/graphs/default.yaml" --threads 1 \
  --out "$work/images_out" __name:=dirtflow_images _input:=images _lock_memory:=false
images=${groups[-1]}

echo "== the client's assertions"
DIRTFLOW_TEST_BAG=$work/scene.bag DIRTFLOW_TEST_FRAMES=$frames DIRTFLOW_TEST_REFERENCE=$work/reference \
  DIRTFLOW_TEST_NODE=/dirtflow DIRTFLOW_TEST_IMAGES_NODE=/dirtflow_images \
  DIRTFLOW_TEST_ALIGNED_NODE=/dirtflow_aligned start_group "$work/client.log" timeout -k 5 120 "$client"
client_rc=0
wait "${groups[-1]}" || client_rc=$?
cat "$work/client.log"
((client_rc == 0)) || { echo "client failed with $client_rc"; exit 1; }

echo "== ~lock_memory: by default the node's memory is locked (root), or it says why not"
images_locked_kb=$(awk '/^VmLck/ {print $2}' "/proc/$images/status")
((images_locked_kb == 0)) || { echo "_lock_memory:=false: $images_locked_kb kB locked"; exit 1; }
if grep -q "memory locked" "$work/images_node.log"; then
  echo "_lock_memory:=false: the images node says it locked its memory"
  exit 1
fi
if [ "$(id -u)" = 0 ]; then
  grep -q "memory locked" "$work/aligned_node.log" ||
    { echo "~lock_memory as root: no 'memory locked' in the log"; cat "$work/aligned_node.log"; exit 1; }
  locked_kb=$(awk '/^VmLck/ {print $2}' "/proc/$aligned/status")
  resident_kb=$(awk '/^VmRSS/ {print $2}' "/proc/$aligned/status")
  ((locked_kb > 0 && 2 * locked_kb >= resident_kb)) ||
    { echo "~lock_memory: $locked_kb kB locked of $resident_kb kB resident"; exit 1; }
else
  grep -Eq "memory locked|~lock_memory: (not locked|mlockall failed)" "$work/aligned_node.log" ||
    { echo "~lock_memory: the log says neither that it locked nor why not"; exit 1; }
fi

echo "== a problem is logged once, however often it happens"
count=$(grep -c "lacks the 'rgb' field" "$work/node.log" || true)
[ "$count" = 1 ] || { echo "expected the missing-rgb reason logged once, found $count lines"; exit 1; }

echo "== Ctrl-C: the node drains, writes the map and exits 0"
kill -INT "$node"
wait_for 30 bash -c "! kill -0 $node" || { echo "the node did not exit within 30 s of SIGINT"; exit 1; }
node_rc=0
wait "$node" || node_rc=$?
((node_rc == 0)) || { echo "the node exited with $node_rc"; exit 1; }
[ -s "$work/node_out/dirt_map.pgm" ] || { echo "no dirt_map.pgm written at shutdown"; exit 1; }
grep -q "cloud stamp -> detections published" "$work/node.log" || { echo "no summary line"; exit 1; }
grep "cloud stamp -> detections published" "$work/node.log"
echo "== passed"
