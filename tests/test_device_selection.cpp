#include <gtest/gtest.h>

#include <cstdlib>

#include "adhuc/backend.hpp"
#include "adhuc/device.hpp"

using adhuc::DeviceSelection;
using Kind = adhuc::DeviceSelection::Kind;

TEST(DeviceSelection, ParsesEveryAcceptedForm) {
  EXPECT_EQ(DeviceSelection::parse("cpu").kind, Kind::Cpu);
  EXPECT_EQ(DeviceSelection::parse("auto").kind, Kind::Auto);
  EXPECT_EQ(DeviceSelection::parse("opencl").kind, Kind::OpenCl);
  EXPECT_FALSE(DeviceSelection::parse("opencl").index.has_value());
  const auto s = DeviceSelection::parse("opencl:12");
  EXPECT_EQ(s.kind, Kind::OpenCl);
  EXPECT_EQ(s.index, 12);
  EXPECT_EQ(s.toString(), "opencl:12");
}

TEST(DeviceSelection, RejectsAnythingElseNamingTheText) {
  for (const char* bad :
       {"", "gpu", "opencl:", "opencl:-1", "opencl:1x", "CPU", "opencl:99999999999"}) {
    try {
      DeviceSelection::parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const adhuc::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(bad) + "'"), std::string::npos)
          << e.what();
    }
  }
}

TEST(DeviceSelection, EnvironmentVariableIsReadAndValidated) {
  ::setenv(DeviceSelection::kEnvironmentVariable, "cpu", 1);
  EXPECT_EQ(DeviceSelection::fromEnvironment().kind, Kind::Cpu);
  ::setenv(DeviceSelection::kEnvironmentVariable, "opencl:3", 1);
  EXPECT_EQ(DeviceSelection::fromEnvironment().index, 3);
  ::setenv(DeviceSelection::kEnvironmentVariable, "tpu", 1);
  EXPECT_THROW(DeviceSelection::fromEnvironment(), adhuc::InvalidArgument);
  ::unsetenv(DeviceSelection::kEnvironmentVariable);
  EXPECT_EQ(DeviceSelection::fromEnvironment().kind, Kind::Auto);
}

TEST(MakeBackend, CpuIsTheReference) {
  const auto b = adhuc::makeBackend(DeviceSelection::parse("cpu"));
  EXPECT_EQ(b->kind(), adhuc::BackendKind::CpuReference);
  EXPECT_NE(b->description().find("CPU reference"), std::string::npos);
}

TEST(MakeBackend, AutoNeverThrowsAndSaysWhatRuns) {
  const auto b = adhuc::makeBackend({});
  ASSERT_NE(b, nullptr);
  if (adhuc::listOpenClDevices().devices.empty()) {
    EXPECT_EQ(b->kind(), adhuc::BackendKind::CpuReference);
    EXPECT_NE(b->description().find("chosen because"), std::string::npos) << b->description();
  } else {
    EXPECT_EQ(b->kind(), adhuc::BackendKind::OpenCl);
    EXPECT_NE(b->description().find("OpenCL 0"), std::string::npos) << b->description();
  }
}

TEST(MakeBackend, MissingDeviceIndexListsTheDevicesThatExist) {
  try {
    adhuc::makeBackend(DeviceSelection::parse("opencl:99"));
    FAIL() << "opencl:99 accepted";
  } catch (const adhuc::DeviceNotFound& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("opencl:99"), std::string::npos) << m;
    const auto listing = adhuc::listOpenClDevices();
    for (const auto& d : listing.devices) EXPECT_NE(m.find(d.name), std::string::npos) << m;
    if (listing.devices.empty()) {
      EXPECT_NE(m.find("none"), std::string::npos) << m;
    }
  }
}
