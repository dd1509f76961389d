#!/usr/bin/env bash
# The whole test suite: set up and build, run every test (conformance under
# each PoCL work-group method included), show the conformance verdict with the
# device it ran on, every kernel under oclgrind, then, from one clang tree
# built with AddressSanitizer + UBSan in the background meanwhile, fuzz every
# reader and run the suite again.
# Tests labelled "long" run only with ADHUC_TEST_LONG=1 (in build/). Each step
# says how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"

# "== NAME" per step; at the end (or on a failure) each step's time and how
# busy the machine's cores were meanwhile (from /proc/stat; the background
# builds below count as busy).
started=$SECONDS
step_name=""
step_start=$SECONDS
times=()
cpu_ticks() { awk '/^cpu / {print $2 + $3 + $4 + $7 + $8 + $9, $5 + $6; exit}' /proc/stat; }
read -r busy_at idle_at < <(cpu_ticks)
step() {
  local busy idle
  read -r busy idle < <(cpu_ticks)
  if [ -n "$step_name" ]; then
    local d=$(((busy - busy_at) + (idle - idle_at)))
    times+=("$(printf '%5ds %4s%%  %s' $((SECONDS - step_start)) $((d > 0 ? 100 * (busy - busy_at) / d : 0)) "$step_name")")
  fi
  busy_at=$busy idle_at=$idle
  step_name=$1
  step_start=$SECONDS
  [ -z "$1" ] || echo "== $1"
}
summary() {
  local rc=$?
  step ""
  background_stop
  echo "== time per step (s, cores busy)"
  printf '%s\n' "${times[@]}"
  printf '%5ds        in all%s\n' $((SECONDS - started)) "$( ((rc == 0)) || echo ", FAILED")"
}

# The sanitizer tree (clang, ASan + UBSan, the test suite and the fuzz
# programs in one tree) builds in the background at idle priority
# (SCHED_IDLE: a core the foreground steps leave idle, while a test waits or
# one long compile holds one core, is its; it never takes one from a
# foreground step), from the end of the Release build; the steps that need it
# wait for it. Its output is in its own log, shown when it fails.
# One tree for both, so the library is compiled once; at clang's -O2
# (ADHUC_SANITIZE_FLAGS' default there) the suite runs as fast as in GCC's
# -O1 tree (docs/experiments/2026-12-21-one-sanitizer-tree.md).
background_pid=""
background() {
  rm -f build/background-*.rc
  # A build-asan/ of GCC (this script's tree before 2026-12-21) cannot become
  # clang's: CMake keeps a tree's compiler.
  if [ -f build-asan/CMakeCache.txt ] &&
     ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++$' build-asan/CMakeCache.txt; then
    echo "-- build-asan/ was configured with another compiler than clang: removed, to be built anew"
    rm -rf build-asan
  fi
  set -m  # its own process group, so that background_stop ends all of it
  (
    build_idle asan env ADHUC_BUILD_DIR=build-asan CC=clang CXX=clang++ tools/setup.sh \
      -DADHUC_SANITIZE=ON -DADHUC_FUZZ=ON -DADHUC_BUILD_BENCH=OFF \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_UNITY_BUILD=ON
  ) &
  background_pid=$!
  set +m
}
# build_idle NAME COMMAND...: COMMAND at idle priority, its output in
# build/background-NAME.log, then "EXIT_STATUS SECONDS" in build/background-NAME.rc.
build_idle() {
  local name=$1 start=$SECONDS rc=0
  shift
  chrt --idle 0 "$@" >"build/background-$name.log" 2>&1 || rc=$?
  # (written whole, then renamed: await never reads half a line)
  echo "$rc $((SECONDS - start))" >"build/background-$name.rc.tmp"
  mv "build/background-$name.rc.tmp" "build/background-$name.rc"
}
# Waits for one background build; says how long it took and how long this
# step waited for it; its log's end and a failure if it failed.
await() {
  local name=$1 waited=$SECONDS
  while [ ! -f "build/background-$name.rc" ]; do
    if ! kill -0 "$background_pid" 2>/dev/null && [ ! -f "build/background-$name.rc" ]; then
      echo "the background builds ended before the $name build (logs: build/background-*.log)" >&2
      exit 1
    fi
    sleep 2
  done
  local rc took
  read -r rc took <"build/background-$name.rc"
  echo "-- the $name build took ${took} s in the background; waited $((SECONDS - waited)) s for it"
  times+=("$(printf '%5ds        the %s build, in the background (this step waited %d s for it)' \
    "$took" "$name" $((SECONDS - waited)))")
  if [ "$rc" != 0 ]; then
    tail -n 60 "build/background-$name.log" >&2
    echo "the $name build failed (exit $rc); its log: build/background-$name.log" >&2
    exit 1
  fi
}
background_stop() {
  [ -n "$background_pid" ] || return 0
  kill -- "-$background_pid" 2>/dev/null || true
  background_pid=""
}
trap summary EXIT

