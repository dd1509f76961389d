#!/usr/bin/env bash
# Installs every Debian package the engine needs (only those missing), then
# configures and builds it in build/ (or $ADHUC_BUILD_DIR), saying what it
# does, a build progress line and how long it took; the full output goes to
# BUILD_DIR/setup.log, whose last lines are shown on a failure. Run from
# anywhere; idempotent.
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
  dpkg-dev                                               # the Debian package (dpkg-shlibdeps)
  librosbag-dev libroscpp-dev libsensor-msgs-dev         # ROS 1: bags, adhuc_node (docs/ros.md)
  libvisualization-msgs-dev libmessage-filters-dev       #   markers for rviz, synchronised topics
  ros-std-msgs ros-geometry-msgs python3-genmsg python3-gencpp  # adhuc_msgs, generated
  ros-core python3-rosbag python3-rostopic               #   rosmaster, roslaunch, rosbag play
  slurm-wlm munge                                        # job arrays (docs/cluster.md)
)

started=$SECONDS
elapsed() { local t=$((SECONDS - started)); printf '%dm%02ds' $((t / 60)) $((t % 60)); }

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
  echo "setup: packages installed ($(elapsed))"
else
  echo "setup: every Debian package is installed"
fi

build_dir="${ADHUC_BUILD_DIR:-build}"
mkdir -p "$build_dir"
log="$build_dir/setup.log"
fail() {
  echo >&2
  tail -n 60 "$log" >&2
  echo "setup: $1 failed after $(elapsed); the last lines are above, the full log is $log" >&2
  exit 1
}
echo "setup: configuring $build_dir${*:+ ($*)}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >"$log" 2>&1 || fail "configuring"
# The build's own progress ("[ 42%] Building ... foo.cpp") as one line that
# updates in place on a terminal; elsewhere (a log, CI) a line every 10% or
# every 30 s, whichever comes first. All of the build's output is in $log.
echo "setup: building with $(nproc) jobs (a first build takes about 7 minutes on 2 cores)"
last=-10
said=$SECONDS
set +e
cmake --build "$build_dir" -j"$(nproc)" 2>&1 | tee -a "$log" | while IFS= read -r line; do
  if [[ "$line" =~ ^\[\ *([0-9]+)%\]\ (.*)$ ]]; then
    pct=${BASH_REMATCH[1]}
    if [ -t 1 ]; then
      printf '\rsetup: build %3d%% %s' "$pct" "$(elapsed)"
    elif ((pct >= last + 10 || SECONDS - said >= 30)); then
      echo "setup: build ${pct}% ($(elapsed)): ${BASH_REMATCH[2]##*/}"
      last=$pct
      said=$SECONDS
    fi
  fi
done
rc=${PIPESTATUS[0]}
set -e
[ -t 1 ] && echo
((rc == 0)) || fail "the build"
echo "setup: built in $build_dir ($(elapsed) in all)"
