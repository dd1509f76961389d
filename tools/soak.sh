#!/usr/bin/env bash
# The soak run (docs/reliability.md "Load"): simulated Simon Says scenes played
# as one live 30 Hz stream through `adhuc run` for SECONDS of frames (default
# an hour: 108,000 frames), with throughput, drops, latency and resident memory
# written every minute to OUT/soak.csv and summed up at the end. Not part of CI.
#   tools/soak.sh [SECONDS] [OUT_DIR] [-- extra adhuc run options]
# Uses build/bin/adhuc (tools/setup.sh builds it); $ADHUC_BUILD_DIR for another.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-3600}"
out="${2:-build/soak}"
shift $(( $# > 2 ? 2 : $# ))
[[ "${1:-}" == "--" ]] && shift
adhuc="${ADHUC_BUILD_DIR:-build}/bin/adhuc"
[[ -x "$adhuc" ]] || { echo "soak: $adhuc is missing (run tools/setup.sh)" >&2; exit 1; }
frames=$((seconds * 30))
# A scene is about 27 s; enough of them that the stream never runs dry.
scenes=$((seconds / 20 + 2))
mkdir -p "$out"
echo "soak: $frames frames ($seconds s at 30 Hz) from sim:paper:1-$scenes, stats in $out/soak.csv"
start=$(date +%s)
"$adhuc" run "sim:paper:1-$scenes" --pace 30 --total-frames "$frames" --stats "$out/soak.csv" \
  --stats-every 60 "$@" >/dev/null 2>"$out/soak.log" || { cat "$out/soak.log" >&2; exit 1; }
cat "$out/soak.log"
echo "soak: $(( $(date +%s) - start )) s of wall time"
# Memory after the first minute (row 1 is the first frame) and at the end;
# the extremes over the whole run.
awk -F, 'NR == 3 { first = $12 } NR > 1 {
           if ($12 > rss) rss = $12; if ($10 > lat) lat = $10; if ($9 > p99) p99 = $9
           features += $14; if (NR > 2) { if ($14 == 0) dry++; rows++ }
           last = $0; lastRss = $12 }
         END { split(last, l, ",")
               printf "soak: %d frames read in %.0f s (%.2f frames/s), %d processed, %d dropped (%.2f%%), %d a period or more late from the source\n", l[2], l[1], l[2] / l[1], l[3], l[4], 100 * l[4] / l[2], l[5]
               printf "soak: resident memory %.1f MiB after the first minute, %.1f MiB at the end, %.1f MiB at most\n", first, lastRss, rss
               printf "soak: latency from arrival to answer: worst minute p99 %.1f ms, worst frame %.1f ms\n", p99, lat
               printf "soak: %d features in all; %d of %d minutes without any\n", features, dry, rows }' \
  "$out/soak.csv"
