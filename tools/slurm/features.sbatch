#!/usr/bin/env bash
# One shard of a feature cache (docs/cluster.md): task I of an array of N
# runs `adhuc features SOURCE --shard I/N`, sequences I, I+N, I+2N, ...
# Submitted by tools/slurm/submit.sh, which sets (sbatch --export):
#   ADHUC_BIN ADHUC_SOURCE ADHUC_CACHE ADHUC_REPRESENTATION ADHUC_OPTIONS
#   ADHUC_SHARDS (N; so that tasks resubmitted alone, --array=3,7, keep
#   their share; without it, the array's own task count)
# A task killed (time limit, preemption, node failure) and run again
# extracts only the sequences its shard still lacks.
#SBATCH --job-name=adhuc-features
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-N-1}"
: "${ADHUC_BIN:?}" "${ADHUC_SOURCE:?}" "${ADHUC_CACHE:?}" "${ADHUC_REPRESENTATION:?}"
# PoCL's CPU device would start a thread per core of the node: keep to the
# task's allocation.
export POCL_MAX_PTHREAD_COUNT=${POCL_MAX_PTHREAD_COUNT:-${SLURM_CPUS_PER_TASK:-1}}
# shellcheck disable=SC2086 # ADHUC_OPTIONS is a list of words
exec "$ADHUC_BIN" features "$ADHUC_SOURCE" --representation "$ADHUC_REPRESENTATION" \
  --out "$ADHUC_CACHE" --shard "$SLURM_ARRAY_TASK_ID/${ADHUC_SHARDS:-$SLURM_ARRAY_TASK_COUNT}" \
  --workers "${SLURM_CPUS_PER_TASK:-1}" ${ADHUC_OPTIONS:-}
