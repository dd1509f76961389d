#!/usr/bin/env bash
# The engine's threaded parts under ThreadSanitizer (docs/reliability.md):
# the frame feed (a source's reader thread and the engine), the simulator's
# two render bands, the dataset writer's color thread, train's workers,
# the Pipeline's second thread and four pipelines at once, and `adhuc run`
# on a live stream and with --threads 2, each built and run with -fsanitize=thread.
# Any report fails (halt_on_error); tests/tsan.supp holds the reports from
# libraries we do not build, each with its reason. PoCL is not instrumented:
# its threads are not checked, only our side of the queue. Not in CI's default
# run (about 20 min here with the build); ADHUC_TEST_TSAN=1 tools/test.sh.
# Usage: tools/tsan.sh [BUILD_DIR]   (default build-tsan/)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-tsan}"
log="$build/tsan_build.log"
mkdir -p "$build"
if ! { cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DADHUC_TSAN=ON \
         -DADHUC_BUILD_BENCH=OFF &&
       cmake --build "$build" -j"$(nproc)" --target adhuc_tests adhuc_cli; } >"$log" 2>&1; then
  tail -n 40 "$log" >&2
  echo "tsan: the ThreadSanitizer build failed ($log)" >&2
  exit 1
fi
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp ${TSAN_OPTIONS:-}"
filter='FrameFeed.*:Simulator.SameSeedSameFramesOtherSeedOtherScene:ArmiDataset.*'
filter+=':Cli.ALiveStreamAnswersOrCountsEveryFrame:Pipeline.FourStreamsAtOnceGiveTheirOwnResults'
filter+=':Pipeline.TwoThreadsGiveTheOneThreadResultsByteForByte'
"$build/tests/adhuc_tests" --gtest_filter="$filter" --gtest_brief=1
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "-- train with two workers"
"$build/bin/adhuc" train sim:easy:3-4 --split all --frames 150 --words 16 \
  --workers 2 -o "$tmp/m.json" >/dev/null
echo "-- run on a live stream"
"$build/bin/adhuc" run sim:easy:3 --pace 60 --queue 2 --total-frames 90 \
  --model "$tmp/m.json" >/dev/null
echo "-- run with two pipeline threads"
"$build/bin/adhuc" run sim:easy:3 --frames 60 --threads 2 --model "$tmp/m.json" >/dev/null
echo "tsan: no data race reported"
