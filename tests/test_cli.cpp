// The adhuc program as a user runs it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "adhuc/device.hpp"

namespace {

struct Result {
  int status = -1;
  std::string output;
};

Result run(const std::string& args, const std::string& env = {}) {
  const std::string cmd = env + " " + ADHUC_CLI_PATH + " " + args + " 2>&1";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

bool haveOpenCl() { return !adhuc::listOpenClDevices().devices.empty(); }

std::string emptyVendorDir() {
  const auto dir = std::filesystem::temp_directory_path() / "adhuc_no_icd_vendors";
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace

TEST(Cli, DevicesListsEveryOpenClDevice) {
  const Result r = run("devices");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const auto& d : adhuc::listOpenClDevices().devices)
    EXPECT_NE(r.output.find(d.name), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("runs: "), std::string::npos) << r.output;
}

TEST(Cli, ConformancePassesOnTheDevice) {
  if (!haveOpenCl()) GTEST_SKIP() << "no OpenCL device";
  const Result r = run("conformance --random-cases 4");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("PASS saliency.spatial_filter"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("device:    OpenCL"), std::string::npos) << r.output;
}

TEST(Cli, ConformanceOnAMissingDeviceFailsNamingTheDevicesThatExist) {
  const Result r = run("conformance --device opencl:99");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("there is no OpenCL device 99"), std::string::npos) << r.output;
  for (const auto& d : adhuc::listOpenClDevices().devices)
    EXPECT_NE(r.output.find(d.name), std::string::npos) << r.output;
}

TEST(Cli, NoOpenClPlatformMeansTheCpuPathSaidOutLoud) {
  // OCL_ICD_VENDORS points the ICD loader at a folder with no driver in it.
  const std::string env = "OCL_ICD_VENDORS=" + emptyVendorDir();
  const Result devices = run("devices", env);
  EXPECT_EQ(devices.status, 0) << devices.output;
  EXPECT_NE(devices.output.find("OpenCL: none"), std::string::npos) << devices.output;
  EXPECT_NE(
      devices.output.find("runs: CPU reference (scalar C++); chosen because no OpenCL platform"),
      std::string::npos)
      << devices.output;
  const Result conf = run("conformance", env);
  EXPECT_EQ(conf.status, 2) << conf.output;
  EXPECT_NE(conf.output.find("no OpenCL device"), std::string::npos) << conf.output;
}

TEST(Cli, BadArgumentsGetAUsageError) {
  EXPECT_EQ(run("--device tpu devices").status, 64);
  EXPECT_EQ(run("frobnicate").status, 64);
  EXPECT_EQ(run("conformance --seed x").status, 64);
  const Result env = run("devices", "ADHUC_DEVICE=gpu");
  EXPECT_EQ(env.status, 64) << env.output;
  EXPECT_NE(env.output.find("ADHUC_DEVICE"), std::string::npos) << env.output;
}

// The issue's own words: `adhuc sim --preset paper --seed 1 --out DIR` writes a
// dataset that `adhuc dataset check` accepts. A whole scene: about a minute.
TEST(CliLong, SimulatedSceneIsAcceptedByDatasetCheck) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("adhuc_cli_sim_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result sim = run("sim --preset paper --seed 1 --out " + dir.string());
  ASSERT_EQ(sim.status, 0) << sim.output;
  const Result check = run("dataset check " + dir.string());
  EXPECT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("1 sequences"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("color + depth"), std::string::npos) << check.output;
  std::filesystem::remove_all(dir);
}

TEST(Cli, DatasetCheckNamesTheDefect) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("adhuc_cli_bad_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "dataset.json") << "{\"format\": \"armi-dataset/1\", \"activities\": []}"; }
  const Result r = run("dataset check " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("dataset.json: activities: empty"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}
