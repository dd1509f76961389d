// CPU reference vs the OpenCL device, byte for byte, through the same suite
// that `adhuc conformance` runs. ctest runs this binary once per PoCL
// work-group method (tests/CMakeLists.txt). Without a device it is skipped,
// unless ADHUC_REQUIRE_OPENCL=1 (set by tools/test.sh), where it fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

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

}  // namespace

TEST_F(Conformance, SaliencySpatialFilter) {
  expectAllPass(*device_, {}, "saliency.spatial_filter");
}

TEST_F(Conformance, SaliencySpatialFilterOtherSeed) {
  adhuc::conformance::Options options;
  options.seed = 977;
  options.randomCases = 40;
  expectAllPass(*device_, options, "saliency.spatial_filter");
}

TEST_F(Conformance, SaliencyResponse) { expectAllPass(*device_, {}, "saliency.response"); }

TEST_F(Conformance, SaliencyResponseOtherSeed) {
  adhuc::conformance::Options options;
  options.seed = 977;
  options.randomCases = 30;
  expectAllPass(*device_, options, "saliency.response");
}

TEST_F(Conformance, LocalMaxima) { expectAllPass(*device_, {}, "saliency.local_maxima"); }

TEST_F(Conformance, LocalMaximaOtherSeed) {
  adhuc::conformance::Options options;
  options.seed = 977;
  options.randomCases = 40;
  expectAllPass(*device_, options, "saliency.local_maxima");
}

TEST_F(Conformance, Hog3dBinning) { expectAllPass(*device_, {}, "description.hog3d_binning"); }

TEST_F(Conformance, Hog3dBinningOtherSeed) {
  adhuc::conformance::Options options;
  options.seed = 977;
  options.randomCases = 40;
  expectAllPass(*device_, options, "description.hog3d_binning");
}

TEST_F(Conformance, NearestWord) { expectAllPass(*device_, {}, "recognition.nearest_word"); }

TEST_F(Conformance, ChiSquared) { expectAllPass(*device_, {}, "recognition.chi_squared"); }

TEST_F(Conformance, ChiSquaredOtherSeed) {
  adhuc::conformance::Options options;
  options.seed = 977;
  options.randomCases = 40;
  expectAllPass(*device_, options, "recognition.chi_squared");
}
