// The OpenCL layer: errors by name, build logs, the program cache, the
// embedded sources.
#include <gtest/gtest.h>

#include "adhuc/error.hpp"
#include "opencl/embedded_kernels.hpp"
#include "opencl/runtime.hpp"

using namespace adhuc;

TEST(OpenClErrors, AreNamed) {
  EXPECT_STREQ(openClErrorName(CL_INVALID_WORK_GROUP_SIZE), "CL_INVALID_WORK_GROUP_SIZE");
  EXPECT_STREQ(openClErrorName(CL_BUILD_PROGRAM_FAILURE), "CL_BUILD_PROGRAM_FAILURE");
  EXPECT_STREQ(openClErrorName(-1001), "CL_PLATFORM_NOT_FOUND_KHR");
  EXPECT_STREQ(openClErrorName(-12345), "unknown OpenCL error");
  try {
    opencl::check(CL_INVALID_KERNEL_ARGS, "clEnqueueNDRangeKernel");
    FAIL();
  } catch (const OpenClError& e) {
    EXPECT_STREQ(e.what(), "clEnqueueNDRangeKernel: CL_INVALID_KERNEL_ARGS (-52)");
    EXPECT_EQ(e.code(), CL_INVALID_KERNEL_ARGS);
  }
}

TEST(EmbeddedKernels, StartWithTheContractPragmaAndCarryTheSharedHeader) {
  const auto& sources = opencl::embeddedKernelSources();
  ASSERT_FALSE(sources.empty());
  for (const auto& s : sources) {
    SCOPED_TRACE(std::string(s.name));
    EXPECT_TRUE(s.source.starts_with("#pragma OPENCL FP_CONTRACT OFF"));
    EXPECT_EQ(s.source.find("#include \"adhuc/kernel_abi.h\""), std::string_view::npos);
    EXPECT_NE(s.source.find("ADHUC_KERNEL_ABI_H"), std::string_view::npos);
  }
}

class OpenClContext : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string problem;
    devices_ = opencl::enumerateDevices(problem);
    if (devices_.empty()) GTEST_SKIP() << problem;
    ctx_ = std::make_unique<opencl::Context>(devices_.front());
  }
  std::vector<opencl::DeviceEntry> devices_;
  std::unique_ptr<opencl::Context> ctx_;
};

TEST_F(OpenClContext, BuildFailureCarriesTheCompilerLog) {
  try {
    ctx_->program("broken",
                  "#pragma OPENCL FP_CONTRACT OFF\n__kernel void k() { undeclared_thing = 1; }\n");
    FAIL() << "a broken program built";
  } catch (const ProgramBuildError& e) {
    EXPECT_EQ(e.code(), CL_BUILD_PROGRAM_FAILURE);
    EXPECT_NE(e.buildLog().find("undeclared_thing"), std::string::npos) << e.buildLog();
    EXPECT_NE(std::string(e.what()).find("program 'broken'"), std::string::npos) << e.what();
  }
}

TEST_F(OpenClContext, ProgramsAreBuiltOncePerContext) {
  const cl_program a = ctx_->embeddedProgram("spatial_filter");
  const cl_program b = ctx_->embeddedProgram("spatial_filter");
  EXPECT_EQ(a, b);
  EXPECT_EQ(ctx_->cachedProgramCount(), 1u);
  EXPECT_EQ(ctx_->kernel("spatial_filter", "spatial_filter_x"),
            ctx_->kernel("spatial_filter", "spatial_filter_x"));
  EXPECT_THROW(ctx_->embeddedProgram("no_such_program"), Error);
  EXPECT_THROW(ctx_->kernel("spatial_filter", "no_such_kernel"), OpenClError);
}
