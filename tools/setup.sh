#!/usr/bin/env bash
# Installs every Debian package the engine needs (only those missing; silent
# when all are there), then configures and builds it in build/ (or
# $ADHUC_BUILD_DIR). Run from anywhere; idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

# One line per need; later stages add theirs here.
PACKAGES=(
  cmake g++ make pkg-config                              # toolchain
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers # OpenCL headers + ICD loader
  pocl-opencl-icd clinfo                                 # an OpenCL CPU device (PoCL)
  oclgrind                                               # kernel memory/race checker
  clang libclang-rt-14-dev                               # libFuzzer (tools/fuzz.sh)
  libeigen3-dev libopencv-dev libpcl-dev libopenni2-dev  # geometry, images, clouds, sensors
  libmatio-dev libsvm-dev nlohmann-json3-dev             # UTD-MHAD .mat, SVM, JSON
  zlib1g-dev                                             # deflated arrays in model files
  libgtest-dev libgmock-dev libbenchmark-dev             # tests, benchmarks
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

build_dir="${ADHUC_BUILD_DIR:-build}"
mkdir -p "$build_dir"
log="$build_dir/setup.log"
if ! { cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" &&
       cmake --build "$build_dir" -j"$(nproc)"; } >"$log" 2>&1; then
  tail -n 60 "$log"
  echo "setup: build failed; full log in $log" >&2
  exit 1
fi
