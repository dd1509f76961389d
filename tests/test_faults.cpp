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

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "adhuc/backend.hpp"
#include "adhuc/files.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/openni2.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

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
  const std::string before = readAll(file);
  localization::HogModel next = *localization::HogModel::simDefault();
  next.name = "next";
  ASSERT_GT(next.toJson().size(), 4096u);
  EXPECT_EQ(writeWithFullDisk(4096, file, [&] { next.save(file); }), 0);
  EXPECT_EQ(readAll(file), before);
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
  const std::string before = readAll(root / "s1/depth/000001.png");
  const int code = writeWithFullDisk(4096, root, [&] { write(2.0f); });
  EXPECT_EQ(code, 0) << "0: an Error naming the dataset; 1: no error; 2: unnamed; 3: other";
  EXPECT_TRUE(readAll(root / "s1/depth/000001.png") == before);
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
  const std::string before = readAll(file);
  EXPECT_EQ(writeWithFullDisk(1u << 20, file, [&] { record(2.0f, 4); }), 0);  // 600 KB a frame
  EXPECT_TRUE(readAll(file) == before);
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
    const std::string now = readAll(file);
    ASSERT_TRUE(now == oldBytes || now == newBytes)
        << "killed after " << delayMs << " ms: " << now.size() << " bytes, neither old nor new";
    (now == oldBytes ? sawOld : sawNew) += 1;
    for (const auto& name : namesIn(tmp.path))  // a killed writer may leave its temporary
      if (name != "big.bin") fs::remove(tmp.path / name);
  }
  EXPECT_GT(sawOld + sawNew, 0);
}
