#!/usr/bin/env bash
# How feature extraction scales over shards on a Slurm cluster (docs/cluster.md):
#
#   tools/slurm/scaling.sh SOURCE "SHARD COUNTS" [adhuc options...]
#   e.g. tools/slurm/scaling.sh sim:benchmark "1 2 4" --sequences 6 --frames 300
#
# For each count N: a fresh cache, `sbatch --array=0-(N-1)` of features.sbatch
# (one CPU a task), and the wall time from submission until the last task has
# ended, with the cache's files checked. Uses the cluster SLURM_CONF names, or
# starts a one-node cluster on loopback (tools/slurm/cluster.sh) for the run.
# Prints a Markdown table. ADHUC_BIN as for submit.sh.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,12p' "$0" >&2; exit 64; }
source_spec=$1 counts=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
ADHUC_BIN=${ADHUC_BIN:-$(realpath "$here/../../build/bin/adhuc")}
work=$(mktemp -d /tmp/adhuc-scaling.XXXXXX)
started_cluster=0
cleanup() {
  ((started_cluster)) && "$here/cluster.sh" stop "$work/cluster"
  rm -rf "$work"
}
trap cleanup EXIT
if [ -z "${SLURM_CONF:-}" ]; then
  SLURM_CONF=$("$here/cluster.sh" start "$work/cluster")
  started_cluster=1
fi
export SLURM_CONF ADHUC_BIN ADHUC_SOURCE="$source_spec" ADHUC_REPRESENTATION=adhuc \
  ADHUC_OPTIONS="$*"
cpus=$(sinfo -h -o %C | awk -F/ '{print $4}')
echo "| shards | wall (s) | speed-up over 1 | sequences | frames |"
echo "|---|---|---|---|---|"
first=""
for n in $counts; do
  export ADHUC_CACHE="$work/cache-$n" ADHUC_SHARDS="$n"
  mkdir -p "$work/logs-$n"
  t0=$(date +%s.%N)
  job=$(sbatch --parsable --export=ALL --array="0-$((n - 1))" --cpus-per-task=1 \
    --output="$work/logs-$n/%a.log" "$here/features.sbatch")
  job=${job%%;*}
  while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null || true)" ]; do sleep 0.5; done
  t1=$(date +%s.%N)
  states=$({ scontrol -o show job "$job" 2>/dev/null || true; } | { grep -o 'JobState=[A-Z_]*' || true; } | sort -u)
  if [ "$states" != "JobState=COMPLETED" ]; then
    echo "scaling.sh: the $n-shard array ended ${states:-unseen by the controller}:" >&2
    tail -n 20 "$work/logs-$n"/*.log >&2
    exit 1
  fi
  frames=$(grep -ho '[0-9]* frames;' "$work/logs-$n"/*.log | awk '{s += $1} END {print s}')
  seqs=$(find "$ADHUC_CACHE" -name '*.features' | wc -l)
  wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')
  [ -n "$first" ] || first=$wall
  awk -v n="$n" -v w="$wall" -v f="$first" -v s="$seqs" -v fr="$frames" \
    'BEGIN {printf "| %d | %.1f | %.2f | %d | %d |\n", n, w, f / w, s, fr}'
done
echo
echo "$cpus CPUs in the cluster, one per task; $(nproc) cores on this machine ($(lscpu | sed -n 's/^Model name: *//p'))"
