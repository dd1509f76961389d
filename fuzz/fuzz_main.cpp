// One libFuzzer program per target: ADHUC_FUZZ_TARGET names it (fuzz/CMakeLists.txt).
#include <cstdio>
#include <cstdlib>

#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const adhuc::fuzz::Target* target = [] {
    const auto* t = adhuc::fuzz::findTarget(ADHUC_FUZZ_TARGET);
    if (!t) {
      std::fprintf(stderr, "no fuzz target named %s\n", ADHUC_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  target->run(data, size);
  return 0;
}
