// ARMI dataset directories: write then read is identical, every defect is an
// error naming the file and the field, and a failed write loses nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "adhuc/sources/armi_dataset.hpp"
#include "file_bytes.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;
using namespace adhuc::armi;

namespace {

const std::vector<std::string> kActivities{"bend", "clap", "flap", "kick", "walk", "wave"};

RgbdFrame makeFrame(const CameraIntrinsics& cam, std::int64_t index, bool color,
                    std::mt19937& rng) {
  RgbdFrame f;
  f.index = index;
  f.camera = cam;
  f.depthM = Image<float>(cam.width, cam.height);
  for (auto& z : f.depthM.pixels()) {
    const std::uint16_t units = rng() % 4 == 0 ? 0 : std::uint16_t(500 + rng() % 7500);
    z = float(double(units) * cam.depthScale);  // what a reader makes of those units
  }
  if (color) {
    f.color = Image<Rgb8>(cam.width, cam.height);
    for (auto& p : f.color.pixels())
      p = {std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
  }
  return f;
}

SequenceLabels makeLabels(std::int64_t frames) {
  SequenceLabels l;
  l.people = {{1, {{"wave", 0, frames / 2}, {"clap", frames / 2 + 1, frames - 1}}},
              {2, {{"kick", 1, frames - 1}}}};
  for (std::int64_t t = 0; t < frames; ++t)
    l.frames[t] = {{1, {3, 4, 20, 30}, {0.25, -0.5, 2.5}, 0.93},
                   {2, {30, 2, 15, 40}, {1.0, 0.0, 4.0}, std::nullopt}};
  return l;
}

// Writes a dataset of two sequences (one color + depth, one depth only).
void writeSample(const fs::path& root, std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  CameraIntrinsics cam;
  cam.width = 40;
  cam.height = 30;
  cam.cx = 19.5, cam.cy = 14.5;  // a real camera's principal point: inside the image
  DatasetWriter w(root, kActivities);
  w.beginSequence("s0001", Split::Train, cam, "subject 1");
  for (int i = 0; i < 4; ++i) w.writeFrame(makeFrame(cam, i, true, rng));
  w.endSequence(makeLabels(4));
  w.beginSequence("s0002", Split::Test, cam);
  for (int i = 0; i < 3; ++i) w.writeFrame(makeFrame(cam, i, false, rng));
  w.endSequence(makeLabels(3));
  w.commit();
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

// The message of the DataError that f throws, or "" if none.
template <class F>
std::string dataError(F&& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ArmiDataset, WriteThenReadIsIdentical) {
  TempDir tmp;
  const fs::path root = tmp.path / "ds";
  writeSample(root);
  const DatasetIndex index = readIndex(root);
  EXPECT_EQ(index.activities, kActivities);
  ASSERT_EQ(index.sequences.size(), 2u);
  EXPECT_EQ(index.sequences[0], (SequenceEntry{"s0001", Split::Train, "subject 1"}));
  EXPECT_EQ(index.sequences[1], (SequenceEntry{"s0002", Split::Test, ""}));

  std::mt19937 rng(1);  // the same stream writeSample drew from
  SequenceSource s1(root / "s0001", index.activities);
  EXPECT_TRUE(s1.hasColor());
  EXPECT_EQ(s1.frameCount(), 4);
  EXPECT_EQ(s1.labels(), makeLabels(4));
  CameraIntrinsics cam;
  cam.width = 40;
  cam.height = 30;
  cam.cx = 19.5, cam.cy = 14.5;  // a real camera's principal point: inside the image
  EXPECT_EQ(s1.camera(), cam);
  for (int i = 0; i < 4; ++i) {
    const RgbdFrame expect = makeFrame(cam, i, true, rng);
    const auto got = s1.next();
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->index, i);
    ASSERT_EQ(got->depthM.pixelCount(), expect.depthM.pixelCount());
    for (std::size_t k = 0; k < expect.depthM.pixelCount(); ++k)
      ASSERT_EQ(got->depthM.data()[k], expect.depthM.data()[k]) << k;
    for (std::size_t k = 0; k < expect.color.pixelCount(); ++k)
      ASSERT_EQ(got->color.data()[k], expect.color.data()[k]) << k;
    ASSERT_TRUE(got->truth.has_value());
    EXPECT_EQ(*got->truth, makeLabels(4).frames.at(i));
  }
  EXPECT_FALSE(s1.next().has_value());
  SequenceSource s2(root / "s0002", index.activities);
  EXPECT_FALSE(s2.hasColor());
  EXPECT_FALSE(s2.next()->hasColor());
}

TEST(ArmiDataset, ReadThenWriteGivesTheSameFiles) {
  TempDir tmp;
  writeSample(tmp.path / "a");
  // Copy through the reader and the writer.
  const DatasetIndex index = readIndex(tmp.path / "a");
  {
    DatasetWriter w(tmp.path / "b", index.activities);
    for (const auto& e : index.sequences) {
      SequenceSource src(tmp.path / "a" / e.id, index.activities);
      w.beginSequence(e.id, e.split, src.camera(), e.subject);
      while (auto f = src.next()) w.writeFrame(*f);
      w.endSequence(src.labels());
    }
    w.commit();
  }
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), tmp.path / "a");
    ASSERT_TRUE(fs::exists(tmp.path / "b" / rel)) << rel;
    EXPECT_EQ(fileBytes(e.path()), fileBytes(tmp.path / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 1u + 2 * 2 + 4 * 2 + 3);  // dataset.json, camera+labels x2, PNGs
}

TEST(ArmiDataset, CheckSummarizesSequencesFramesPeopleAndInstances) {
  TempDir tmp;
  writeSample(tmp.path / "ds");
  const DatasetSummary s = check(tmp.path / "ds");
  EXPECT_EQ(s.sequences, 2u);
  EXPECT_EQ(s.frames, 7);
  EXPECT_EQ(s.people, 4u);
  EXPECT_FALSE(s.depthOnly);
  EXPECT_EQ(s.instances.at("wave").at("train"), 1u);
  EXPECT_EQ(s.instances.at("kick").at("test"), 1u);
  EXPECT_TRUE(s.instances.at("bend").empty());
}

TEST(ArmiDataset, DefectsAreErrorsNamingTheFileAndField) {
  TempDir tmp;
  const fs::path root = tmp.path / "ds";
  struct Case {
    const char* what;
    std::function<void(const fs::path&)> damage;
    std::string expect;  // in the message
  };
  const std::vector<Case> cases = {
      {"truncated PNG",
       [](const fs::path& r) {
         const std::string png = fileBytes(r / "s0001/depth/000002.png");
         writeText(r / "s0001/depth/000002.png", png.substr(0, png.size() / 2));
       },
       "s0001/depth/000002.png: cannot be decoded as PNG"},
      {"not a PNG", [](const fs::path& r) { writeText(r / "s0001/rgb/000001.png", "hello"); },
       "s0001/rgb/000001.png: not a PNG file"},
      {"8-bit depth",
       [](const fs::path& r) {
         fs::copy_file(r / "s0001/rgb/000000.png", r / "s0001/depth/000003.png",
                       fs::copy_options::overwrite_existing);
       },
       "s0001/depth/000003.png: is 8-bit RGB (decoded as 8-bit 3-channel), expected 16-bit "
       "grayscale"},
      {"missing frame", [](const fs::path& r) { fs::remove(r / "s0002/depth/000001.png"); },
       "s0002/depth/000001.png: missing"},
      {"missing rgb frame", [](const fs::path& r) { fs::remove(r / "s0001/rgb/000003.png"); },
       "s0001/rgb: 3 frames, but depth/ has 4 (missing frame 000003.png)"},
      {"stray file", [](const fs::path& r) { writeText(r / "s0001/depth/notes.txt", "x"); },
       "s0001/depth/notes.txt: not a frame file"},
      {"bad JSON", [](const fs::path& r) { writeText(r / "s0001/labels.json", "{\"people\": [}"); },
       "s0001/labels.json: not valid JSON"},
      {"deep JSON",
       [](const fs::path& r) {
         writeText(r / "s0001/labels.json", std::string(500, '[') + std::string(500, ']'));
       },
       "s0001/labels.json: nested deeper than"},
      {"unknown activity",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "s0002/labels.json");
         t.replace(t.find("\"kick\""), 6, "\"dance\"");
         writeText(r / "s0002/labels.json", t);
       },
       "s0002/labels.json: people[1].segments[0].activity: \"dance\" is not in dataset.json's "
       "activities"},
      {"segment past the end",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "s0002/labels.json");
         t.replace(t.find("\"end\":2"), 7, "\"end\":9");
         writeText(r / "s0002/labels.json", t);
       },
       "s0002/labels.json: people[0].segments[1].end: expected an integer in [0, 2], got 9"},
      {"short box",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "s0001/labels.json");
         t.replace(t.find("[3,4,20,30]"), 11, "[3,4,20]");
         writeText(r / "s0001/labels.json", t);
       },
       "s0001/labels.json: frames[0].people[0].box: expected 4 numbers"},
      {"camera field",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "s0001/camera.json");
         t.replace(t.find("\"fx\""), 4, "\"fX\"");
         writeText(r / "s0001/camera.json", t);
       },
       "s0001/camera.json: fx: missing"},
      {"image size",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "s0001/camera.json");
         t.replace(t.find("\"width\": 40"), 11, "\"width\": 41");
         writeText(r / "s0001/camera.json", t);
       },
       "s0001/depth/000000.png: is 40x30, camera.json says 41x30"},
      {"format version",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "dataset.json");
         t.replace(t.find("armi-dataset/1"), 14, "armi-dataset/2");
         writeText(r / "dataset.json", t);
       },
       "dataset.json: format: \"armi-dataset/2\" is not supported"},
      {"empty subject",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "dataset.json");
         t.replace(t.find("\"subject 1\""), 11, "\"\"");
         writeText(r / "dataset.json", t);
       },
       "dataset.json: sequences[0].subject: expected a name of 1 to 256 characters"},
      {"subject not a string",
       [](const fs::path& r) {
         std::string t = fileBytes(r / "dataset.json");
         t.replace(t.find("\"subject 1\""), 11, "1");
         writeText(r / "dataset.json", t);
       },
       "dataset.json: sequences[0].subject"},
      {"missing sequence", [](const fs::path& r) { fs::remove_all(r / "s0002"); },
       "s0002: sequence folder missing"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    fs::remove_all(root);
    writeSample(root);
    ASSERT_EQ(dataError([&] { check(root); }), "");
    c.damage(root);
    const std::string m = dataError([&] { check(root); });
    EXPECT_NE(m.find(c.expect), std::string::npos) << "message: " << m;
  }
}

