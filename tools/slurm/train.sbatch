#!/usr/bin/env bash
# Training and evaluation from a finished feature cache (docs/cluster.md):
# `adhuc train SOURCE --features CACHE -o MODEL`, then `adhuc eval` of that
# model on the test split from the same cache. Submitted by
# tools/slurm/submit.sh after the array (--dependency=afterok), which sets:
#   ADHUC_BIN ADHUC_SOURCE ADHUC_CACHE ADHUC_REPRESENTATION ADHUC_OPTIONS
#   ADHUC_MODEL ADHUC_EVAL ADHUC_TRAIN_OPTIONS
#SBATCH --job-name=adhuc-train
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${ADHUC_BIN:?}" "${ADHUC_SOURCE:?}" "${ADHUC_CACHE:?}" "${ADHUC_MODEL:?}" "${ADHUC_EVAL:?}"
export POCL_MAX_PTHREAD_COUNT=${POCL_MAX_PTHREAD_COUNT:-${SLURM_CPUS_PER_TASK:-1}}
# shellcheck disable=SC2086 # the option variables are lists of words
"$ADHUC_BIN" train "$ADHUC_SOURCE" --representation "$ADHUC_REPRESENTATION" \
  --features "$ADHUC_CACHE" --workers "${SLURM_CPUS_PER_TASK:-1}" -o "$ADHUC_MODEL" \
  ${ADHUC_OPTIONS:-} ${ADHUC_TRAIN_OPTIONS:-}
# shellcheck disable=SC2086
"$ADHUC_BIN" eval "$ADHUC_SOURCE" --model "$ADHUC_MODEL" --features "$ADHUC_CACHE" \
  --workers "${SLURM_CPUS_PER_TASK:-1}" --json "$ADHUC_EVAL" ${ADHUC_OPTIONS:-}
