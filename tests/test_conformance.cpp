// CPU reference vs the OpenCL device, byte for byte, through the same suite
// that `adhuc conformance` runs. ctest runs this binary once per PoCL
// work-group method (tests/CMakeLists.txt). Without a device it is skipped,
// unless ADHUC_REQUIRE_OPENCL=1 (set by tools/test.sh), where it fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"

namespace {

std::string envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

class Conformance : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      device_ = adhuc::makeBackend(adhuc::DeviceSelection::parse("opencl")).release();
    } catch (const std::exception& e) {
      problem_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete device_;
    device_ = nullptr;
  }
  void SetUp() override {
    if (!device_) {
      if (envOr("ADHUC_REQUIRE_OPENCL", "0") == "1") FAIL() << "no OpenCL device: " << problem_;
      GTEST_SKIP() << "no OpenCL device: " << problem_;
    }
    const std::string where = device_->description() + ", POCL_WORK_GROUP_METHOD=" +
                              envOr("POCL_WORK_GROUP_METHOD", "(default)");
    std::cout << "[ device   ] " << where << "\n";
    RecordProperty("device", where);
  }
  static adhuc::Backend* device_;
  static std::string problem_;
};
adhuc::Backend* Conformance::device_ = nullptr;
std::string Conformance::problem_;

void expectAllPass(adhuc::Backend& device, adhuc::conformance::Options options,
                   const std::string& operation) {
  std::size_t cases = 0;
  options.operation = operation;
  for (const auto& op : adhuc::conformance::run(device, options)) {
    if (op.operation != operation) continue;
    for (const auto& c : op.cases) {
      ++cases;
      EXPECT_TRUE(c.passed) << c.label << ": " << c.mismatch;
    }
  }
  EXPECT_GT(cases, 0u) << "no case ran for " << operation;
}

// One test per operation of the suite's list (conformance::operationNames)
// and seed: a new operation is tested here as soon as the suite has it.
struct Run {
  std::string operation;
  std::uint64_t seed;
  int randomCases;
};

std::vector<Run> runs() {
  std::vector<Run> out;
  for (const auto& name : adhuc::conformance::operationNames()) {
    out.push_back({name, adhuc::conformance::Options{}.seed, adhuc::conformance::Options{}.randomCases});
    out.push_back({name, 977, 30});  // another seed's random sizes and regions
  }
  return out;
}

void PrintTo(const Run& r, std::ostream* os) { *os << r.operation << " seed " << r.seed; }

class ConformanceOf : public Conformance, public ::testing::WithParamInterface<Run> {};

}  // namespace

TEST_P(ConformanceOf, ByteForByte) {
  adhuc::conformance::Options options;
  options.seed = GetParam().seed;
  options.randomCases = GetParam().randomCases;
  expectAllPass(*device_, options, GetParam().operation);
}

// Names such as "saliency_spatial_filter_seed20260613".
INSTANTIATE_TEST_SUITE_P(Operations, ConformanceOf, ::testing::ValuesIn(runs()),
                         [](const ::testing::TestParamInfo<Run>& info) {
                           std::string n = info.param.operation;
                           for (char& c : n)
                             if (c == '.') c = '_';
                           return n + "_seed" + std::to_string(info.param.seed);
                         });
