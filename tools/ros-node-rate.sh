#!/usr/bin/env bash
# Does adhuc_node keep up with a 30 Hz camera? (docs/ros.md)
#   tools/ros-node-rate.sh [BUILD_DIR] [NODE_PARAM:=VALUE ...]
# A real rosmaster on a free loopback port, a simulated Simon Says scene with
# three players written as a bag, played at its recorded rate with a clock
# (rosbag play --clock, /use_sim_time true), one adhuc_node (default
# parameters unless given: ~threads 2, ~queue_size 2) and adhuc_people_stats
# listening; prints the listener's JSON line: published frames/s, frames
# dropped, the node's latency (arrival to publication) and the latency from
# each image's stamp to its result, median and 99th percentile.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
bin=$PWD/$build/bin
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/home ROS_LOG_DIR=$work/log
rosmaster --core -p "$port" >"$work/master.log" 2>&1 & pids+=($!)
"$bin/adhuc" sim --seed 3 --players 3 --rounds 2 --bag "$work/scene.bag" >&2
until rosparam set /use_sim_time true 2>/dev/null; do sleep 0.2; done
"$bin/adhuc_node" _threads:=2 "$@" >"$work/node.log" 2>&1 & pids+=($!)
"$bin/adhuc_people_stats" /adhuc_node/people --idle-s 5 >"$work/stats.json" & stats=$!
until rostopic list 2>/dev/null | grep -q /adhuc_node/people; do sleep 0.2; done
rosbag play -q --clock --hz 1000 --wait-for-subscribers "$work/scene.bag" >"$work/play.log" 2>&1
wait "$stats" || { cat "$work/node.log" >&2; exit 1; }
grep -h "frames received" "$work/node.log" >&2 || true
cat "$work/stats.json"
