#!/usr/bin/env bash
# The soak run (docs/reliability.md "Load"): simulated Simon Says scenes played
# as one live 30 Hz stream through `adhuc run` for SECONDS of frames (default
# an hour: 108,000 frames), with throughput, drops, latency and resident memory
# written every minute to OUT/soak.csv and summed up at the end. Not part of CI.
#   tools/soak.sh [SECONDS] [OUT_DIR] [-- extra adhuc run options]
# Uses build/bin/adhuc (tools/setup.sh builds it); $ADHUC_BUILD_DIR for another.
set -euo pipefail
cd "$(dirname "$0")/.."
positional=()
extra=()
while (($#)); do
  if [[ "$1" == "--" ]]; then
    shift
    extra=("$@")
    break
  fi
  positional+=("$1")
  shift
done
seconds="${positional[0]:-3600}"
out="${positional[1]:-build/soak}"
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] ||
  { echo "soak: SECONDS must be a whole number above 0, got '$seconds'" >&2; exit 2; }
adhuc="${ADHUC_BUILD_DIR:-build}/bin/adhuc"
[[ -x "$adhuc" ]] || { echo "soak: $adhuc is missing (run tools/setup.sh)" >&2; exit 1; }
frames=$((seconds * 30))
# A scene is about 27 s; enough of them that the stream never runs dry.
scenes=$((seconds / 20 + 2))
mkdir -p "$out"
echo "soak: $frames frames ($seconds s at 30 Hz) from sim:paper:1-$scenes, stats in $out/soak.csv"
start=$(date +%s)
"$adhuc" run "sim:paper:1-$scenes" --pace 30 --total-frames "$frames" --stats "$out/soak.csv" \
  --stats-every 60 ${extra[@]+"${extra[@]}"} >/dev/null 2>"$out/soak.log" ||
  { cat "$out/soak.log" >&2; exit 1; }
cat "$out/soak.log"
echo "soak: $(( $(date +%s) - start )) s of wall time"
# Row 1 is the first frame; rows 2.. each close a minute; the last row closes
# the run (a part of a minute) and counts for the totals only.
awk -F, 'NR > 1 { rows++; row[rows] = $0 }
         END {
           if (rows < 1) { print "soak: no statistics were written"; exit 1 }
           split(row[rows], l, ",")
           rss = 0; lat = 0; p99 = 0; features = 0; dry = 0; minutes = 0
           for (i = 1; i <= rows; i++) {
             split(row[i], r, ",")
             if (r[12] > rss) rss = r[12]; if (r[10] > lat) lat = r[10]; if (r[9] > p99) p99 = r[9]
             features += r[14]
             if (i > 1 && i < rows) { minutes++; if (r[14] == 0) dry++ }
           }
           split(row[rows > 1 ? 2 : 1], f, ",")
           rate = l[1] > 0 ? l[2] / l[1] : 0
           printf "soak: %d frames read in %.0f s (%.2f frames/s), %d processed, %d dropped (%.2f%%), %d a period or more late from the source\n", l[2], l[1], rate, l[3], l[4], (l[2] > 0 ? 100 * l[4] / l[2] : 0), l[5]
           printf "soak: resident memory %.1f MiB after the first minute, %.1f MiB at the end, %.1f MiB at most\n", f[12], l[12], rss
           printf "soak: latency from arrival to answer: worst minute p99 %.1f ms, worst frame %.1f ms\n", p99, lat
           printf "soak: %d features in all; %d of %d whole minutes without any\n", features, dry, minutes
         }' "$out/soak.csv"
