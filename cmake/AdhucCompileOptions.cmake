# Compile options of the project's own targets, in one place.
#
# -ffp-contract=off: GCC contracts a*b+c into a fused multiply-add by default
#   when the target has FMA; the OpenCL side is compiled with FP_CONTRACT OFF,
#   so the host must not fuse either or float results drift apart
#   (docs/bit-exact.md). Costs: none in accuracy, a few % in float-heavy loops.
# No -ffast-math, no -march=native: both change float results between machines.
function(adhuc_project_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -ffp-contract=off)
  if(ADHUC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

if(ADHUC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The ThreadSanitizer build (tools/tsan.sh): cannot be combined with ASan.
if(ADHUC_TSAN)
  if(ADHUC_SANITIZE)
    message(FATAL_ERROR "ADHUC_TSAN and ADHUC_SANITIZE exclude each other")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

# The fuzz build (tools/fuzz.sh): everything instrumented for libFuzzer's
# coverage, with ASan + UBSan; the fuzz programs add -fsanitize=fuzzer.
if(ADHUC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
