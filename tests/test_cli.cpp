// The adhuc program as a user runs it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "adhuc/conformance.hpp"
#include "adhuc/device.hpp"
#include "adhuc/evaluation/paired_comparison.hpp"
#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "file_bytes.hpp"
#include "shared_data.hpp"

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
  // Up to oclgrind's limit: the command, not the device (the whole frames run
  // in test_conformance.cpp and in tools/test.sh's conformance step).
  const Result r = run("conformance --random-cases 4 --max-operations 3000000");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const auto& name : adhuc::conformance::operationNames())
    EXPECT_NE(r.output.find("PASS " + name), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("over --max-operations skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("device:    OpenCL"), std::string::npos) << r.output;
}

TEST(Cli, ConformanceListsTheOperations) {
  const Result r = run("conformance --list");
  EXPECT_EQ(r.status, 0) << r.output;
  std::string expected;
  for (const auto& name : adhuc::conformance::operationNames()) expected += name + "\n";
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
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
  // The scales are checked before any sequence is read; --cuboid-side is
  // only for the cuboids, --harris-side only for Laptev's corners.
  for (const char* scale : {"--sigma0 0", "--sigma0 -8", "--sigma0 nan", "--delta 0", "--delta 9",
                            "--cuboid-side 12", "--representation depth-cuboid --cuboid-side 0",
                            "--representation depth-cuboid --cuboid-side 52", "--harris-side 27",
                            "--representation depth-cuboid --harris-side 27",
                            "--representation depth-harris3d --harris-side 0",
                            "--representation depth-harris3d --harris-side 200"}) {
    const Result r =
        run(std::string("train sim:easy:3 --frames 10 -o /nonexistent/m.json ") + scale);
    EXPECT_EQ(r.status, 64) << scale << ": " << r.output;
  }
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

namespace {
std::filesystem::path cliTemp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("adhuc_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
}  // namespace

TEST(Cli, TrackWritesTracksAndPictures) {
  const auto dir = cliTemp("track");
  const Result r = run("track sim:easy:3 --frames 12 --out " + (dir / "t.json").string() +
                       " --draw " + (dir / "pics").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "t.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"format\": \"adhuc-tracks/1\""), std::string::npos);
  EXPECT_NE(text.find("\"frame\": 11"), std::string::npos);
  EXPECT_NE(text.find("\"id\": 1"), std::string::npos) << "someone is followed";
  EXPECT_NE(text.find("\"center\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "pics" / "s000_000011.png"));
  EXPECT_NE(r.output.find("ms per frame"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Cli, EvalTrackingReportsTheScoresAsMarkdownAndJson) {
  const auto dir = cliTemp("evaltrack");
  const Result r = run("eval-tracking sim:easy:3 --frames 20 --json " + (dir / "m.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* k : {"| precision | recall | MOTA | IDF1 |", "| hog |", "| tracking |"})
    EXPECT_NE(r.output.find(k), std::string::npos) << k << "\n" << r.output;
  std::ifstream in(dir / "m.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* k : {"\"precision\"", "\"recall\"", "\"mota\"", "\"idf1\"", "\"id_switches\"",
                        "\"ms_per_frame\"", "\"rejections\""})
    EXPECT_NE(text.find(k), std::string::npos) << k;
  // Without the HOG rejector, reporting at the first hit, some reports match
  // nobody: --false-reports lists each of them, one line per false positive.
  const Result f = run("eval-tracking sim:paper:2 --frames 30 --rejector none --confirm 1 --json " +
                       (dir / "f.json").string() + " --false-reports " + (dir / "f.csv").string());
  ASSERT_EQ(f.status, 0) << f.output;
  nlohmann::json scores;
  std::ifstream(dir / "f.json") >> scores;
  std::ifstream csv(dir / "f.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line.rfind("sequence,frame,id,shows,box_x", 0), 0u) << line;
  std::int64_t lines = 0;
  while (std::getline(csv, line)) {
    ++lines;
    EXPECT_EQ(line.rfind("sim:paper:2,", 0), 0u) << line;
  }
  EXPECT_GT(lines, 0);
  EXPECT_EQ(lines, scores.at("fp").get<std::int64_t>());
  // --births: each person's first report once, with the five HOG margins
  // it was confirmed on, none below the rejector's threshold, their mean at
  // least the birth margin.
  const Result b =
      run("eval-tracking sim:paper:2 --frames 30 --births " + (dir / "b.csv").string());
  ASSERT_EQ(b.status, 0) << b.output;
  std::ifstream births(dir / "b.csv");
  ASSERT_TRUE(std::getline(births, line));
  EXPECT_EQ(line, "sequence,frame,id,shows,false_report,hog_margins,mean_hog_margin");
  std::set<std::string> ids;
  while (std::getline(births, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 7u) << line;
    EXPECT_EQ(f[0], "sim:paper:2");
    EXPECT_TRUE(ids.insert(f[2]).second) << "born twice: " << line;
    EXPECT_TRUE(f[4] == "0" || f[4] == "1") << line;
    std::stringstream ms(f[5]);
    int n = 0;
    for (std::string v; std::getline(ms, v, ';'); ++n) EXPECT_GE(std::stod(v), 0.0) << line;
    EXPECT_EQ(n, 5) << line;
    EXPECT_GE(std::stod(f[6]), 0.3 - 1e-6) << line;
  }
  EXPECT_FALSE(ids.empty());
  // A margin above any score the players reach (about 1.5 here) leaves
  // them tentative: --birth-margin reaches the tracker, and no one is born.
  const Result none = run("eval-tracking sim:paper:2 --frames 30 --birth-margin 10 --births " +
                          (dir / "b10.csv").string());
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("birth margin: 10"), std::string::npos) << none.output;
  std::ifstream noBirths(dir / "b10.csv");
  ASSERT_TRUE(std::getline(noBirths, line));
  EXPECT_FALSE(std::getline(noBirths, line)) << "born despite the margin: " << line;
  std::filesystem::remove_all(dir);
}

TEST(Cli, TrackingCommandsRefuseBadInputByName) {
  Result r = run("track /nonexistent/place");
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.output.find("/nonexistent/place"), std::string::npos) << r.output;
  r = run("track sim:nopreset:1");
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.output.find("unknown preset 'nopreset'"), std::string::npos) << r.output;
  r = run("eval-tracking sim:easy:1 --rejector /nonexistent/model.json --frames 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("/nonexistent/model.json"), std::string::npos) << r.output;
  r = run("train-rejector sim:easy:1");
  EXPECT_EQ(r.status, 64);  // no -o
  for (const char* bad :
       {"--body-depth -1", "--last-person-merge x", "--last-person-merge 11", "--body-depth nan",
        "--hidden-birth -0.5", "--hidden-birth", "--sudden-growth 0.5", "--sudden-growth 101",
        "--birth-margin -0.1", "--birth-margin 11", "--birth-margin"}) {
    r = run(std::string("eval-tracking sim:easy:1 --frames 1 ") + bad);
    EXPECT_EQ(r.status, 64) << bad << ": " << r.output;
  }
}

// The person-aware cuts and merge and the tracker's hidden birth and birth margin
// (docs/localization.md) are set from the command line, 0 turning each off,
// and the run says what ran.
TEST(Cli, EvalTrackingSaysWhichPersonAwareStepsRan) {
  Result r = run("eval-tracking sim:easy:3 --frames 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("body depth cut: 0.5 m, last-person merge: 0.3 m, sudden-join cut: 3x, "
                          "contact slices: 3, fragments joined: 0.15, "
                          "hidden birth: 0.5 m, birth margin: 0.3"),
            std::string::npos)
      << r.output;
  // The birth margin is in the shipped model's score units: another model
  // gets it only when asked.
  for (const std::string rejector : {"opencv", "none"}) {
    r = run("eval-tracking sim:easy:3 --frames 2 --rejector " + rejector);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("hidden birth: 0.5 m, birth margin: off"), std::string::npos)
        << r.output;
  }
  r = run("eval-tracking sim:easy:3 --frames 2 --rejector opencv --birth-margin 0.25");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("birth margin: 0.25"), std::string::npos) << r.output;
  r =
      run("eval-tracking sim:easy:3 --frames 2 --rejector none --body-depth 0 "
          "--last-person-merge 0.25 --hidden-birth 0 --sudden-growth 0 --birth-margin 0 "
          "--contact-slices 0 --fragment-share 0");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("body depth cut: off, last-person merge: 0.25 m, sudden-join cut: off, "
                          "contact slices: off, fragments joined: off, "
                          "hidden birth: off, birth margin: off"),
            std::string::npos)
      << r.output;
}

TEST(Cli, TrainRejectorWritesAModelTheLocalizerTakes) {
  const auto dir = cliTemp("trainrej");
  const auto model = (dir / "rej.json").string();
  const Result r = run("train-rejector sim:paper:5 --split all --frames 60 --every 5 -o " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("positives"), std::string::npos) << r.output;
  const Result t = run("track sim:paper:5 --frames 3 --rejector " + model);
  EXPECT_EQ(t.status, 0) << t.output;
  EXPECT_NE(t.output.find("HOG rejector: trained on sim:paper:5"), std::string::npos) << t.output;
  // Without the option no negative comes from beside people; with it, on a
  // simulated source, it runs (how many there are depends on the scene).
  EXPECT_NE(r.output.find("(0 of them beside people)"), std::string::npos) << r.output;
  const Result b =
      run("train-rejector sim:paper:5 --split all --frames 60 --every 5 "
          "--negatives-beside-people -o " +
          model);
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("of them beside people"), std::string::npos) << b.output;
  // A source that does not say what its pixels show is refused by name.
  if (std::filesystem::exists(sharedData("pcl/five_people.pcd"))) {
    const Result p = run("train-rejector " + sharedData("pcl/five_people.pcd").string() +
                         " --split all --negatives-beside-people -o " + model);
    EXPECT_EQ(p.status, 64) << p.output;
    EXPECT_NE(p.output.find("five_people.pcd does not"), std::string::npos) << p.output;
  }
  // --depth: the depth-only frames' rejector, trained without color, taken
  // by --depth-rejector; a color model is refused there by name.
  const auto depthModel = (dir / "depth.json").string();
  const Result d = run("train-rejector depth-only:sim:paper:5 --split all --frames 60 --every 5 "
                       "--depth --name my-depth -o " +
                       depthModel);
  ASSERT_EQ(d.status, 0) << d.output;
  EXPECT_NE(d.output.find("depth-only frames' rejector"), std::string::npos) << d.output;
  const Result td = run("track depth-only:sim:paper:5 --frames 3 --depth-rejector " + depthModel);
  EXPECT_EQ(td.status, 0) << td.output;
  EXPECT_NE(td.output.find("depth-only rejector: my-depth"), std::string::npos) << td.output;
  const Result wrong = run("track depth-only:sim:paper:5 --frames 3 --depth-rejector " + model);
  EXPECT_EQ(wrong.status, 64) << wrong.output;
  EXPECT_NE(wrong.output.find("reads color"), std::string::npos) << wrong.output;
  std::filesystem::remove_all(dir);
}

// The baseline's sliding-window model: trained from a labelled source, taken
// by --baseline-model, named in what the run prints; a recognition model is
// run only with the window model its people were found with.
TEST(Cli, TrainBaselineWritesAModelTheBaselineTakes) {
  const auto dir = cliTemp("trainbase");
  const auto model = (dir / "windows.json").string();
  Result r = run("train-baseline sim:paper:5 --split all --frames 60 --every 5 -o " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("positives"), std::string::npos) << r.output;
  // The second round found hard negatives: "(N hard)" on the last line, N > 0.
  const auto last = r.output.rfind(" hard)");
  ASSERT_NE(last, std::string::npos) << r.output;
  const auto open = r.output.rfind('(', last);
  EXPECT_GT(std::stoi(r.output.substr(open + 1, last - open - 1)), 0) << r.output;
  r = run("track sim:paper:5 --frames 3 --localizer baseline --baseline-model " + model);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("model: windows trained on sim:paper:5"), std::string::npos) << r.output;
  r = run("track sim:paper:5 --frames 3 --localizer baseline");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("model: sim-windows"), std::string::npos) << r.output;
  r = run("track sim:paper:5 --frames 1 --localizer baseline --baseline-model /nonexistent/w.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("/nonexistent/w.json"), std::string::npos) << r.output;
  r = run("train-baseline sim:easy:1");
  EXPECT_EQ(r.status, 64);  // no -o
  // A recognition model whose people OpenCV's windows found, run with the
  // default window model: refused, naming both.
  nlohmann::json m;
  std::ifstream(std::filesystem::path(ADHUC_SOURCE_DIR) / "models" / "activity_sim.json") >> m;
  m["features"]["localizer"] = "baseline";
  m["features"]["baseline_model"] = "opencv";
  std::ofstream(dir / "baseline_model.json") << m.dump();
  r = run("eval sim:easy:3 --frames 2 --model " + (dir / "baseline_model.json").string());
  EXPECT_EQ(r.status, 64) << r.output;
  EXPECT_NE(r.output.find("window model 'opencv'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sim:easy:3 frame 0 has color"), std::string::npos) << r.output;
  // run refuses it the same way, with nothing on its output.
  r = run("run sim:easy:3 --frames 2 --model " + (dir / "baseline_model.json").string());
  EXPECT_EQ(r.status, 64) << r.output;
  EXPECT_NE(r.output.find("window model 'opencv'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\"frame\""), std::string::npos) << r.output;
  // The default window model's name with other weights (say, retrained
  // under the same name): the fingerprint tells them apart.
  m["features"]["baseline_model"] = adhuc::localization::simWindowModel()->name;
  m["features"]["baseline_model_fingerprint"] = "0123456789abcdef";
  std::ofstream(dir / "renamed_model.json") << m.dump();
  r = run("eval sim:easy:3 --frames 2 --model " + (dir / "renamed_model.json").string());
  EXPECT_EQ(r.status, 64) << r.output;
  EXPECT_NE(r.output.find("fingerprint 0123456789abcdef"), std::string::npos) << r.output;
  // With the default's own fingerprint it runs.
  m["features"]["baseline_model_fingerprint"] =
      adhuc::localization::simWindowModel()->fingerprint();
  std::ofstream(dir / "same_model.json") << m.dump();
  r = run("eval sim:easy:3 --frames 2 --model " + (dir / "same_model.json").string());
  EXPECT_EQ(r.status, 0) << r.output;
  std::filesystem::remove_all(dir);
}

