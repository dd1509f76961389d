#!/usr/bin/env bash
# Everything issue 34 asks of a borrowed GPU, in one short run: builds the
# command-line program and the benchmarks, then on one OpenCL device runs
# the conformance suite (every kernel byte for byte against the CPU
# reference), every kernel benchmark (each row checked against the
# reference before it is timed, with its bound measured in the same run)
# and the whole pipeline: one stream with one and two threads, and many
# streams at once. Writes each step's output and a summary into a new
# folder (never an existing one).
#
# Usage: tools/gpu-check.sh [DEVICE] [OUT_DIR]
#   DEVICE   opencl:N as `adhuc devices` lists them; default the first GPU
#   OUT_DIR  default gpu-check-YYYYMMDD-HHMMSS/ (refused if it exists)
# Environment:
#   ADHUC_BUILD_DIR            build folder (default build-gpu-check; reused)
#   ADHUC_GPU_CHECK_STREAMS    extra stream counts (default 8,16,32)
#   ADHUC_GPU_CHECK_ALLOW_CPU  1: run on a CPU device too (to try the script)
# Time: 3 min 22 s on 2 cores with PoCL (ADHUC_GPU_CHECK_STREAMS=3), about
# half of it the build; not yet timed on a GPU machine. Each step has a time
# limit and a failing step does not stop the others; a benchmark row in
# error (its result differed from the reference) fails its step. Exit status: 0 all passed, 1 a step failed, 2 no usable device
# or a missing package (tools/setup.sh installs them).
set -uo pipefail
# Folders named relative to where the script was started.
case "${2:-}" in "" | /*) ;; *) set -- "${1:-}" "$PWD/$2" ;; esac
case "${ADHUC_BUILD_DIR:-}" in "" | /*) ;; *) ADHUC_BUILD_DIR="$PWD/$ADHUC_BUILD_DIR" ;; esac
cd "$(dirname "$0")/.."
started=$SECONDS
elapsed() { local t=$((SECONDS - started)); printf '%dm%02ds' $((t / 60)) $((t % 60)); }
say() { echo "gpu-check ($(elapsed)): $*"; }

build="${ADHUC_BUILD_DIR:-build-gpu-check}"
out="${2:-gpu-check-$(date +%Y%m%d-%H%M%S)}"
streams="${ADHUC_GPU_CHECK_STREAMS:-8,16,32}"
if [ -e "$out" ]; then
  echo "gpu-check: $out already exists; name a new folder" >&2
  exit 2
fi

# What the build needs (a subset of tools/setup.sh's list: no ROS, Slurm or
# fuzzing here).
needed=(cmake g++ make pkg-config ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers
  libeigen3-dev libopencv-dev libpcl-dev libopenni2-dev libmatio-dev libsvm-dev
  nlohmann-json3-dev zlib1g-dev libbenchmark-dev)
missing=()
for p in "${needed[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "gpu-check: missing Debian packages: ${missing[*]} (tools/setup.sh installs them)" >&2
  exit 2
fi
mkdir -p "$out"

say "building adhuc and the benchmarks in $build ($(nproc) jobs)"
if ! { cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DADHUC_BUILD_TESTS=OFF &&
  cmake --build "$build" -j"$(nproc)" --target adhuc_cli adhuc_bench_kernels adhuc_bench_features; } \
  >"$out/build.log" 2>&1; then
  tail -n 40 "$out/build.log" >&2
  echo "gpu-check: the build failed; the full log is $out/build.log" >&2
  exit 1
fi
adhuc="$build/bin/adhuc"

"$adhuc" devices >"$out/devices.txt" 2>&1
command -v clinfo >/dev/null && clinfo >"$out/clinfo.txt" 2>&1
device="${1:-}"
if [ -z "$device" ]; then
  # The first device whose type line says GPU.
  device=$(awk '/^  opencl:[0-9]+/ {d = $1} /type: GPU/ && d {print d; exit}' "$out/devices.txt")
fi
if [ -z "$device" ]; then
  if [ "${ADHUC_GPU_CHECK_ALLOW_CPU:-0}" = 1 ]; then
    device=$(awk '/^  opencl:[0-9]+/ {print $1; exit}' "$out/devices.txt")
  fi
  if [ -z "$device" ]; then
    cat "$out/devices.txt" >&2
    echo "gpu-check: no OpenCL GPU listed (above); name a device, or set" \
      "ADHUC_GPU_CHECK_ALLOW_CPU=1 to run on a CPU device" >&2
    exit 2
  fi
fi
label=$(awk -v d="$device" '$1 == d {sub(/^ *[^ ]+ +/, ""); print; exit}' "$out/devices.txt")
if [ -z "$label" ]; then
  cat "$out/devices.txt" >&2
  echo "gpu-check: there is no OpenCL device $device (the devices are above)" >&2
  exit 2
fi
say "device $device: $label"
export ADHUC_DEVICE="$device"

failed=0
# step NAME LIMIT_S COMMAND...: its output in $out/NAME.txt, a line in the summary.
step() {
  local name=$1 limit=$2
  shift 2
  local t0=$SECONDS rc=0
  say "$name"
  timeout "$limit" "$@" >"$out/$name.txt" 2>&1 || rc=$?
  local verdict=passed
  ((rc == 0)) || { verdict="FAILED (exit $rc$( ((rc == 124)) && echo ", over ${limit} s"))"; failed=1; }
  # A benchmark row whose result differs from the reference (or whose device
  # failed) is an error row; the program still exits 0.
  if ((rc == 0)) && grep -q 'ERROR OCCURRED' "$out/$name.txt"; then
    verdict="FAILED ($(grep -c 'ERROR OCCURRED' "$out/$name.txt") rows in error)"
    failed=1
  fi
  printf '| %s | %s | %d s |\n' "$name" "$verdict" $((SECONDS - t0)) >>"$out/steps.md"
}

bench=(--benchmark_repetitions=3 --benchmark_report_aggregates_only=true)
step conformance 240 "$adhuc" --device "$device" conformance
step kernels 180 "$build/bin/adhuc_bench_kernels" "${bench[@]}" --benchmark_min_time=0.2 \
  --benchmark_out="$out/kernels.json" --benchmark_out_format=json
step feature-kernels 180 "$build/bin/adhuc_bench_features" "${bench[@]}" \
  --benchmark_filter='MemoryCopy|Response_OpenCl|LocalMaxima_OpenCl|Hog3d_OpenCl|NearestWord|ChiSquared_OpenCl' \
  --benchmark_out="$out/feature-kernels.json" --benchmark_out_format=json
step pipeline 240 "$build/bin/adhuc_bench_features" "${bench[@]}" \
  --benchmark_filter='WholePipeline' \
  --benchmark_out="$out/pipeline.json" --benchmark_out_format=json
step streams 300 env ADHUC_BENCH_STREAMS="$streams" "$build/bin/adhuc_bench_features" \
  --benchmark_filter='Streams' --benchmark_out="$out/streams.json" --benchmark_out_format=json

{
  echo "# gpu-check, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo
  echo "- device: $device, $label"
  if git rev-parse --short HEAD >/dev/null 2>&1; then
    echo "- commit: $(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo ' (with local changes)')"
  fi
  echo "- machine: $(nproc) cores, $(awk -F: '/model name/ {print $2; exit}' /proc/cpuinfo | sed 's/^ *//')"
  echo
  echo "| step | result | time |"
  echo "|---|---|---|"
  cat "$out/steps.md"
  echo
  echo "Conformance: $(grep -E '^(PASS|FAIL)' "$out/conformance.txt" | grep -c '^PASS') operations passed," \
    "$(grep -cE '^FAIL' "$out/conformance.txt") failed."
  echo
  echo '```'
  grep -hE '_median|streams:|ERROR OCCURRED' "$out/kernels.txt" "$out/feature-kernels.txt" "$out/pipeline.txt" \
    "$out/streams.txt" 2>/dev/null | grep -v '^\*\*\*' | cut -c1-220
  echo '```'
} >"$out/summary.md"
rm -f "$out/steps.md"
cat "$out/summary.md"
say "done; everything is in $out/"
exit "$failed"
