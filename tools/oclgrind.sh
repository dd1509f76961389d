#!/usr/bin/env bash
# Every OpenCL kernel under oclgrind's simulator (Debian's oclgrind): the
# conformance cases small enough for it (every fixed shape, border, one-pixel
# and empty region up to --max-operations; the 640x480 whole-frame cases are
# skipped and counted), with out-of-bounds accesses, data races and API
# misuse reported, and any report a failure. The outputs are
# still compared byte for byte with the CPU reference.
# One oclgrind process per operation (`adhuc conformance --list`), as many at
# once as there are cores (oclgrind simulates on one thread).
# Usage: tools/oclgrind.sh [BUILD_DIR]   (default build/; ~2 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
dir="$build/oclgrind"
max_ops="${ADHUC_OCLGRIND_MAX_OPERATIONS:-3000000}"
rm -rf "$dir"
mkdir -p "$dir"
mapfile -t operations < <("$build/bin/adhuc" conformance --list)
((${#operations[@]})) || { echo "oclgrind: adhuc conformance --list named no operation" >&2; exit 1; }

# One operation: its oclgrind report in $dir/OP.log, the conformance output in
# $dir/OP.out, the exit status in $dir/OP.rc.
one() {
  local op=$1
  # oclgrind reports no CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT bit although it
  # divides with the host's IEEE arithmetic (host/opencl/build_options.hpp).
  # --uninitialized is left out: oclgrind 21.10's uninitialized-value tracker
  # crashed (SIGSEGV) in the spatial filter's cases here, after reports on its
  # vector loads that are not yet classified (docs/reliability.md, "Left").
  local rc=0
  ADHUC_OPENCL_ASSUME_CORRECT_ROUNDING=1 \
    oclgrind --data-races --check-api --log "$dir/$op.log" \
    "$build/bin/adhuc" --device opencl conformance --random-cases 0 --max-operations "$max_ops" \
    --operation "$op" >"$dir/$op.out" 2>&1 || rc=$?
  echo "$rc" >"$dir/$op.rc"
}
export -f one
export build dir max_ops
printf '%s\n' "${operations[@]}" | xargs -P "$(nproc)" -I{} bash -c 'one "$@"' _ {}

status=0
for op in "${operations[@]}"; do
  grep -E "^(PASS|FAIL)" "$dir/$op.out" || true
  if [ -s "$dir/$op.log" ]; then
    echo "oclgrind reported errors in $op ($dir/$op.log):" >&2
    head -n 60 "$dir/$op.log" >&2
    status=1
  fi
  rc=$(cat "$dir/$op.rc" 2>/dev/null || echo "?")
  if [ "$rc" != 0 ]; then
    echo "conformance of $op under oclgrind failed (exit $rc; $dir/$op.out):" >&2
    tail -n 20 "$dir/$op.out" >&2
    status=1
  fi
done
((status == 0)) || exit "$status"
echo "oclgrind: no out-of-bounds access, data race or API error reported (${#operations[@]} operations)"