// On depth-only frames the baseline never runs (the engine's localizer finds
// the people), so a model trained with other windows is not refused there:
// eval and run take it on UTD-MHAD, and refuse it on the first frame with
// color.
TEST(Cli, AWindowModelMismatchIsRefusedOnlyWhereTheBaselineRuns) {
  ADHUC_REQUIRE_SHARED_DATA("utd-mhad-a1-a13/Depth/a1_s1_t1_depth.mat");
  const auto dir = cliTemp("depthonlybaseline");
  std::filesystem::create_directories(dir / "Depth");
  for (const char* f : {"a1_s1_t1_depth.mat", "a1_s2_t1_depth.mat"})
    std::filesystem::create_symlink(sharedData(std::string("utd-mhad-a1-a13/Depth/") + f),
                                    dir / "Depth" / f);
  const auto data = (dir / "utd").string();
  Result r = run("import utd-mhad " + (dir / "Depth").string() + " " + data);
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json m;
  std::ifstream(std::filesystem::path(ADHUC_SOURCE_DIR) / "models" / "activity_sim.json") >> m;
  m["features"]["localizer"] = "baseline";
  m["features"]["baseline_model"] = "opencv";
  const auto model = (dir / "model.json").string();
  std::ofstream(model) << m.dump();
  r = run("eval " + data + " --frames 3 --model " + model);
  EXPECT_EQ(r.status, 0) << r.output;
  r = run("run " + data + " --frames 3 --model " + model);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"frame\":2"), std::string::npos) << r.output;
  // The same model and windows on frames with color: refused.
  r = run("eval sim:easy:3 --frames 2 --model " + model);
  EXPECT_EQ(r.status, 64) << r.output;
  EXPECT_NE(r.output.find("has color, where the baseline runs"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

TEST(Cli, FeaturesWritesEachPersonsFeaturesAndPictures) {
  const auto dir = cliTemp("features");
  const Result r = run("features sim:easy:3 --frames 40 --out " + (dir / "f.txt").string() +
                       " --draw " + (dir / "pics").string() + " --json " +
                       (dir / "s.json").string() + " --compare-whole-frame");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "f.txt");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("# adhuc-features/1:", 0), 0u) << header;
  ASSERT_TRUE(std::getline(in, line)) << "no feature in 40 frames of two people";
  // sequence frame person x y z response z_s side delta frames + 1920 values
  std::istringstream fields(line);
  std::size_t n = 0;
  for (std::string f; fields >> f;) ++n;
  EXPECT_EQ(n, 11u + 1920u) << line.substr(0, 200);
  std::ifstream js(dir / "s.json");
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  for (const char* k : {"\"features_per_person_frame\"", "\"inside_truth_box\"",
                        "\"whole_frame_cuboid\"", "\"ms_per_frame_features\""})
    EXPECT_NE(text.find(k), std::string::npos) << k;
  // The first frame with features: frames come out 9 frames late.
  bool picture = false;
  for (const auto& e : std::filesystem::directory_iterator(dir / "pics"))
    picture = picture || e.path().extension() == ".png";
  EXPECT_TRUE(picture);
  // Binary: a magic and fixed-size records (docs/formats.md).
  const Result b = run("features sim:easy:3 --frames 30 --no-descriptors --format binary --out " +
                       (dir / "f.bin").string());
  ASSERT_EQ(b.status, 0) << b.output;
  std::ifstream bin(dir / "f.bin", std::ios::binary);
  char magic[8] = {};
  bin.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), "ADHUCF01");
  std::filesystem::remove_all(dir);
}

