#!/usr/bin/env bash
# Feature extraction as a Slurm job array, then training and evaluation from
# the cache (docs/cluster.md):
#
#   tools/slurm/submit.sh SOURCE OUT_DIR [--shards N] [--representation NAME]
#       [--cpus-per-task C] [--partition P] [--time T] [--wait]
#       [--options "ADHUC OPTIONS"] [--train-options "TRAIN OPTIONS"]
#       [--cache DIR] [--features-only]
#
# Submits an array of N tasks (features.sbatch: `adhuc features SOURCE
# --shard I/N` into OUT_DIR/cache) and a job that starts when every task has
# succeeded (train.sbatch: OUT_DIR/model.json and OUT_DIR/eval.json). --options
# go to every adhuc command (e.g. "--frames 300 --sequences 12"; words
# without spaces, split on blanks), the same
# for each so that train finds the cache it expects; --train-options to train
# only (e.g. "--words 1000"). --cache DIR: the cache folder (default
# OUT_DIR/cache; e.g. a `compare --features` folder's DIR/NAME);
# --features-only: the array alone, no training job. Prints the job ids;
# --wait waits for them and
# fails if either did. SOURCE must be readable at the same path on every
# node, and OUT_DIR on a shared file system. ADHUC_BIN names the adhuc
# program (default: the one beside this script's build/, else `adhuc` on PATH).
set -euo pipefail

usage() {
  sed -n '2,22p' "$0" >&2
  exit 64
}
[ $# -ge 2 ] || usage
source_spec=$1
out=$2
shift 2
shards=4 representation=adhuc cpus=1 wait=0 options="" train_options="" cache="" train_job=1
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=$2; shift 2 ;;
    --representation) representation=$2; shift 2 ;;
    --cpus-per-task) cpus=$2; shift 2 ;;
    --partition) extra+=(--partition "$2"); shift 2 ;;
    --time) extra+=(--time "$2"); shift 2 ;;
    --options) options=$2; shift 2 ;;
    --train-options) train_options=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --cache) cache=$2; shift 2 ;;
    --features-only) train_job=0; shift ;;
    *) echo "submit.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: --shards needs a positive number" >&2; exit 64; }

here=$(cd "$(dirname "$0")" && pwd)
if [ -z "${ADHUC_BIN:-}" ]; then
  if [ -x "$here/../../build/bin/adhuc" ]; then
    ADHUC_BIN=$(realpath "$here/../../build/bin/adhuc")
  else
    ADHUC_BIN=$(command -v adhuc) || { echo "submit.sh: no adhuc program; set ADHUC_BIN" >&2; exit 69; }
  fi
fi
mkdir -p "$out/logs"
out=$(realpath "$out")
cache=$(realpath -m "${cache:-$out/cache}")
case "$source_spec" in
  sim:* | bag:* | openni2*) ;;
  *) source_spec=$(realpath "$source_spec") ;;
esac

export ADHUC_BIN ADHUC_SOURCE="$source_spec" ADHUC_CACHE="$cache" \
  ADHUC_REPRESENTATION="$representation" ADHUC_OPTIONS="$options" \
  ADHUC_TRAIN_OPTIONS="$train_options" ADHUC_MODEL="$out/model.json" ADHUC_EVAL="$out/eval.json" \
  ADHUC_SHARDS="$shards"
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --cpus-per-task="$cpus" \
  "${extra[@]}" --output="$out/logs/features-%A_%a.log" "$here/features.sbatch")
array=${array%%;*}
if ((train_job)); then
  train=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --cpus-per-task="$cpus" "${extra[@]}" --output="$out/logs/train-%j.log" "$here/train.sbatch")
  train=${train%%;*}
  echo "features array $array ($shards tasks) into $cache, train and eval $train; logs in $out/logs"
else
  train=""
  echo "features array $array ($shards tasks) into $cache; logs in $out/logs"
fi
[ "$wait" = 1 ] || exit 0

# Both jobs leave the queue when done; their end states come from scontrol
# while the controller remembers them (MinJobAge, 300 s by default).
state() { { scontrol -o show job "$1" 2>/dev/null || true; } | { grep -o 'JobState=[A-Z_]*' || true; } | sort -u | tr '\n' ' '; }
jobs=$array${train:+,$train}
while [ -n "$(squeue -h -j "$jobs" -o %i 2>/dev/null || true)" ]; do sleep 2; done
s_array=$(state "$array")
s_train=""
[ -z "$train" ] || s_train=$(state "$train")
echo "features: ${s_array:-gone}${train:+; train and eval: ${s_train:-gone}}"
if [ "$(echo "$s_array $s_train" | tr ' ' '\n' | grep -v '^$' | sort -u)" != "JobState=COMPLETED" ]; then
  echo "submit.sh: a job did not complete; its log is in $out/logs" >&2
  tail -n 20 "$out"/logs/*.log >&2 || true
  exit 1
fi
