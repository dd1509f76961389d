# Compile options of the project's own targets, in one place.
#
# -ffp-contract=off: GCC contracts a*b+c into a fused multiply-add by default
#   when the target has FMA; the OpenCL side is compiled with FP_CONTRACT OFF,
#   so the host must not fuse either or float results drift apart
#   (docs/bit-exact.md). Costs: none in accuracy, a few % in float-heavy loops.
# No -ffast-math, no -march=native: both change float results between machines.
# -fno-semantic-interposition: without it every call from the shared library
#   to one of its own exported functions goes through the PLT and is never
#   inlined, in case another library replaces it at load time (the engine
#   does not support that). The localizer's per-point dot product in its
#   candidates' measurement was such a call (perf: a PLT call per point;
#   docs/experiments/2026-12-21-localizer-speed.md). Cost: none measured in
#   build time. Results are unchanged: inlining moves no float operation.
function(adhuc_project_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -ffp-contract=off
                                           -fno-semantic-interposition)
  # In a unity build (below) every unit is an included file, and GCC then
  # warns about each class member whose type is in an anonymous namespace
  # (-Wsubobject-linkage), which is the project's way of keeping a unit's
  # helpers to itself.
  if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
  if(ADHUC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# AddressSanitizer + UBSan (tools/test.sh's build-asan/, clang, which builds
# the fuzz programs beside the tests; tools/fuzz.sh's build-fuzz/); the fuzz
# programs need them, so ADHUC_FUZZ implies them.
# ADHUC_SANITIZE_FLAGS come after the build type's flags and so win over them.
# GCC: -O1 -g1 (OSS-Fuzz's level for its ASan builds). Cost measured against
# RelWithDebInfo's -O2 -g: a unit compiles 2.2 to 2.5 times faster
# (test_cli.cpp 86.7 s against 40.0 s), the suite runs as fast
# (docs/experiments/2026-12-20-ci-time.md). Clang: -O2 with line tables only
# (enough for a report's file:line stack): its whole tree with tests and fuzz
# programs built in 326 s here against 260 s at -O1, but the suite's tests
# took 1187 s in all against 1479 s (the same 274 tests), GCC's -O1 tree 1211 s
# (docs/experiments/2026-12-21-one-sanitizer-tree.md).
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(adhuc_sanitize_default "-O2;-gline-tables-only")
else()
  set(adhuc_sanitize_default "-O1;-g1")
endif()
set(ADHUC_SANITIZE_FLAGS "${adhuc_sanitize_default}" CACHE STRING
    "Optimization and debug flags of the sanitizer trees (ADHUC_SANITIZE, ADHUC_FUZZ)")
#
# LINKER:--as-needed: Debian's GCC links with --as-needed unless a -fsanitize
# option is given (its specs: %{!fsanitize=*:--as-needed}), so a sanitizer
# tree recorded every library on the link line as needed, PCL's VTK and Qt
# included: 275 libraries loaded by the test program instead of 218, and 0.9 s
# instead of 0.55 s to start it under ASan, for each of the suite's ~250
# test processes (docs/experiments/2026-12-20-ci-time.md, "Run 6 and after"). The
# sanitizer runtimes themselves are linked --no-as-needed by the compiler
# whatever this says.
if(ADHUC_SANITIZE OR ADHUC_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer ${ADHUC_SANITIZE_FLAGS})
  add_link_options(-fsanitize=address,undefined LINKER:--as-needed)
endif()

# The ThreadSanitizer build (tools/tsan.sh): cannot be combined with ASan.
if(ADHUC_TSAN)
  if(ADHUC_SANITIZE)
    message(FATAL_ERROR "ADHUC_TSAN and ADHUC_SANITIZE exclude each other")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread LINKER:--as-needed)
endif()

# The fuzz programs (fuzz/, tools/fuzz.sh; clang): libFuzzer's coverage
# instrumentation on the readers they fuzz only (ADHUC_FUZZED_SOURCES in
# CMakeLists.txt), so that the test suite built in the same tree (tools/test.sh
# builds one tree for both) does not pay for it elsewhere.
# (Their flags differ from the target's, so they do not take its precompiled
# header.)
function(adhuc_fuzz_coverage)
  if(ADHUC_FUZZ)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link
                                                   SKIP_PRECOMPILE_HEADERS ON)
  endif()
endfunction()

# Precompiled headers: the standard and third-party headers that most of a
# target's units parse, parsed once per target (nlohmann/json alone takes
# about 1.5 s a unit here). Cost: a header of 50 to 150 MB per target in the
# build tree, and a unit that forgets one of these includes still compiles
# here (-DADHUC_PCH=OFF shows it). Measured gain: none beyond noise in GCC's
# Release tree (one fresh build each: 6 min 21 s without, 6 min 41 s with);
# docs/experiments/2026-12-20-ci-time.md.
option(ADHUC_PCH "Precompiled headers for the heavy standard and third-party headers" ON)
set(ADHUC_PCH_COMMON <algorithm> <cmath> <cstdint> <filesystem> <fstream> <functional> <map>
                     <memory> <optional> <random> <sstream> <string> <vector> <nlohmann/json.hpp>)
function(adhuc_precompile target)
  if(ADHUC_PCH)
    target_precompile_headers(${target} PRIVATE ${ADHUC_PCH_COMMON} ${ARGN})
  endif()
endfunction()

# Unity builds (CMake's CMAKE_UNITY_BUILD): the sanitizer tree (tools/test.sh's
# build-asan/) and the fuzz tree (tools/fuzz.sh's build-fuzz/) compile their
# units eight to a file, so the heavy headers and their templates (PCL, OpenCV,
# Eigen, nlohmann/json, GoogleTest) are compiled once per eight units. Gain
# measured in CI on 2 cores: small (CI waited 396 s for the ASan tree instead
# of 443 s; the fuzz tree, whose readers are compiled alone, no faster;
# docs/experiments/2026-12-21-unity-builds.md). Cost: a change to one unit
# recompiles its seven neighbours, and two units of one target whose
# anonymous-namespace helpers share a name no longer compile together (the
# error names both files: rename one). The Release tree (build/) stays one unit
# per file, so that each unit is still checked to compile on its own. Units
# with their own compile options (the fuzzed readers' coverage
# instrumentation) and the generated files are never combined.
