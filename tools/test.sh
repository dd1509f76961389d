#!/usr/bin/env bash
# The whole test suite: set up and build, run every test (conformance under
# each PoCL work-group method included), show the conformance verdict with the
# device it ran on, then rebuild with AddressSanitizer + UBSan and run the
# suite again (without the tests labelled "long", which ran in build/).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"

tools/setup.sh
# PoCL is installed by setup, so a missing OpenCL device is a failure here,
# not a skip (ADHUC_REQUIRE_OPENCL=0 to allow it).
export ADHUC_REQUIRE_OPENCL="${ADHUC_REQUIRE_OPENCL:-1}"

echo "== tests (build/)"
ctest --test-dir build --output-on-failure -j"$jobs"

echo "== adhuc conformance, per PoCL work-group method"
for method in loopvec cbs; do
  echo "-- POCL_WORK_GROUP_METHOD=$method"
  POCL_WORK_GROUP_METHOD=$method POCL_KERNEL_CACHE=0 build/bin/adhuc conformance --device opencl
done

echo "== tests under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)"
ADHUC_BUILD_DIR=build-asan tools/setup.sh -DADHUC_SANITIZE=ON -DADHUC_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo
# LeakSanitizer is on (ASan's default here); PoCL's kernels themselves are
# compiled by PoCL and not instrumented.
ASAN_OPTIONS="abort_on_error=1" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE long