TEST(Cli, FeaturesRefusesBadInputByName) {
  Result r = run("features /nonexistent/place");
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.output.find("/nonexistent/place"), std::string::npos) << r.output;
  r = run("features sim:easy:1 --format yaml");
  EXPECT_EQ(r.status, 64);
  r = run("features sim:easy:1 --format binary");  // binary needs a file
  EXPECT_EQ(r.status, 64);
  r = run("features sim:easy:1 --alpha 2 --frames 1");
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.output.find("alpha must be in [0, 1]"), std::string::npos) << r.output;
  r = run("features sim:easy:1 --threshold nope");
  EXPECT_EQ(r.status, 64);
}

// Table I in one run: two representations trained on the benchmark's first
// training scene and tested on its first test scene (tiny: the numbers mean
// nothing; the run, the table, the JSON and the chart are what is tested).
TEST(CliLong, CompareTrainsAndTestsEveryRepresentationInOneRun) {
  const auto dir = cliTemp("compare");
  const Result r =
      run("compare sim:benchmark --sequences 1 --frames 400 --words 16 --samples 5000 "
          "--representations adhuc,depth-cuboid --json " +
          (dir / "c.json").string() + " --chart " + (dir / "c.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| AdHuC (this engine) |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| depth-cuboid |"), std::string::npos) << r.output;
  std::ifstream in(dir / "c.json");
  const auto doc = nlohmann::json::parse(in);
  ASSERT_EQ(doc.at("representations").size(), 2u);
  EXPECT_EQ(doc["representations"][0].at("name"), "adhuc");
  EXPECT_EQ(doc["representations"][1].at("name"), "depth-cuboid");
  // Both on the people the engine finds (the default: features compared alone).
  EXPECT_EQ(doc["representations"][0].at("localizer"), "adhuc");
  EXPECT_EQ(doc["representations"][1].at("localizer"), "adhuc");
  for (const auto& rep : doc["representations"]) {
    EXPECT_TRUE(rep.at("per_activity").is_object());
    EXPECT_GE(rep.at("overall").get<double>(), 0.0);
    EXPECT_GT(rep.at("fps").get<double>(), 0.0);
    EXPECT_EQ(rep.at("outcomes").size(), rep.at("instances").get<std::size_t>());
  }
  // The second row paired with AdHuC's, instance by instance: the counts are
  // those of the two rows' outcomes (the same instances, in the same order).
  const auto& ours = doc["representations"][0]["outcomes"];
  const auto& theirs = doc["representations"][1]["outcomes"];
  ASSERT_EQ(ours.size(), theirs.size());
  int onlyOurs = 0, onlyTheirs = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_EQ(ours[i].at("sequence"), theirs[i].at("sequence"));
    EXPECT_EQ(ours[i].at("start"), theirs[i].at("start"));
    const bool a = ours[i].at("correct"), b = theirs[i].at("correct");
    onlyOurs += a && !b, onlyTheirs += !a && b;
  }
  EXPECT_FALSE(doc["representations"][0].contains("paired_with_adhuc"));
  const auto& paired = doc["representations"][1].at("paired_with_adhuc");
  EXPECT_EQ(paired.at("paired").get<std::size_t>(), ours.size());
  EXPECT_EQ(paired.at("only_adhuc_right").get<int>(), onlyOurs);
  EXPECT_EQ(paired.at("only_this_right").get<int>(), onlyTheirs);
  EXPECT_EQ(paired.at("mcnemar_exact_p").get<double>(),
            adhuc::evaluation::mcnemarExactP(onlyOurs, onlyTheirs));
  EXPECT_NE(r.output.find("paired with AdHuC"), std::string::npos) << r.output;
  // The same from the file, as for rows of separate runs.
  const Result p = run("paired " + (dir / "c.json").string() + " " + (dir / "c.json").string() +
                       " --rows adhuc,depth-cuboid");
  EXPECT_EQ(p.status, 0) << p.output;
  EXPECT_NE(p.output.find(std::to_string(onlyOurs) + " only adhuc right, " +
                          std::to_string(onlyTheirs) + " only depth-cuboid right"),
            std::string::npos)
      << p.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "c.png"));
  std::filesystem::remove_all(dir);
}

