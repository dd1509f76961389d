// Faults while writing: a full disk (the write fails part-way) or a killed
// process must leave the previous file or dataset intact, never half a new
// one. The full disk is real, not simulated: a child process runs the write
// under RLIMIT_FSIZE, so the kernel refuses the bytes past the limit (EFBIG)
// exactly as a full file system does (ENOSPC) at the same write() call.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "adhuc/backend.hpp"
#include "adhuc/files.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/openni2.hpp"
#include "file_bytes.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {

// Runs `write` in a child process allowed to write at most `limitBytes` per
// file. The child exits 0 when `write` threw an adhuc::Error whose message
// names `file`, 1 when it did not throw, 2 on a message without the name,
// 3 on any other exception.
int writeWithFullDisk(rlim_t limitBytes, const fs::path& file, const std::function<void()>& write) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // the write then fails with EFBIG instead of killing us
    const rlimit lim{limitBytes, limitBytes};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int code = 1;
    try {
      write();
    } catch (const Error& e) {
      code = std::string(e.what()).find(file.string()) == std::string::npos ? 2 : 0;
    } catch (...) {
      code = 3;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(FullDisk, ARejectorModelSaveLeavesThePreviousFile) {
  TempDir tmp;
  const fs::path file = tmp.path / "rejector.json";
  localization::HogModel old = localization::HogModel::openCvPedestrian();
  old.name = "old";
  old.save(file);
  const std::string before = fileBytes(file);
  localization::HogModel next = *localization::HogModel::simDefault();
  next.name = "next";
  ASSERT_GT(next.toJson().size(), 4096u);
  EXPECT_EQ(writeWithFullDisk(4096, file, [&] { next.save(file); }), 0);
  EXPECT_EQ(fileBytes(file), before);
  EXPECT_EQ(namesIn(tmp.path), std::vector<std::string>{"rejector.json"});  // no temporary left
  next.save(file);  // with room, it is replaced
  EXPECT_EQ(localization::HogModel::load(file).name, "next");
}

TEST(FullDisk, ADatasetWriteLeavesThePreviousDataset) {
  TempDir tmp;
  const fs::path root = tmp.path / "ds";
  const std::vector<std::string> activities{"clap", "wave"};
  CameraIntrinsics cam;
  cam.width = 64;
  cam.height = 48;
  cam.cx = 31.5, cam.cy = 23.5;
  auto write = [&](float depth) {
    armi::DatasetWriter w(root, activities);
    w.setPngCompression(0);  // 6 KB per depth frame: the 4 KB limit is hit inside a frame
    w.beginSequence("s1", armi::Split::Train, cam);
    for (int i = 0; i < 3; ++i) {
      RgbdFrame f;
      f.index = i;
      f.camera = cam;
      f.depthM = Image<float>(cam.width, cam.height, depth);
      w.writeFrame(f);
    }
    armi::SequenceLabels labels;
    labels.people.push_back({1, {{"wave", 0, 2}}});
    w.endSequence(labels);
    w.commit();
  };
  write(1.0f);
  const std::string before = fileBytes(root / "s1/depth/000001.png");
  const int code = writeWithFullDisk(4096, root, [&] { write(2.0f); });
  EXPECT_EQ(code, 0) << "0: an Error naming the dataset; 1: no error; 2: unnamed; 3: other";
  EXPECT_TRUE(fileBytes(root / "s1/depth/000001.png") == before);
  EXPECT_NO_THROW(armi::check(root));
  EXPECT_EQ(namesIn(tmp.path), std::vector<std::string>{"ds"});  // the staging folder is gone
}

TEST(FullDisk, AnOniRecordingLeavesThePreviousFile) {
  TempDir tmp;
  const fs::path file = tmp.path / "rec.oni";
  CameraIntrinsics cam;
  auto record = [&](float depth, int frames) {
    openni2::OniWriter w(file, cam, false);
    for (int i = 0; i < frames; ++i) {
      RgbdFrame f;
      f.index = i;
      f.camera = cam;
      f.depthM = Image<float>(cam.width, cam.height, depth);
      w.write(f);
    }
    w.close();
  };
  record(1.0f, 2);
  const std::string before = fileBytes(file);
  EXPECT_EQ(writeWithFullDisk(1u << 20, file, [&] { record(2.0f, 4); }), 0);  // 600 KB a frame
  EXPECT_TRUE(fileBytes(file) == before);
  EXPECT_EQ(namesIn(tmp.path), std::vector<std::string>{"rec.oni"});
}

TEST(KilledWriter, TheFileIsTheOldOrTheNewNeverHalf) {
  // A writer killed (SIGKILL, no chance to clean up) at several moments while
  // writing 32 MB: the file must read back as all-old or all-new each time.
  TempDir tmp;
  const fs::path file = tmp.path / "big.bin";
  const std::string oldBytes(32u << 20, 'o'), newBytes(32u << 20, 'n');
  writeFileAtomically(file, oldBytes);
  int sawOld = 0, sawNew = 0;
  for (int delayMs : {0, 2, 5, 10, 20, 40, 80, 160}) {
    writeFileAtomically(file, oldBytes);
    const pid_t pid = ::fork();
    if (pid == 0) {
      writeFileAtomically(file, newBytes);
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const std::string now = fileBytes(file);
    ASSERT_TRUE(now == oldBytes || now == newBytes)
        << "killed after " << delayMs << " ms: " << now.size() << " bytes, neither old nor new";
    (now == oldBytes ? sawOld : sawNew) += 1;
    for (const auto& name : namesIn(tmp.path))  // a killed writer may leave its temporary
      if (name != "big.bin") fs::remove(tmp.path / name);
  }
  // At 0 ms the kill lands long before 32 MB are written: at least one
  // writer really was killed half way (and left the old file).
  EXPECT_GT(sawOld, 0) << sawNew << " of 8 writers finished before the kill";
}

// An interrupted writer (SIGINT, SIGTERM: Ctrl-C, a service stopped) leaves
// no staging behind: `adhuc sim --out` stopped while it writes its hidden
// `.NAME.partial-PID` folder ends by the signal with the folder gone, and
// the output never appears. A writer killed with SIGKILL cannot clean up:
// the next writer of the same output removes the stale folder.
namespace {

bool anyStartsWith(const fs::path& dir, const std::string& prefix) {
  for (const auto& n : namesIn(dir))
    if (n.starts_with(prefix)) return true;
  return false;
}

pid_t startSim(const fs::path& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execl(ADHUC_CLI_PATH, "adhuc", "sim", "--preset", "easy", "--seed", "3", "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

}  // namespace

TEST(InterruptedWriter, LeavesNoStagingFolderBehind) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    TempDir tmp;
    const fs::path out = tmp.path / "scene";
    const pid_t pid = startSim(out);
    // Interrupted once its staging folder holds frames.
    bool writing = false;
    for (int i = 0; i < 1200 && !writing; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (const auto& n : namesIn(tmp.path)) {
        if (!n.starts_with(".scene.partial-")) continue;
        std::error_code ec;
        for (fs::recursive_directory_iterator it(tmp.path / n, ec), end; !ec && it != end;
             it.increment(ec))
          writing = writing || it->path().extension() == ".png";
      }
    }
    ASSERT_TRUE(writing) << "the simulator never started writing frames";
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    EXPECT_FALSE(anyStartsWith(tmp.path, ".scene.partial-"));
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(ConcurrentWriters, TwoWritersOfOneFileAtOnceLeaveOneWholeFile) {
  // Two writers of one file at the same moment (two threads here; two tasks
  // of a job array on a shared folder alike): each has its own temporary, so
  // the file is always one writer's whole bytes and no temporary is left.
  TempDir tmp;
  const fs::path file = tmp.path / "shared.bin";
  const std::string a(4u << 20, 'a'), b(4u << 20, 'b');
  std::atomic<int> failures{0};
  auto writer = [&](const std::string& bytes) {
    for (int i = 0; i < 20; ++i) {
      try {
        writeFileAtomically(file, bytes);
      } catch (const std::exception&) {
        ++failures;
      }
    }
  };
  std::thread t1(writer, std::cref(a)), t2(writer, std::cref(b));
  t1.join();
  t2.join();
  EXPECT_EQ(failures.load(), 0);
  const std::string now = fileBytes(file);
  EXPECT_TRUE(now == a || now == b) << now.size() << " bytes, neither writer's whole file";
  EXPECT_EQ(namesIn(tmp.path), std::vector<std::string>{"shared.bin"});
}

TEST(InterruptedWriter, TheNextWriterRemovesAKilledWritersStagingFolder) {
  TempDir tmp;
  const fs::path out = tmp.path / "scene";
  const pid_t pid = startSim(out);
  for (int i = 0; i < 1200 && !anyStartsWith(tmp.path, ".scene.partial-"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(anyStartsWith(tmp.path, ".scene.partial-"));  // what SIGKILL leaves
  const std::string killed = [&] {
    for (const auto& n : namesIn(tmp.path))
      if (n.starts_with(".scene.partial-")) return n;
    return std::string();
  }();
  // A live process's staging is not touched: a sleeping child's.
  const pid_t sleeper = ::fork();
  if (sleeper == 0) {
    ::pause();
    ::_exit(0);
  }
  const std::string live = ".scene.partial-" + std::to_string(sleeper);
  fs::create_directories(tmp.path / live);
  { armi::DatasetWriter w(out, {"wave"}); }  // a second writer of the same output
  ::kill(sleeper, SIGKILL);
  ::waitpid(sleeper, &status, 0);
  EXPECT_FALSE(fs::exists(tmp.path / killed)) << killed;
  EXPECT_TRUE(fs::exists(tmp.path / live));
  std::vector<std::string> left;
  for (const auto& n : namesIn(tmp.path))
    if (n.starts_with(".scene.partial-") && n != live) left.push_back(n);
  EXPECT_TRUE(left.empty()) << left.front();
}

// A source that misbehaves: whatever it is, FrameSource::next() refuses
// frames out of order, repeated, with a bad timestamp or of the wrong size,
// naming the source and the frame.
namespace {
struct ScriptedSource final : FrameSource {
  CameraIntrinsics cam;
  std::vector<RgbdFrame> frames;
  std::size_t at = 0;
  std::string name() const override { return "scripted"; }
  const CameraIntrinsics& camera() const override { return cam; }

 protected:
  std::optional<RgbdFrame> read() override {
    if (at >= frames.size()) return std::nullopt;
    return frames[at++];
  }
};

ScriptedSource scripted(const std::vector<std::int64_t>& indices) {
  ScriptedSource s;
  s.cam.width = 8;
  s.cam.height = 6;
  s.cam.cx = 3.5, s.cam.cy = 2.5;
  for (auto i : indices) {
    RgbdFrame f;
    f.index = i;
    f.timestampS = double(i) / 30.0;
    f.camera = s.cam;
    f.depthM = Image<float>(8, 6, 1.0f);
    s.frames.push_back(f);
  }
  return s;
}

std::string errorAfterDraining(FrameSource& s) {
  try {
    while (s.next()) {
    }
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(MisbehavingSource, FramesOutOfOrderOrRepeatedAreRefusedWithTheirNumbers) {
  auto inOrder = scripted({0, 1, 2, 5, 6});  // gaps are allowed: a live sensor drops frames
  EXPECT_EQ(errorAfterDraining(inOrder), "");
  auto swapped = scripted({0, 1, 3, 2});
  EXPECT_EQ(errorAfterDraining(swapped),
            "scripted: frame 2 arrived after frame 3 (frames out of order or repeated)");
  auto repeated = scripted({0, 1, 1});
  EXPECT_EQ(errorAfterDraining(repeated),
            "scripted: frame 1 arrived after frame 1 (frames out of order or repeated)");
}

TEST(MisbehavingSource, BadTimestampsAndSizesAreRefused) {
  auto back = scripted({0, 1, 2});
  back.frames[2].timestampS = 0.01;
  EXPECT_NE(errorAfterDraining(back).find("frame 2: timestamp 0.010000 s is before"),
            std::string::npos);
  auto nan = scripted({0, 1});
  nan.frames[1].timestampS = std::nan("");
  EXPECT_EQ(errorAfterDraining(nan), "scripted: frame 1: timestamp is not a finite number");
  auto small = scripted({0, 1});
  small.frames[1].depthM = Image<float>(8, 5, 1.0f);
  EXPECT_EQ(errorAfterDraining(small), "scripted: frame 1: depth is 8x5, the camera is 8x6");
  auto color = scripted({0});
  color.frames[0].color = Image<Rgb8>(4, 6);
  EXPECT_EQ(errorAfterDraining(color), "scripted: frame 0: color is 4x6, the camera is 8x6");
}

// Hostile files the fuzzers would take long to reach: an enormous JSON file
// (sparse, so the test writes nothing), impossible intrinsics, a PNG that
// declares a huge size.
TEST(HostileInput, EnormousJsonIsRefusedBeforeReading) {
  TempDir tmp;
  const fs::path file = tmp.path / "camera.json";
  { std::ofstream(file) << "{"; }
  fs::resize_file(file, std::uintmax_t(300) << 20);  // 300 MB of NULs, sparse
  try {
    armi::readCamera(file);
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the"), std::string::npos) << e.what();
  }
}

TEST(HostileInput, ImpossibleIntrinsicsNameTheField) {
  TempDir tmp;
  const fs::path file = tmp.path / "camera.json";
  const std::string good =
      R"({"width": 640, "height": 480, "fps": 30, "fx": 525, "fy": 525, "cx": 319.5, )"
      R"("cy": 239.5, "depth_scale": 0.001})";
  struct Case {
    std::string from, to, expect;
  };
  for (const Case& c :
       {Case{"\"fx\": 525", "\"fx\": -525", "fx: expected a positive number"},
        Case{"\"width\": 640", "\"width\": 0", "width: expected an integer in [1"},
        Case{"\"width\": 640", "\"width\": 1e9", "width: expected an integer in [1"},
        Case{"\"depth_scale\": 0.001", "\"depth_scale\": 0", "depth_scale"},
        Case{"\"fps\": 30", "\"fps\": \"30\"", "fps: expected a number"},
        Case{"\"cx\": 319.5", "\"cx\": 1e999", "not valid JSON"},
        // Finite and positive, but no camera's (a typo, a unit slip).
        Case{"\"cx\": 319.5", "\"cx\": 31950", "cx: is 31950"},
        Case{"\"fx\": 525", "\"fx\": 0.001", "fx: is 0.001"},
        Case{"\"fy\": 525", "\"fy\": 5250", "fy: is 5250"},
        Case{"\"fps\": 30", "\"fps\": 30000", "fps: is 30000"},
        Case{"\"depth_scale\": 0.001", "\"depth_scale\": 1000", "depth_scale: is 1000"}}) {
    SCOPED_TRACE(c.to);
    std::string text = good;
    text.replace(text.find(c.from), c.from.size(), c.to);
    std::ofstream(file, std::ios::trunc) << text;
    try {
      armi::readCamera(file);
      ADD_FAILURE() << "accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
}

namespace {
// A dataset of one 8x6 depth-only frame in sequence "s" (activity "wave"),
// whose frame file a test then replaces.
fs::path oneFrameDataset(const fs::path& root) {
  CameraIntrinsics cam;
  cam.width = 8;
  cam.height = 6;
  cam.cx = 3.5, cam.cy = 2.5;
  armi::DatasetWriter w(root, {"wave"});
  w.beginSequence("s", std::nullopt, cam);
  RgbdFrame f;
  f.camera = cam;
  f.depthM = Image<float>(8, 6, 1.0f);
  w.writeFrame(f);
  w.endSequence({});
  w.commit();
  return root;
}
}  // namespace

TEST(HostileInput, APngDeclaringAHugeSizeIsRefusedBeforeDecoding) {
  TempDir tmp;
  const fs::path root = oneFrameDataset(tmp.path / "ds");
  // Signature, then an IHDR chunk of 100000 x 100000 16-bit gray; no data.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0d", 4) + "IHDR" + std::string("\0\x01\x86\xa0\0\x01\x86\xa0", 8) +
         std::string("\x10\0\0\0\0\0\0\0\0", 9);
  std::ofstream(root / "s/depth/000000.png", std::ios::binary | std::ios::trunc) << png;
  try {
    armi::SequenceSource(root / "s", {"wave"}).frame(0);
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("is 100000x100000, camera.json says 8x6"),
              std::string::npos)
        << e.what();
  }
}

// A PNG whose pixels are not what the frame needs is described in the PNG's
// own words (colour type, bit depth, a transparency chunk), not as the
// decoder's channel count.
TEST(HostileInput, APngWithTransparencyIsNamedAsSuch) {
  TempDir tmp;
  const fs::path root = oneFrameDataset(tmp.path / "ds");
  // An 8-bit RGB PNG with a tRNS chunk (one transparent colour) after IHDR,
  // as an editor might save a depth picture.
  std::vector<unsigned char> enc;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)), enc));
  std::string png(enc.begin(), enc.end());
  const std::string body = std::string("tRNS") + std::string("\0\x01\0\x02\0\x03", 6);
  const auto crc =
      std::uint32_t(::crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size())));
  std::string chunk = std::string("\0\0\0\x06", 4) + body;
  for (int s = 24; s >= 0; s -= 8) chunk += char((crc >> s) & 0xff);
  png.insert(33, chunk);  // signature 8 + IHDR 25
  std::ofstream(root / "s/depth/000000.png", std::ios::binary | std::ios::trunc) << png;
  try {
    armi::SequenceSource(root / "s", {"wave"}).frame(0);
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("is 8-bit RGB with a transparency (tRNS) chunk"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 16-bit grayscale"), std::string::npos)
        << e.what();
  }
}

#ifdef ADHUC_HAVE_OPENCL
// A device failing mid-run. The fault is injected in the OpenCL layer
// (opencl::setFault, the same switch as ADHUC_OPENCL_FAULT) and the
// conformance suite is the judge: with --on-device-error cpu every output
// must still equal the CPU reference byte for byte; without it, the failure
// must surface as an error naming the call and the OpenCL error.
#include "adhuc/conformance.hpp"
#include "opencl/runtime.hpp"

namespace {

class DeviceFault : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string problem;
    if (opencl::enumerateDevices(problem).empty()) {
      if (const char* r = std::getenv("ADHUC_REQUIRE_OPENCL"); r && std::string(r) == "1")
        FAIL() << "no OpenCL device: " << problem;
      GTEST_SKIP() << problem;
    }
  }
  void TearDown() override { opencl::setFault({}); }

  // A fresh backend (its programs not built yet) with `policy`; fallback
  // messages collected in notes_.
  std::unique_ptr<Backend> device(DeviceErrorPolicy policy) {
    DeviceSelection s;
    s.kind = DeviceSelection::Kind::OpenCl;
    s.onDeviceError = policy;
    return makeBackend(s, [this](const std::string& m) { notes_.push_back(m); });
  }
  // The spatial filter's and local maxima's small conformance cases.
  static std::vector<conformance::OperationReport> run(Backend& b) {
    std::vector<conformance::OperationReport> all;
    for (const char* op : {"saliency.spatial_filter", "saliency.local_maxima"}) {
      conformance::Options o;
      o.randomCases = 0;
      o.maxOperations = 1e6;
      o.operation = op;
      for (auto& r : conformance::run(b, o)) all.push_back(std::move(r));
    }
    return all;
  }
  static std::vector<std::string> failures(const std::vector<conformance::OperationReport>& rs) {
    std::vector<std::string> out;
    for (const auto& r : rs)
      for (const auto& c : r.cases)
        if (!c.passed) out.push_back(c.mismatch);
    return out;
  }
  std::vector<std::string> notes_;
};

}  // namespace

TEST_F(DeviceFault, AnEnqueueErrorStopsWithItsNameByDefault) {
  auto b = device(DeviceErrorPolicy::Fail);
  opencl::setFault(opencl::Fault::parse("enqueue:7"));
  const auto f = failures(run(*b));
  ASSERT_EQ(f.size(), 1u);  // one enqueue failed once; the cases after it ran again fine
  EXPECT_NE(f[0].find("CL_OUT_OF_RESOURCES"), std::string::npos) << f[0];
  EXPECT_NE(f[0].find("clEnqueue"), std::string::npos) << f[0];
  EXPECT_TRUE(notes_.empty());
}

TEST_F(DeviceFault, WithCpuFallbackAnEnqueueErrorChangesNoResult) {
  auto b = device(DeviceErrorPolicy::UseCpu);
  opencl::setFault(opencl::Fault::parse("enqueue:7"));
  EXPECT_TRUE(failures(run(*b)).empty());
  ASSERT_EQ(notes_.size(), 1u);  // said once, not per operation
  EXPECT_NE(notes_[0].find("CL_OUT_OF_RESOURCES"), std::string::npos) << notes_[0];
  EXPECT_NE(notes_[0].find("CPU reference"), std::string::npos) << notes_[0];
  EXPECT_EQ(b->kind(), BackendKind::CpuReference);
  EXPECT_NE(b->description().find("failed in"), std::string::npos) << b->description();
}

TEST_F(DeviceFault, ALostDeviceFailsEveryLaterCallUnlessTheCpuTakesOver) {
  {
    auto b = device(DeviceErrorPolicy::Fail);
    opencl::setFault(opencl::Fault::parse("lost:3"));
    const auto reports = run(*b);
    std::size_t cases = 0;
    for (const auto& r : reports) cases += r.cases.size();
    const auto f = failures(reports);
    EXPECT_GT(f.size(), cases / 2);  // everything from the third enqueue on
    for (const auto& m : f) EXPECT_NE(m.find("CL_DEVICE_NOT_AVAILABLE"), std::string::npos) << m;
  }
  auto b = device(DeviceErrorPolicy::UseCpu);
  opencl::setFault(opencl::Fault::parse("lost:3"));
  EXPECT_TRUE(failures(run(*b)).empty());
  EXPECT_EQ(notes_.size(), 1u);
}

TEST_F(DeviceFault, AProgramThatDoesNotBuild) {
  {
    auto b = device(DeviceErrorPolicy::Fail);
    opencl::setFault(opencl::Fault::parse("build"));
    const auto f = failures(run(*b));
    ASSERT_FALSE(f.empty());
    EXPECT_NE(f[0].find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << f[0];
  }
  auto b = device(DeviceErrorPolicy::UseCpu);
  opencl::setFault(opencl::Fault::parse("build"));
  EXPECT_TRUE(failures(run(*b)).empty());
  EXPECT_EQ(notes_.size(), 1u);
}

TEST(DeviceFaultSpec, BadSpellingsAreRefusedNamingTheForms) {
  EXPECT_EQ(opencl::Fault::parse("").kind, opencl::Fault::Kind::None);
  EXPECT_EQ(opencl::Fault::parse("lost:12").at, 12);
  for (const char* bad : {"enqueue", "enqueue:0", "lost:-1", "lost:x", "builds"}) {
    try {
      opencl::Fault::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("enqueue:N"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(DeviceSelection::parsePolicy("cpu"), DeviceErrorPolicy::UseCpu);
  EXPECT_THROW(DeviceSelection::parsePolicy("gpu"), InvalidArgument);
}
#endif