step "set-up and the Release build (build/)"
tools/setup.sh
# PoCL is installed by setup, so a missing OpenCL device is a failure here,
# not a skip (ADHUC_REQUIRE_OPENCL=0 to allow it).
export ADHUC_REQUIRE_OPENCL="${ADHUC_REQUIRE_OPENCL:-1}"
background

# Tests labelled "long" take minutes each (docs/quality.md lists them): left
# out unless ADHUC_TEST_LONG=1, and said so.
long_tests=$(ctest --test-dir build -N -L long | sed -n 's/^Total Tests: //p')
if [ "${ADHUC_TEST_LONG:-0}" = 1 ]; then
  step "tests (build/), the $long_tests labelled long included"
  ctest --test-dir build --output-on-failure -j"$jobs"
else
  step "tests (build/), without the $long_tests labelled long (ADHUC_TEST_LONG=1 tools/test.sh, or ctest --test-dir build -L long, runs them)"
  ctest --test-dir build --output-on-failure -j"$jobs" -LE long
fi

step "adhuc conformance under POCL_WORK_GROUP_METHOD=workitemrepl (loopvec: the pocl_loopvec tests above)"
# Debian 12's PoCL 3.1 knows loopvec and workitemrepl (not cbs, PoCL 4); a
# method it does not know falls back to "auto" with a warning, which fails
# this step so that a method is never claimed without having run. loopvec,
# with and without vectors, is the ctest suite's (pocl_loopvec.* and
# pocl_loopvec_width1.*: every operation, seeds 977 and 20260613, the seed
# `adhuc conformance` uses by default), so it is not run a second time here.
# One process per operation, as many at once as there are cores (PoCL
# compiles each program afresh, POCL_KERNEL_CACHE=0, and full replication
# compiles slowly).
mapfile -t operations < <(build/bin/adhuc conformance --list)
method=workitemrepl
echo "-- POCL_WORK_GROUP_METHOD=$method"
dir="build/conformance-$method"
rm -rf "$dir"
mkdir -p "$dir"
printf '%s\n' "${operations[@]}" |
  POCL_WORK_GROUP_METHOD=$method POCL_FULL_REPLICATION_THRESHOLD=256 POCL_KERNEL_CACHE=0 \
  xargs -P "$jobs" -I{} sh -c \
    'build/bin/adhuc conformance --device opencl --operation "$1" >"$2/$1.out" 2>&1; echo $? >"$2/$1.rc"' \
    _ {} "$dir"
failed=0
for op in "${operations[@]}"; do
  if [ "$op" = "${operations[0]}" ]; then grep -E "^(reference|device|seed):" "$dir/$op.out" || true; fi
  grep -E "^(PASS|FAIL|  FAIL)" "$dir/$op.out" || true
  if [ "$(cat "$dir/$op.rc")" != 0 ]; then
    echo "conformance of $op under $method failed ($dir/$op.out):" >&2
    tail -n 20 "$dir/$op.out" >&2
    failed=1
  fi
  if grep -q "Unknown work group generation method" "$dir/$op.out"; then
    echo "PoCL does not know POCL_WORK_GROUP_METHOD=$method" >&2
    failed=1
  fi
done
((failed == 0)) || exit 1

step "every OpenCL kernel under oclgrind (out-of-bounds accesses, data races, API errors)"
tools/oclgrind.sh build

step "the AddressSanitizer + UBSan tree with the fuzz programs (build-asan/: clang, in the background since the Release build)"
await asan

step "every reader fuzzed for 30 s (build-asan/'s libFuzzer programs, ASan + UBSan; docs/reliability.md)"
ADHUC_FUZZ_BUILD_DIR=build-asan tools/fuzz.sh 30

step "tests under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)"
# LeakSanitizer is on (ASan's default here), with suppressions for leaks
# inside OpenNI2's drivers only (tests/lsan.supp); PoCL's kernels themselves
# are compiled by PoCL and not instrumented.
# intercept_tls_get_addr=0: the __tls_get_addr interceptor of GCC <= 13 and
# LLVM <= 16 (Debian 12: GCC 12) takes any dynamic TLS block that happens to
# start 16 bytes into a page for a glibc 2.19 header and reads its bounds from
# the two words before it; LeakSanitizer's tracer then scans garbage and dies
# ("Tracer caught signal 11") after a test has passed, reporting no leak.
# Seen once in CI, at the exit of Conformance.Hog3dBinningOtherSeed (PoCL's
# threads; not reproduced in 8 reruns): this is the known cause of that
# message with these runtimes, and the flag is the fix Mudlet/Mudlet#9930
# adopted. Dynamic TLS blocks are malloc'd by glibc >= 2.25 and reached from
# the thread's DTV, so leak checking still sees them.
ASAN_OPTIONS="abort_on_error=1:intercept_tls_get_addr=0" \
LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE long

# ThreadSanitizer over the threaded parts: a third full build, so not in the
# default run (docs/reliability.md, "Threads").
if [ "${ADHUC_TEST_TSAN:-0}" = 1 ]; then
  step "the threaded parts under ThreadSanitizer (build-tsan/)"
  tools/tsan.sh
fi
