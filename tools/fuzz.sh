#!/usr/bin/env bash
# Builds the libFuzzer programs (build-fuzz/, clang, ASan + UBSan) and runs
# every target for SECONDS each (default 30), as many at once as there are
# cores, from its seeds (fuzz/seeds/) and a working corpus kept between runs
# (BUILD/corpus/). Prints executions and new corpus entries per target; a
# crash, leak, timeout (10 s per input) or allocation over 2 GiB fails the
# run, with the input saved in BUILD/crashes/<target>/ (turn it into a
# regression: copy it to fuzz/regressions/<target>/, then fix the reader;
# docs/reliability.md).
#
#   tools/fuzz.sh                 CI's short run (30 s per target)
#   tools/fuzz.sh 3600            an hour per target
#   tools/fuzz.sh 600 pcd utd_mat only those targets
#   tools/fuzz.sh --seeds         regenerate fuzz/seeds/ with adhuc_fuzz_seeds
#   tools/fuzz.sh --build         build the fuzz programs only
# ADHUC_FUZZ_SEED (default 1) is libFuzzer's -seed, so that CI's short run
# mutates the same way every time; 0 draws a new one (for long runs).
# ADHUC_FUZZ_BUILD_DIR=DIR uses the fuzz programs already built in DIR (a
# tree configured with -DADHUC_FUZZ=ON, as tools/test.sh's build-asan/) and
# builds nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
targets_all=(armi_dataset armi_camera armi_labels armi_frame_png pcd utd_mat oni oni_frame
             activity_model hog_model feature_cache)

if [ -n "${ADHUC_FUZZ_BUILD_DIR:-}" ]; then
  build=$ADHUC_FUZZ_BUILD_DIR
else
  build=build-fuzz
  ADHUC_BUILD_DIR=$build CC=clang CXX=clang++ tools/setup.sh -DADHUC_FUZZ=ON \
    -DADHUC_BUILD_TESTS=OFF -DADHUC_BUILD_BENCH=OFF -DADHUC_BUILD_TOOLS=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_UNITY_BUILD=ON
fi
# The bag reader's target exists in a build with ROS (cmake/AdhucRos.cmake).
if grep -q '^ADHUC_HAVE_ROS:INTERNAL=ON' "$build/CMakeCache.txt" 2>/dev/null ||
   [ -x "$build/bin/adhuc_fuzz_rosbag" ]; then
  targets_all+=(rosbag)
else
  echo "fuzz: rosbag left out: $build was built without ROS"
fi
[ "${1:-}" = "--build" ] && exit 0
for t in "${targets_all[@]}"; do
  [ -x "$build/bin/adhuc_fuzz_$t" ] || { echo "fuzz: $build/bin/adhuc_fuzz_$t is not built" >&2; exit 1; }
done

if [ "${1:-}" = "--seeds" ]; then
  rm -rf fuzz/seeds
  "$build/bin/adhuc_fuzz_seeds" fuzz/seeds
  find fuzz/seeds -type f | sort
  exit 0
fi
seconds="${1:-30}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=("${targets_all[@]}")

# One target: its log in $build/fuzz-T.log, "ok" or "FAILED" in $build/fuzz-T.result.
one() {
  local t=$1 corpus="$build/corpus/$1" crashes="$build/crashes/$1" log="$build/fuzz-$1.log"
  mkdir -p "$corpus" "$crashes"
  local result=ok
  # -close_fd_mask=1: what the readers print on stdout stays out of the log.
  # intercept_tls_get_addr=0: clang 14's LeakSanitizer can die on a dynamic
  # TLS block it mistakes for a glibc 2.19 one (tools/test.sh says how).
  ASAN_OPTIONS="${ASAN_OPTIONS:-intercept_tls_get_addr=0}" \
  "$build/bin/adhuc_fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -close_fd_mask=1 -artifact_prefix="$crashes/" \
    -seed="${ADHUC_FUZZ_SEED:-1}" \
    "$corpus" "fuzz/seeds/$t" >"$log" 2>&1 || result=FAILED
  echo "$result" >"$build/fuzz-$t.result"
}
export -f one
export build seconds
rm -f "$build"/fuzz-*.result
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'one "$@"' _ {}

status=0
printf '%-16s %12s %10s %s\n' target executions corpus result
for t in "${targets[@]}"; do
  log="$build/fuzz-$t.log"
  result=$(cat "$build/fuzz-$t.result" 2>/dev/null || echo FAILED)
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  entries=$(find "$build/corpus/$t" -type f | wc -l)
  if [ "$result" = ok ]; then
    printf '%-16s %12s %10s %s\n' "$t" "$execs" "$entries" ok
  else
    printf '%-16s %12s %10s %s\n' "$t" "$execs" "$entries" "FAILED (log: $log)"
    grep -E "ERROR|SUMMARY|what\(\)|^    #[0-9]+ " "$log" | head -n 20 >&2 || true
    ls "$build/crashes/$t" >&2
    status=1
  fi
done
exit "$status"
