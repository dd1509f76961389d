// The adhuc program's outputs that are not plain new files (symlinks,
// devices, FIFOs, process substitution, '-'), and the option values and
// combinations it refuses up front (docs/reliability.md, issue 30's classes
// 3 and 7).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "adhuc/error.hpp"
#include "adhuc/files.hpp"
#include "file_bytes.hpp"

namespace fs = std::filesystem;

namespace {

struct SplitOutput {
  int status = -1;
  std::string out, err;
};

// Runs `adhuc ARGS` through bash (process substitution needs it), stdout and
// stderr apart.
SplitOutput runAdhuc(const std::string& args, const fs::path& dir) {
  const fs::path errFile = dir / "stderr.txt";
  std::string inner = std::string(ADHUC_CLI_PATH) + " " + args + " 2>" + errFile.string(), quoted;
  for (const char c : inner) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string cmd = "bash -c '" + quoted + "'";
  SplitOutput r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(errFile);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

fs::path scratch(const std::string& name) {
  const auto dir =
      fs::temp_directory_path() / ("adhuc_outputs_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool isTracks(const std::string& text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  return !j.is_discarded() && j.value("format", "") == "adhuc-tracks/1";
}

const std::string kTrack = "track sim:easy:1 --frames 2";

}  // namespace

// A symlink is followed: its target gets the result, the link stays a link;
// a dangling link's target is created.
TEST(CliOutputs, ASymlinkIsFollowedAndKept) {
  const auto dir = scratch("symlink");
  std::ofstream(dir / "real.json") << "old";
  fs::create_symlink("real.json", dir / "link.json");
  fs::create_symlink("made.json", dir / "dangling.json");
  for (const char* name : {"link.json", "dangling.json"}) {
    const SplitOutput r = runAdhuc(kTrack + " --out " + (dir / name).string(), dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.json"));
  EXPECT_TRUE(isTracks(fileBytes(dir / "real.json")));
  EXPECT_TRUE(isTracks(fileBytes(dir / "made.json")));
  fs::remove_all(dir);
}

// A character device, a FIFO and process substitution (/dev/fd/N) are
// written through, never replaced by a regular file.
TEST(CliOutputs, DevicesFifosAndDescriptorsAreWrittenThrough) {
  const auto dir = scratch("through");
  SplitOutput r = runAdhuc(kTrack + " --out /dev/null", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));

  const fs::path fifo = dir / "results.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string read;
  std::thread reader([&] { read = fileBytes(fifo); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the reader opens first
  r = runAdhuc(kTrack + " --out " + fifo.string(), dir);
  reader.join();
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(isTracks(read)) << read.substr(0, 200);
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));

  // Process substitution: what the command wrote arrives through the pipe.
  const fs::path copy = dir / "through_pipe.json";
  r = runAdhuc(kTrack + " --out >(cat > " + copy.string() + ")", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  for (int i = 0; i < 50 && !isTracks(fileBytes(copy)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(isTracks(fileBytes(copy)));
  fs::remove_all(dir);
}

// A FIFO that nobody reads is an error at once, not a hang; a folder as a
// file output is refused naming it.
TEST(CliOutputs, AFifoWithoutReaderAndAFolderAreErrors) {
  const auto dir = scratch("noreader");
  const fs::path fifo = dir / "nobody.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  SplitOutput r = runAdhuc(kTrack + " --out " + fifo.string(), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("no process is reading"), std::string::npos) << r.err;
  fs::create_directories(dir / "folder");
  r = runAdhuc(kTrack + " --out " + (dir / "folder").string(), dir);
  EXPECT_EQ(r.status, 64) << r.err;
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_directory(dir / "folder"));
  fs::remove_all(dir);
}

// '-': the output on standard output, and the command's report on standard
// error, so that the output can be piped on.
TEST(CliOutputs, DashIsStandardOutputAndTheReportMovesToStandardError) {
  const auto dir = scratch("dash");
  SplitOutput r = runAdhuc(kTrack + " --out -", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(isTracks(r.out)) << r.out.substr(0, 200);
  // eval prints its table on stdout; with --json - the table goes to stderr.
  r = runAdhuc("eval sim:easy:1 --frames 40 --model " + std::string(ADHUC_SOURCE_DIR) +
                   "/models/activity_sim.json" + " --json -",
               dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out.substr(0, 300);
  EXPECT_NE(r.err.find("| AdHuC"), std::string::npos) << r.err;
  r = runAdhuc("sim --preset easy --preview -", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.substr(1, 3), "PNG");
  fs::remove_all(dir);
}

// Refused before any work, naming the option and what is allowed: values
// out of range (never clamped, never wrapped), empty names, pictures OpenCV
// cannot write, contradictory options.
TEST(CliOutputs, BadValuesAndContradictionsAreRefusedUpFront) {
  const auto dir = scratch("values");
  struct Case {
    std::string args, expect;
  };
  const std::string d = dir.string();
  for (const Case& c : std::vector<Case>{
           {"run sim:easy:1 --frames 18446744073709551616", "--frames needs an integer from 1 to"},
           {"run sim:easy:1 --frames 0", "--frames needs an integer from 1 to"},
           {"run sim:easy:1 --frames -3", "--frames needs an integer from 1 to"},
           {"run sim:easy:1 --pace 0", "--pace needs an integer from 1 to 10000"},
           {"run sim:easy:1 --queue 0", "--queue needs an integer from 1 to 1000"},
           {"run sim:easy:1 --window 99999999999", "--window needs an integer from 1 to 100000"},
           {"sim --players 99999999999", "--players needs an integer from 0 to 8"},
           {"train sim:easy:1 -o " + d + "/m.json --words 1", "--words needs an integer from 2"},
           {"track sim:easy:1 --out ''", "--out needs a name, got an empty one"},
           {"sim --out " + d + "/ds --preview " + d + "/p.png", "give one"},
           {"sim --preview " + d + "/p.xyz", "cannot write a picture named '.xyz'"},
           {"sim --benchmark --seed 4 --out " + d + "/b", "do not apply"},
           {"sim --preview-frames 1,2", "--preview-frames needs --preview"},
           {"run sim:easy:1 --json - --video -", "only one output can go to standard output"},
           {"sim --out -", "cannot be one"},
           {"run sim:easy:1 --stats -", "results go to standard output"},
           {"features sim:easy:1 --json -", "results go to standard output"},
           {"compare sim:easy:1 --chart " + d + "/chart.svg", "cannot write a picture"},
       }) {
    SCOPED_TRACE(c.args);
    const SplitOutput r = runAdhuc(c.args, dir);
    EXPECT_EQ(r.status, 64) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "ds"));
  EXPECT_FALSE(fs::exists(dir / "m.json"));
  fs::remove_all(dir);
}

// A source that is a device (here a .pcd symlink to one) or a FIFO is named
// as such, not reported as a folder that cannot be listed.
TEST(CliOutputs, ASourceThatIsADeviceIsNamed) {
  const auto dir = scratch("devsource");
  fs::create_symlink("/dev/null", dir / "cloud.pcd");
  ASSERT_EQ(::mkfifo((dir / "frames.pcd").c_str(), 0600), 0);
  SplitOutput r = runAdhuc("track " + (dir / "cloud.pcd").string(), dir);
  EXPECT_EQ(r.status, 64) << r.err;
  EXPECT_NE(r.err.find("cloud.pcd': a character device"), std::string::npos) << r.err;
  r = runAdhuc("track " + (dir / "frames.pcd").string(), dir);
  EXPECT_EQ(r.status, 64) << r.err;
  EXPECT_NE(r.err.find("frames.pcd': a FIFO"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

// The library's rule (include/adhuc/files.hpp) without the program.
TEST(CliOutputs, ResolveOutputSaysHowEachPathIsWritten) {
  const auto dir = scratch("resolve");
  using adhuc::OutputKind;
  std::ofstream(dir / "file") << "x";
  fs::create_symlink("file", dir / "link");
  EXPECT_EQ(adhuc::resolveOutput("-").kind, OutputKind::StandardOutput);
  EXPECT_EQ(adhuc::resolveOutput(dir / "new").kind, OutputKind::Replace);
  const auto link = adhuc::resolveOutput(dir / "link");
  EXPECT_EQ(link.kind, OutputKind::Replace);
  EXPECT_EQ(link.path, fs::canonical(dir / "file"));
  EXPECT_EQ(adhuc::resolveOutput("/dev/null").kind, OutputKind::WriteThrough);
  EXPECT_EQ(adhuc::resolveOutput("/dev/fd/1").kind, OutputKind::WriteThrough);
  EXPECT_THROW(adhuc::resolveOutput(dir), adhuc::InvalidArgument);
  EXPECT_THROW(adhuc::resolveOutput(""), adhuc::InvalidArgument);
  // Written through, a device is left a device.
  adhuc::writeFileAtomically("/dev/null", "nothing");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  fs::remove_all(dir);
}

// Names found inside an input folder (not given as arguments) may be any
// bytes: they name no output, so a folder holding one still gives valid
// JSON (sequences are named by the argument and dataset.json's ids).
TEST(CliOutputs, AFileNameThatIsNotUtf8InsideAFolderStillGivesValidJson) {
  const auto dir = scratch("bytes");
  fs::create_directories(dir / "clouds");
  {
    std::ofstream out(dir / "clouds" / "\xff\xfe.pcd");
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 32\n"
           "HEIGHT 24\nPOINTS 768\nDATA ascii\n";
    for (int v = 0; v < 24; ++v)
      for (int u = 0; u < 32; ++u)  // a wall 2 m away, seen by a 40-pixel focal length
        out << (u - 15.5) * 2.0 / 40.0 << " " << (v - 11.5) * 2.0 / 40.0 << " 2\n";
  }
  const SplitOutput r = runAdhuc(
      "track " + (dir / "clouds").string() + " --out " + (dir / "tracks.json").string(), dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(isTracks(fileBytes(dir / "tracks.json")));
  fs::remove_all(dir);
}
