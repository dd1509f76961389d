#!/usr/bin/env bash
# A real one-node Slurm cluster on loopback (tools/slurm/cluster.sh) runs the
# documented job array (tools/slurm/submit.sh) over real UTD-MHAD clips:
# feature extraction in 3 shards, then training and evaluation from the
# cache. The model must equal, byte for byte, the one `adhuc train` makes in
# one process without a cache; a rerun of a shard extracts nothing, and one
# whose file was lost extracts only that.
#   check_job_array.sh ADHUC_BIN SOURCE_TREE SHARED_DATA
set -euo pipefail
adhuc=$1 tree=$2 data=$3
for t in slurmctld slurmd munged mungekey sbatch sinfo scontrol squeue scancel python3; do
  command -v "$t" >/dev/null || { echo "SKIP: $t is missing (tools/setup.sh installs slurm-wlm, munge)"; exit 77; }
done
[ -d "$data/utd-mhad-a1-a13/Depth" ] || { echo "SKIP: $data/utd-mhad-a1-a13 is absent"; exit 77; }

work=$(mktemp -d /tmp/adhuc-slurm.XXXXXX)
cleanup() {
  "$tree/tools/slurm/cluster.sh" stop "$work/cluster" || true
  rm -rf "$work"
}
trap cleanup EXIT

mkdir "$work/clips"
for a in 1 2 3; do for s in 1 2; do for t in 1 2; do
  ln -s "$data/utd-mhad-a1-a13/Depth/a${a}_s${s}_t${t}_depth.mat" "$work/clips/"
done; done; done
"$adhuc" import utd-mhad "$work/clips" "$work/utd" --train-subjects 1 --test-subjects 2 \
  2>"$work/import.log" || { cat "$work/import.log"; exit 1; }

options="--words 16 --samples 500 --name slurm-check"
# shellcheck disable=SC2086
"$adhuc" train "$work/utd" $options -o "$work/direct.json" 2>"$work/direct.log" ||
  { cat "$work/direct.log"; exit 1; }

SLURM_CONF=$("$tree/tools/slurm/cluster.sh" start "$work/cluster" 2)
export SLURM_CONF
echo "cluster up: $(sinfo -h -o '%P %D %T %c CPUs')"
ADHUC_BIN=$adhuc "$tree/tools/slurm/submit.sh" "$work/utd" "$work/run" --shards 3 \
  --train-options "$options" --wait

fail() { echo "FAIL: $*"; tail -n 40 "$work"/run/logs/*.log; exit 1; }
cmp "$work/direct.json" "$work/run/model.json" || fail "the model from the cache differs from the one-process model"
files=$(find "$work/run/cache" -name '*.features' | wc -l)
[ "$files" = 12 ] || fail "$files cache files, expected one per sequence (12)"
for i in 0 1 2; do
  grep -q "features: 4 sequences extracted, 0 already in the cache" "$work"/run/logs/features-*_$i.log ||
    fail "shard $i did not extract its 4 sequences"
done
grep -q '"overall"' "$work/run/eval.json" || fail "no evaluation written"
# Training read every training sequence from the cache, extracting none.
grep -q "train: 6 sequences read from the feature cache .*, 0 extracted into it" \
  "$work"/run/logs/train-*.log || fail "train did not read its 6 sequences from the cache"

# The array alone into a cache folder of one's choosing (as a compare's DIR/NAME).
ADHUC_BIN=$adhuc "$tree/tools/slurm/submit.sh" "$work/utd" "$work/run2" --shards 2 \
  --cache "$work/table/adhuc" --features-only --wait
files=$(find "$work/table/adhuc" -name '*.features' | wc -l)
[ "$files" = 12 ] || fail "--features-only --cache: $files cache files, expected 12"
[ ! -e "$work/run2/model.json" ] || fail "--features-only trained a model"

# Rerun a shard: nothing to do. Lose one file: only that one again.
"$adhuc" features "$work/utd" --representation adhuc --out "$work/run/cache" --shard 1/3 \
  2>"$work/rerun.log"
grep -q "0 sequences extracted, 4 already in the cache" "$work/rerun.log" || { cat "$work/rerun.log"; fail "a rerun extracted again"; }
rm "$(find "$work/run/cache" -name '*.features' | sort | head -1)"
"$adhuc" features "$work/utd" --representation adhuc --out "$work/run/cache" 2>"$work/resume.log"
grep -q "1 sequences extracted, 11 already in the cache" "$work/resume.log" || { cat "$work/resume.log"; fail "a resume did not extract only the lost file"; }
echo "PASS: 3-shard job array on Slurm gave the one-process model byte for byte"
