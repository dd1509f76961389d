// The conformance harness itself must catch a difference and say where it is.
#include <gtest/gtest.h>

#include <cmath>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "conformance/compare.hpp"

using namespace adhuc;

TEST(FirstDifference, NamesIndexCoordinatesAndBothValues) {
  Image<std::int32_t> a(4, 3, 7), b(4, 3, 7);
  EXPECT_FALSE(conformance::firstDifference(a, b).has_value());
  b.at(1, 2) = 8;
  b.at(3, 2) = 9;
  const auto d = conformance::firstDifference(a, b);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(*d, "first difference at index 9 (x=1 y=2): reference 7, device 8");
}

TEST(FirstDifference, SizesAndFloatBitsAreCompared) {
  EXPECT_EQ(*conformance::firstDifference(Image<int>(2, 2), Image<int>(2, 3)),
            "sizes differ: reference 2x2, device 2x3");
  Image<float> p(1, 1, 0.0f), n(1, 1, -0.0f);  // equal as numbers, not as bytes
  const auto d = conformance::firstDifference(p, n);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->find("0x80000000"), std::string::npos) << *d;
  EXPECT_FALSE(conformance::firstDifference(Image<float>(0, 0), Image<float>(0, 0)).has_value());
}

namespace {
// A backend that is wrong by one unit at one pixel of every non-empty output.
class OffByOneBackend final : public Backend {
 public:
  BackendKind kind() const noexcept override { return BackendKind::OpenCl; }
  std::string description() const override { return "deliberately wrong"; }
  Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& in) override {
    auto out = saliency::spatialFilterReference(in);
    if (!out.empty()) out.data()[out.pixelCount() / 2] += 1;
    return out;
  }
  Image<std::int64_t> saliencyResponse(const saliency::ResponseInput& in) override {
    return offByOne(saliency::saliencyResponseReference(in));
  }
  Image<std::uint8_t> localMaxima(const saliency::LocalMaximaInput& in) override {
    return offByOne(saliency::localMaximaReference(in));
  }
  Image<std::int64_t> hog3dBinning(const description::Hog3dInput& in) override {
    return offByOne(description::hog3dBinningReference(in));
  }
  Image<std::int64_t> nearestWord(const recognition::NearestWordInput& in) override {
    return offByOne(recognition::nearestWordReference(in));
  }
  Image<float> chiSquaredDistances(const recognition::ChiSquaredInput& in) override {
    auto out = recognition::chiSquaredReference(in);
    if (!out.empty()) out.data()[out.pixelCount() / 2] += 1.0f;
    return out;
  }

 private:
  template <class T>
  static Image<T> offByOne(Image<T> out) {
    if (!out.empty()) out.data()[out.pixelCount() / 2] ^= 1;
    return out;
  }
};
}  // namespace

// The harness's verdicts do not depend on a case's size: these two run the
// cases up to oclgrind's limit (every fixed shape, border, one-pixel and empty
// region, and the small random ones), not the 640x480 whole frames, which the
// OpenCL conformance tests run (test_conformance.cpp).
constexpr double kHarnessMaxOperations = 3e6;

TEST(ConformanceRun, ReportsEveryWrongCaseAndPassesOnlyEmptyOnes) {
  OffByOneBackend wrong;
  conformance::Options options;
  options.randomCases = 2;
  options.maxOperations = kHarnessMaxOperations;
  const auto reports = conformance::run(wrong, options);
  ASSERT_EQ(reports.size(), conformance::operationNames().size());
  for (const auto& op : reports) {
    EXPECT_FALSE(op.passed());
    for (const auto& c : op.cases) {
      if (c.bytesCompared == 0) continue;  // an empty output cannot differ
      EXPECT_FALSE(c.passed) << c.label;
      EXPECT_NE(c.mismatch.find("first difference at index"), std::string::npos) << c.mismatch;
    }
  }
}

TEST(ConformanceRun, TheReferenceAgreesWithItself) {
  auto cpu = makeCpuReferenceBackend();
  conformance::Options options;
  options.randomCases = 2;
  options.maxOperations = kHarnessMaxOperations;
  for (const auto& op : conformance::run(*cpu, options)) {
    EXPECT_TRUE(op.passed()) << op.operation;
    EXPECT_FALSE(op.cases.empty()) << op.operation;
  }
}

TEST(ConformanceRun, CasesOverTheOperationLimitAreSkippedAndCounted) {
  auto cpu = makeCpuReferenceBackend();
  for (const char* operation : {"recognition.chi_squared", "saliency.local_maxima"}) {
    conformance::Options all, limited;
    all.randomCases = limited.randomCases = 0;
    all.operation = limited.operation = operation;
    limited.maxOperations = kHarnessMaxOperations;  // what tools/oclgrind.sh runs
    const auto full = conformance::run(*cpu, all);
    const auto small = conformance::run(*cpu, limited);
    ASSERT_EQ(full.size(), 1u);
    ASSERT_EQ(small.size(), 1u);
    EXPECT_EQ(full[0].skipped, 0u);
    EXPECT_GT(small[0].skipped, 0u) << operation;  // the largest cases
    EXPECT_FALSE(small[0].cases.empty()) << operation;
    EXPECT_EQ(small[0].cases.size() + small[0].skipped, full[0].cases.size()) << operation;
  }
}