TEST(ArmiDataset, UnknownKeysAreIgnored) {
  TempDir tmp;
  const fs::path root = tmp.path / "ds";
  writeSample(root);
  std::string t = fileBytes(root / "dataset.json");
  t.insert(t.find('{') + 1, "\"comment\": {\"made by\": [1, 2]},");
  writeText(root / "dataset.json", t);
  EXPECT_NO_THROW(check(root));
}

TEST(ArmiDatasetWriter, AnUncommittedWriteLeavesThePreviousDatasetIntact) {
  TempDir tmp;
  const fs::path root = tmp.path / "ds";
  writeSample(root, 1);
  const std::string before = fileBytes(root / "s0001/depth/000000.png");
  {
    DatasetWriter w(root, kActivities);
    CameraIntrinsics cam;
    cam.width = 40;
    cam.height = 30;
    cam.cx = 19.5, cam.cy = 14.5;
    std::mt19937 rng(9);
    w.beginSequence("s0001", Split::Train, cam);
    w.writeFrame(makeFrame(cam, 0, true, rng));
    // The process "dies" here: no commit.
  }
  EXPECT_EQ(fileBytes(root / "s0001/depth/000000.png"), before);
  EXPECT_NO_THROW(check(root));
  for (const auto& e : fs::directory_iterator(tmp.path))
    EXPECT_EQ(e.path().filename(), "ds") << "left behind: " << e.path();
  writeSample(root, 2);  // a committed rewrite replaces it
  EXPECT_NE(fileBytes(root / "s0001/depth/000000.png"), before);
}

TEST(ArmiDatasetWriter, RefusesToReplaceAFolderThatIsNotADataset) {
  TempDir tmp;
  writeText(tmp.path / "precious.txt", "keep me");
  EXPECT_THROW(DatasetWriter(tmp.path, kActivities), Error);
  EXPECT_EQ(fileBytes(tmp.path / "precious.txt"), "keep me");
}

TEST(ArmiDatasetWriter, RejectsMisuseNamingSequenceAndFrame) {
  TempDir tmp;
  DatasetWriter w(tmp.path / "ds", kActivities);
  CameraIntrinsics cam;
  cam.width = 40;
  cam.height = 30;
  cam.cx = 19.5, cam.cy = 14.5;  // a real camera's principal point: inside the image
  EXPECT_THROW(w.beginSequence("../escape", std::nullopt, cam), InvalidArgument);
  w.beginSequence("s1", std::nullopt, cam);
  RgbdFrame f;
  f.depthM = Image<float>(10, 10);
  try {
    w.writeFrame(f);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sequence s1 frame 0: depth is 10x10, camera is 40x30"),
              std::string::npos)
        << e.what();
  }
}
