#!/usr/bin/env bash
# Every OpenCL kernel under oclgrind's simulator (Debian's oclgrind): the
# conformance cases small enough for it (every fixed shape, border, one-pixel
# and empty region up to --max-operations; the 640x480 whole-frame cases are
# skipped and counted), with out-of-bounds accesses, data races and API
# misuse reported, and any report a failure. The outputs are
# still compared byte for byte with the CPU reference.
# Usage: tools/oclgrind.sh [BUILD_DIR]   (default build/; ~3 min here)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
log="$build/oclgrind.log"
max_ops="${ADHUC_OCLGRIND_MAX_OPERATIONS:-3000000}"
rm -f "$log"
# oclgrind reports no CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT bit although it
# divides with the host's IEEE arithmetic (host/opencl/build_options.hpp).
status=0
# --uninitialized is left out: oclgrind 21.10's uninitialized-value tracker
# crashed (SIGSEGV) in the spatial filter's cases here, after reports on its
# vector loads that are not yet classified (docs/reliability.md, "Left").
ADHUC_OPENCL_ASSUME_CORRECT_ROUNDING=1 \
  oclgrind --data-races --check-api --log "$log" \
  "$build/bin/adhuc" --device opencl conformance --random-cases 0 --max-operations "$max_ops" ||
  status=$?
if [ -s "$log" ]; then
  echo "oclgrind reported errors ($log):" >&2
  head -n 60 "$log" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "conformance under oclgrind failed (exit $status)" >&2
  exit "$status"
fi
echo "oclgrind: no out-of-bounds access, data race or API error reported"