// Table I's protocol on request: the whole-frame representations take the
// people the baseline's HOG windows find, AdHuC its own; --localizer is not
// ignored by the recognition commands.
TEST(Cli, CompareWithThePapersLocalizersGivesTheBaselineToWholeFrameRepresentations) {
  const Result r =
      run("compare sim:benchmark --sequences 1 --frames 30 --words 16 --samples 500 "
          "--representations adhuc,depth-cuboid --localizer paper");
  EXPECT_NE(r.output.find("train: adhuc features, people found by the engine's localizer"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("train: depth-cuboid features, people found by the baseline HOG"),
            std::string::npos)
      << r.output;
  const Result bad = run("track sim:easy:3 --frames 3 --localizer paper");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--localizer needs adhuc or baseline"), std::string::npos)
      << bad.output;
}

// Rows of two runs' JSON files (eval's one row, a compare row by name)
// paired on the instances they share; bad files named with their field.
TEST(Cli, PairedComparesTwoRunsInstanceByInstance) {
  const auto dir = cliTemp("paired");
  auto outcome = [](const std::string& seq, int start, bool correct) {
    return nlohmann::json{{"sequence", seq},   {"person", 0},     {"start", start},
                          {"end", start + 89}, {"truth", "clap"}, {"predicted", "clap"},
                          {"correct", correct}};
  };
  nlohmann::json evalDoc{{"representation", "adhuc"}, {"outcomes", nlohmann::json::array()}};
  nlohmann::json other{{"name", "4d-lst"}, {"outcomes", nlohmann::json::array()}};
  // 12 instances: AdHuC alone right on 10, the other alone on 1, both on 1;
  // one more instance in each file only.
  for (int i = 0; i < 12; ++i) {
    evalDoc["outcomes"].push_back(outcome("s", 100 * i, i != 10));
    other["outcomes"].push_back(outcome("s", 100 * i, i >= 10));
  }
  evalDoc["outcomes"].push_back(outcome("t", 0, true));
  other["outcomes"].push_back(outcome("u", 0, true));
  nlohmann::json compareDoc{
      {"representations", {{{"name", "adhuc"}, {"outcomes", evalDoc["outcomes"]}}, other}}};
  std::ofstream(dir / "eval.json") << evalDoc.dump();
  std::ofstream(dir / "compare.json") << compareDoc.dump();
  Result r = run("paired " + (dir / "eval.json").string() + " " + (dir / "compare.json").string() +
                 " --rows adhuc,4d-lst");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("paired on 12 test instances (1 and 1 in one file only"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("10 only adhuc right, 1 only 4d-lst right"), std::string::npos)
      << r.output;
  // 2 * (1 + 11) / 2^11 = 0.01171875
  EXPECT_NE(r.output.find("p = 0.0117"), std::string::npos) << r.output;
  // A compare file of two rows needs --rows.
  r = run("paired " + (dir / "eval.json").string() + " " + (dir / "compare.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("more than one row (adhuc, 4d-lst)"), std::string::npos) << r.output;
  // A file written before outcomes were, and a bad outcome, by field.
  std::ofstream(dir / "old.json") << nlohmann::json{{"representation", "adhuc"}}.dump();
  r = run("paired " + (dir / "old.json").string() + " " + (dir / "eval.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("old.json: outcomes: missing"), std::string::npos) << r.output;
  evalDoc["outcomes"][3].erase("start");
  std::ofstream(dir / "bad.json") << evalDoc.dump();
  r = run("paired " + (dir / "bad.json").string() + " " + (dir / "eval.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("bad.json: outcomes[3]"), std::string::npos) << r.output;
  r = run("paired /nonexistent/a.json " + (dir / "eval.json").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/a.json: cannot be read"), std::string::npos) << r.output;
  r = run("paired " + (dir / "eval.json").string());
  EXPECT_EQ(r.status, 64) << r.output;
  std::filesystem::remove_all(dir);
}

TEST(Cli, CompareRefusesASourceWithoutASplit) {
  const Result r = run("compare sim:easy:3 --frames 10");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("has no training/test split"), std::string::npos) << r.output;
  const Result bad = run("compare sim:benchmark --representations adhuc,harris3d");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("unknown representation 'harris3d'"), std::string::npos) << bad.output;
}

TEST(CliLong, TrainThenEvalGivesTableOneAndAModelFile) {
  const auto dir = cliTemp("traineval");
  const auto model = (dir / "m.json").string();
  const Result t = run("train sim:easy:3 --split all --frames 420 --words 16 -o " + model);
  ASSERT_EQ(t.status, 0) << t.output;
  EXPECT_NE(t.output.find("cross-validation accuracy"), std::string::npos) << t.output;
  const Result e = run("eval sim:easy:3 --split all --frames 420 --model " + model + " --json " +
                       (dir / "e.json").string() + " --confusion " + (dir / "c.png").string());
  ASSERT_EQ(e.status, 0) << e.output;
  EXPECT_NE(e.output.find("| approach |"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("| overall | frame rate |"), std::string::npos) << e.output;
  std::ifstream in(dir / "e.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* k : {"\"overall\"", "\"per_activity\"", "\"instances\"", "\"fps\""})
    EXPECT_NE(text.find(k), std::string::npos) << k;
  EXPECT_TRUE(std::filesystem::exists(dir / "c.png"));
  // Streaming: a JSON line per frame, each person with an activity once
  // features have come (9 frames late).
  const Result r = run("run sim:easy:3 --frames 40 --model " + model + " --json " +
                       (dir / "r.jsonl").string() + " --video " + (dir / "r.avi").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream rl(dir / "r.jsonl");
  std::string line, last;
  int lines = 0;
  while (std::getline(rl, line)) ++lines, last = line;
  EXPECT_EQ(lines, 40);
  EXPECT_NE(last.find("\"activity\":\""), std::string::npos) << last;
  EXPECT_GT(std::filesystem::file_size(dir / "r.avi"), 10000u);
  const Result bad = run("eval sim:easy:3 --model /nonexistent/m.json");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.output.find("/nonexistent/m.json"), std::string::npos) << bad.output;
  std::filesystem::remove_all(dir);
}

// The README's main job, shortened: the shipped model on a simulated scene.
TEST(Cli, DemoWritesAnAnnotatedVideoWithTheShippedModel) {
  const auto dir = cliTemp("demo");
  const Result r = run("demo --frames 20 --video " + (dir / "d.avi").string() + " --json " +
                       (dir / "d.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(std::filesystem::file_size(dir / "d.avi"), 10000u);
  std::ifstream in(dir / "d.jsonl");
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 20);
  EXPECT_NE(r.output.find("shipped model"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

// A device that fails mid-run (ADHUC_OPENCL_FAULT makes the 200th enqueue
// fail): by default the command stops with the device's error; with
// --on-device-error cpu it says so and writes exactly the features the CPU
// reference writes.
TEST(Cli, ADeviceFailingMidRunStopsOrHandsOverToTheCpuWithTheSameOutput) {
  if (!haveOpenCl()) GTEST_SKIP() << "no OpenCL device";
  const auto dir = cliTemp("device_fault");
  const std::string common = "features sim:easy:3 --frames 40 --out ";
  const Result cpu = run("--device cpu " + common + (dir / "cpu.txt").string());
  ASSERT_EQ(cpu.status, 0) << cpu.output;
  const Result stop = run("--device opencl " + common + (dir / "stop.txt").string(),
                          "ADHUC_OPENCL_FAULT=enqueue:200");
  EXPECT_NE(stop.status, 0) << stop.output;
  EXPECT_NE(stop.output.find("CL_OUT_OF_RESOURCES"), std::string::npos) << stop.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "stop.txt"));  // nothing half-written
  const Result cont =
      run("--device opencl --on-device-error cpu " + common + (dir / "cont.txt").string(),
          "ADHUC_OPENCL_FAULT=enqueue:200");
  ASSERT_EQ(cont.status, 0) << cont.output;
  EXPECT_NE(cont.output.find("CPU reference"), std::string::npos) << cont.output;
  auto text = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_TRUE(text(dir / "cont.txt") == text(dir / "cpu.txt"));
  EXPECT_GT(text(dir / "cpu.txt").size(), 1000u);
  std::filesystem::remove_all(dir);
}

// A representation that cannot be trained (here: 5 frames give no feature)
// is reported and skipped, and the next one is still tried.
TEST(Cli, CompareSkipsWhatCannotBeTrainedAndTriesTheRest) {
  const Result r =
      run("compare sim:benchmark --sequences 1 --frames 5 --representations adhuc,depth-cuboid");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("compare: adhuc: skipped: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("compare: depth-cuboid: skipped: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no representation could be trained"), std::string::npos) << r.output;
}

// A live stream (--pace): every frame is answered or counted as dropped, and
// the counts agree between the JSON lines, the summary and the --stats log.
// (Whether frames are dropped depends on the machine; that the oldest are,
// and counted, is FrameFeed.ALiveStreamDropsTheOldestFramesAndCountsThem.)
TEST(Cli, ALiveStreamAnswersOrCountsEveryFrame) {
  const auto dir = cliTemp("live");
  const auto stats = dir / "s.csv";
  const Result r =
      run("--device cpu run sim:easy:3 --pace 1000 --queue 2 --total-frames 120 --json " +
          (dir / "r.jsonl").string() + " --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "r.jsonl");
  std::int64_t previous = -1, lines = 0, dropped = -1;
  for (std::string line; std::getline(in, line); ++lines) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_GT(j.at("frame").get<std::int64_t>(), previous);  // in order
    previous = j.at("frame").get<std::int64_t>();
    dropped = j.at("dropped").get<std::int64_t>();
  }
  EXPECT_EQ(lines + dropped, 120);
  EXPECT_NE(r.output.find("; " + std::to_string(120 - lines) + " of 120 frames dropped"),
            std::string::npos)
      << r.output;
  std::ifstream csv(stats);
  std::string header, row, last;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("elapsed_s,frames_read,frames_processed,dropped,", 0), 0u) << header;
  while (std::getline(csv, row)) last = row;
  std::stringstream fields(last);
  std::vector<std::string> f;
  for (std::string v; std::getline(fields, v, ',');) f.push_back(v);
  ASSERT_GE(f.size(), 4u) << last;
  EXPECT_EQ(f[1], "120");
  EXPECT_EQ(f[2], std::to_string(lines));
  EXPECT_EQ(f[3], std::to_string(120 - lines));
  std::filesystem::remove_all(dir);
}

// `run --threads 2` overlaps localization of the next frame with features of
// this one: its JSON lines are those of one thread, every line of the
// documented format (docs/formats.md); other counts are refused.
TEST(Cli, RunWithTwoThreadsWritesTheOneThreadLines) {
  const auto dir = cliTemp("threads");
  const std::string common = "run sim:paper:3 --frames 45 --json ";
  const Result one = run(common + (dir / "one.jsonl").string());
  ASSERT_EQ(one.status, 0) << one.output;
  const Result two = run(common + (dir / "two.jsonl").string() + " --threads 2");
  ASSERT_EQ(two.status, 0) << two.output;
  EXPECT_NE(two.output.find("2 threads"), std::string::npos) << two.output;
  auto lines = [](const std::filesystem::path& p) {
    std::vector<std::string> out;
    std::ifstream in(p);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  const auto a = lines(dir / "one.jsonl"), b = lines(dir / "two.jsonl");
  ASSERT_EQ(a.size(), 45u);
  EXPECT_EQ(a, b);
  bool activity = false;
  for (const auto& l : a) {
    const auto j = nlohmann::json::parse(l);
    EXPECT_EQ(j.at("format"), "adhuc-run/2");
    for (const auto& p : j.at("people")) {
      EXPECT_TRUE(p.contains("window_fill") && p.contains("window_features")) << l;
      activity = activity || !p.at("activity").is_null();
    }
  }
  EXPECT_TRUE(activity) << "nobody's activity in 45 frames of sim:paper:3";
  EXPECT_EQ(run("run sim:paper:3 --frames 2 --threads 3").status, 64);
  std::filesystem::remove_all(dir);
}

// ---- the whole command line, checked before any work -----------------------------

// An output that resolves to an input (the same name, "..", a symlink, a hard
// link), a file inside an input folder, or a folder that holds an input: a
// usage error naming both, before anything is read or written, and the input
// left as it was.
TEST(Cli, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  namespace fs = std::filesystem;
  const auto dir = cliTemp("outin");
  const fs::path in = dir / "in.pcd", model = dir / "model.json", folder = dir / "frames";
  std::ofstream(in) << "the user's cloud";
  std::ofstream(model) << "the user's model";
  fs::create_directories(folder / "sub");
  std::ofstream(folder / "frame_1.pcd") << "a frame";
  fs::create_symlink(in, dir / "link.pcd");
  fs::create_hard_link(in, dir / "hard.pcd");
  struct Case {
    std::string args, expect;
  };
  const std::string d = dir.string();
  for (const Case& c : std::vector<Case>{
           {"track " + d + "/in.pcd --out " + d + "/in.pcd", "is the input"},
           {"track " + d + "/in.pcd --out " + d + "/frames/../in.pcd", "is the input"},
           {"track " + d + "/in.pcd --out " + d + "/link.pcd", "is the input"},
           {"track " + d + "/in.pcd --out " + d + "/hard.pcd", "is the input"},
           {"eval sim:easy:1 --model " + d + "/model.json --json " + d + "/model.json",
            "is the input"},
           {"track " + d + "/frames --out " + d + "/frames/sub/tracks.json", "lies inside the input"},
           {"features " + d + "/frames --draw " + d + "/frames/pictures", "lies inside the input"},
           {"import utd-mhad " + d + "/frames " + d, "holds the input"},
       }) {
    SCOPED_TRACE(c.args);
    const Result r = run(c.args);
    EXPECT_EQ(r.status, 64) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("refusing"), std::string::npos) << r.output;
  }
  EXPECT_EQ(fileBytes(in), "the user's cloud");
  EXPECT_EQ(fileBytes(model), "the user's model");
  EXPECT_TRUE(fs::is_symlink(dir / "link.pcd"));
  EXPECT_EQ(fileBytes(folder / "frame_1.pcd"), "a frame");
  EXPECT_FALSE(fs::exists(folder / "sub" / "tracks.json"));
  EXPECT_FALSE(fs::exists(folder / "pictures"));
  // Beside the input is fine (the check is not a refusal of every output).
  const Result ok = run("track sim:easy:1 --frames 2 --out " + d + "/tracks.json");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// Results on a full standard output are an error, not an exit 0 with nothing.
TEST(Cli, AFullStandardOutputIsAnError) {
  for (const std::string args : {"version", "track sim:easy:1 --frames 2"}) {
    SCOPED_TRACE(args);
    // stderr to the pipe first, then stdout to the full device.
    const std::string cmd = std::string(ADHUC_CLI_PATH) + " " + args + " 2>&1 >/dev/full";
    FILE* p = ::popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    const int st = ::pclose(p);
    ASSERT_TRUE(WIFEXITED(st)) << out;
    EXPECT_EQ(WEXITSTATUS(st), 1) << out;
    EXPECT_NE(out.find("writing to standard output failed"), std::string::npos) << out;
  }
}

// An argument that is not UTF-8 (a path's bytes) is refused at the start,
// naming it, instead of failing in the JSON writer after all the work.
TEST(Cli, AnArgumentThatIsNotUtf8IsRefusedNamingIt) {
  const Result r = run("track \"$(printf 'caf\\351.pcd')\" --out /dev/null");
  EXPECT_EQ(r.status, 64) << r.output;
  EXPECT_NE(r.output.find("argument 2 ('caf\\xe9.pcd') is not UTF-8"), std::string::npos)
      << r.output;
}
