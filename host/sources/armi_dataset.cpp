// ARMI dataset directories, version 1: ../shared/formats/armi-dataset.md.
#include "adhuc/sources/armi_dataset.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <future>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "sources/files.hpp"
#include "sources/json_fields.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace adhuc {

void CameraIntrinsics::validate(const std::string& where) const {
  auto bad = [&](const std::string& field, const std::string& what) {
    throw InvalidArgument(where + ": " + field + ": " + what);
  };
  if (width < 1 || width > 16384)
    bad("width", "must be in [1, 16384], got " + std::to_string(width));
  if (height < 1 || height > 16384)
    bad("height", "must be in [1, 16384], got " + std::to_string(height));
  for (auto [name, v] :
       {std::pair{"fps", fps}, {"fx", fx}, {"fy", fy}, {"depth_scale", depthScale}})
    if (!(v > 0) || !std::isfinite(v)) bad(name, "must be positive and finite");
  if (!std::isfinite(cx)) bad("cx", "must be finite");
  if (!std::isfinite(cy)) bad("cy", "must be finite");
  // The ranges of a real camera (docs/formats.md, camera.json), so that a
  // typo cannot turn every point into nonsense far away.
  auto range = [&](const char* name, double v, double lo, double hi, const std::string& why) {
    if (!(v >= lo && v <= hi))
      bad(name, "is " + std::to_string(v) + ", expected " + std::to_string(lo) + " to " +
                    std::to_string(hi) + " (" + why + ")");
  };
  range("fps", fps, 0.1, 1000, "frames per second");
  range("fx", fx, 0.05 * width, 100.0 * width, "a field of view from 0.6 to 169 degrees");
  range("fy", fy, 0.05 * height, 100.0 * height, "a field of view from 0.6 to 169 degrees");
  range("fy", fy, 0.5 * fx, 2.0 * fx, "pixels at most twice as tall as wide");
  // (A cropped image's principal point may lie outside it, not further.)
  range("cx", cx, -double(width), 2.0 * width, "the principal point within a width of the image");
  range("cy", cy, -double(height), 2.0 * height,
        "the principal point within a height of the image");
  range("depth_scale", depthScale, 1e-6, 1.0, "metres per stored unit: 0.001 for millimetres");
}

}  // namespace adhuc

namespace adhuc::armi {

namespace {

constexpr std::size_t kMaxJsonBytes = 256u << 20;
constexpr std::int64_t kMaxFrames = 1000000;  // six digits
constexpr std::size_t kMaxSubjectLength = 256;  // dataset.json sequences[].subject

const char* const kSplitNames[] = {"train", "test"};

std::string frameName(std::int64_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld.png", static_cast<long long>(i));
  return buf;
}

bool safeId(const std::string& id) {
  if (id.empty() || id == "." || id == ".." || id.size() > 200) return false;
  return std::all_of(id.begin(), id.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

// The frame numbers present in `dir`: every entry must be NNNNNN.png and the
// numbers must run 0..n-1.
std::int64_t countFrames(const fs::path& dir) {
  std::vector<std::int64_t> numbers;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const bool good =
        n.size() == 10 && n.ends_with(".png") &&
        std::all_of(n.begin(), n.begin() + 6, [](char c) { return c >= '0' && c <= '9'; });
    if (!good)
      throw DataError((dir / n).string() + ": not a frame file (expected NNNNNN.png, six digits)");
    numbers.push_back(std::stoll(n.substr(0, 6)));
  }
  if (ec) throw DataError(dir.string() + ": cannot list: " + ec.message());
  std::sort(numbers.begin(), numbers.end());
  for (std::size_t i = 0; i < numbers.size(); ++i)
    if (numbers[i] != std::int64_t(i))
      throw DataError((dir / frameName(std::int64_t(i))).string() +
                      ": missing (frames must run from " + frameName(0) + " without gaps; " +
                      std::to_string(numbers.size()) + " found)");
  return std::int64_t(numbers.size());
}

// The PNG's own words for its pixels (IHDR's bit depth and colour type, and
// whether a tRNS chunk before the image data adds transparency), so that a
// refused file is described as the user's tools describe it.
std::string pngPixels(const std::string& bytes,
                      std::uint32_t (*be32)(const std::string&, std::size_t)) {
  const int bits = std::uint8_t(bytes[24]), type = std::uint8_t(bytes[25]);
  const char* kind = type == 0   ? "grayscale"
                     : type == 2 ? "RGB"
                     : type == 3 ? "palette"
                     : type == 4 ? "grayscale + alpha"
                     : type == 6 ? "RGBA"
                                 : "unknown-colour-type";
  bool trns = false;
  for (std::size_t at = 8; at + 8 <= bytes.size();) {
    const std::uint32_t len = be32(bytes, at);
    const std::string chunk = bytes.substr(at + 4, 4);
    if (chunk == "tRNS") trns = true;
    if (chunk == "IDAT" || chunk == "IEND" || len > bytes.size()) break;
    at += 12 + std::size_t(len);
  }
  return std::to_string(bits) + "-bit " + kind + (trns ? " with a transparency (tRNS) chunk" : "");
}

cv::Mat readPng(const fs::path& path, int expectedType, const CameraIntrinsics& cam) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw DataError(path.string() + ": missing");
  const std::string bytes = files::readText(path, 512u << 20);
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0)
    throw DataError(path.string() + ": not a PNG file");
  // The size in the IHDR chunk (which must come first) before decoding: a
  // few hundred bytes can declare 2^31 x 2^31 pixels, and the decoder would
  // try to allocate them.
  static constexpr auto be32of = [](const std::string& b, std::size_t at) {
    return std::uint32_t(std::uint8_t(b[at])) << 24 | std::uint32_t(std::uint8_t(b[at + 1])) << 16 |
           std::uint32_t(std::uint8_t(b[at + 2])) << 8 | std::uint32_t(std::uint8_t(b[at + 3]));
  };
  auto be32 = [&](std::size_t at) { return be32of(bytes, at); };
  if (bytes.size() < 26 || bytes.compare(12, 4, "IHDR") != 0)
    throw DataError(path.string() + ": not a PNG file (no IHDR chunk first)");
  if (be32(16) != std::uint32_t(cam.width) || be32(20) != std::uint32_t(cam.height))
    throw DataError(path.string() + ": is " + std::to_string(be32(16)) + "x" +
                    std::to_string(be32(20)) + ", camera.json says " + std::to_string(cam.width) +
                    "x" + std::to_string(cam.height));
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                       cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw DataError(path.string() + ": cannot be decoded as PNG: " + e.what());
  }
  if (img.empty())
    throw DataError(path.string() + ": cannot be decoded as PNG (truncated or damaged)");
  auto describe = [](int type) {
    const int depth = CV_MAT_DEPTH(type), ch = CV_MAT_CN(type);
    const char* bits = depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : "other-depth";
    return std::string(bits) + " " + std::to_string(ch) + "-channel";
  };
  if (img.type() != expectedType)
    throw DataError(path.string() + ": is " + pngPixels(bytes, be32of) + " (decoded as " +
                    describe(img.type()) + "), expected " +
                    (expectedType == CV_16UC1 ? "16-bit grayscale (depth in mm)" : "8-bit RGB") +
                    " without transparency");
  if (img.cols != cam.width || img.rows != cam.height)
    throw DataError(path.string() + ": is " + std::to_string(img.cols) + "x" +
                    std::to_string(img.rows) + ", camera.json says " + std::to_string(cam.width) +
                    "x" + std::to_string(cam.height));
  return img;
}

std::vector<uchar> encodePng(const cv::Mat& image, const std::vector<int>& params,
                             const std::string& where) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png, params)) throw Error(where + ": PNG encoding failed");
  return png;
}

std::vector<PersonTruth> readFramePeople(const json& arr, const jsonf::Where& w) {
  std::vector<PersonTruth> people;
  std::set<int> ids;
  jsonf::array(arr, w);
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const auto wi = w.item(i);
    const json& p = arr[i];
    PersonTruth t;
    t.id = int(jsonf::integer(jsonf::require(p, "id", wi), wi.field("id"), 0, 1 << 30));
    if (!ids.insert(t.id).second)
      wi.field("id").fail("person " + std::to_string(t.id) + " twice in one frame");
    const json& box = jsonf::require(p, "box", wi);
    if (!box.is_array() || box.size() != 4)
      wi.field("box").fail("expected 4 numbers [x, y, w, h], got " + box.dump().substr(0, 80));
    double b[4];
    for (int k = 0; k < 4; ++k)
      b[k] = jsonf::number(box[std::size_t(k)], wi.field("box").item(std::size_t(k)));
    if (b[2] < 0 || b[3] < 0) wi.field("box").fail("negative width or height");
    for (double v : b)
      if (std::abs(v) > 1e6) wi.field("box").fail("coordinate out of range");
    t.box = {int(std::lround(b[0])), int(std::lround(b[1])), int(std::lround(b[2])),
             int(std::lround(b[3]))};
    const json& c = jsonf::require(p, "center", wi);
    if (!c.is_array() || c.size() != 3) wi.field("center").fail("expected 3 numbers [X, Y, Z]");
    for (std::size_t k = 0; k < 3; ++k)
      t.center[k] = jsonf::number(c[k], wi.field("center").item(k));
    if (const json* v = jsonf::optional(p, "visible")) {
      const double vis = jsonf::number(*v, wi.field("visible"));
      if (vis < 0 || vis > 1) wi.field("visible").fail("expected a fraction in [0, 1]");
      t.visible = vis;
    }
    people.push_back(t);
  }
  return people;
}

json boxJson(const Rect& r) { return json::array({r.x, r.y, r.width, r.height}); }

}  // namespace

const char* splitName(Split s) noexcept { return kSplitNames[int(s)]; }

DatasetIndex readIndex(const fs::path& root) {
  const fs::path file = root / "dataset.json";
  const json j = files::parseJson(file, kMaxJsonBytes);
  const jsonf::Where w{file.string(), ""};
  const std::string& format = jsonf::string(jsonf::require(j, "format", w), w.field("format"));
  if (format != kFormat)
    w.field("format").fail("\"" + format + "\" is not supported (this reader reads \"" + kFormat +
                           "\")");
  DatasetIndex index;
  const auto wa = w.field("activities");
  const json& acts = jsonf::array(jsonf::require(j, "activities", w), wa);
  if (acts.empty()) wa.fail("empty");
  for (std::size_t i = 0; i < acts.size(); ++i) {
    const std::string& a = jsonf::string(acts[i], wa.item(i));
    if (a.empty()) wa.item(i).fail("empty activity name");
    if (std::find(index.activities.begin(), index.activities.end(), a) != index.activities.end())
      wa.item(i).fail("\"" + a + "\" listed twice");
    index.activities.push_back(a);
  }
  const auto ws = w.field("sequences");
  const json& seqs = jsonf::array(jsonf::require(j, "sequences", w), ws);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    const auto wi = ws.item(i);
    SequenceEntry e;
    e.id = jsonf::string(jsonf::require(seqs[i], "id", wi), wi.field("id"));
    if (!safeId(e.id))
      wi.field("id").fail("\"" + e.id + "\" is not a folder name (letters, digits, _ - . only)");
    if (!ids.insert(e.id).second) wi.field("id").fail("\"" + e.id + "\" listed twice");
    if (const json* s = jsonf::optional(seqs[i], "split")) {
      const std::string& name = jsonf::string(*s, wi.field("split"));
      if (name == "train")
        e.split = Split::Train;
      else if (name == "test")
        e.split = Split::Test;
      else
        wi.field("split").fail("\"" + name + "\" is neither \"train\" nor \"test\"");
    }
    if (const json* s = jsonf::optional(seqs[i], "subject")) {
      e.subject = jsonf::string(*s, wi.field("subject"));
      if (e.subject.empty() || e.subject.size() > kMaxSubjectLength)
        wi.field("subject").fail("expected a name of 1 to " + std::to_string(kMaxSubjectLength) +
                                 " characters");
    }
    index.sequences.push_back(e);
  }
  return index;
}

CameraIntrinsics readCamera(const fs::path& file) {
  const json j = files::parseJson(file, 1u << 20);
  const jsonf::Where w{file.string(), ""};
  CameraIntrinsics c;
  c.width = int(jsonf::integer(jsonf::require(j, "width", w), w.field("width"), 1, 16384));
  c.height = int(jsonf::integer(jsonf::require(j, "height", w), w.field("height"), 1, 16384));
  c.fps = jsonf::positive(jsonf::require(j, "fps", w), w.field("fps"));
  c.fx = jsonf::positive(jsonf::require(j, "fx", w), w.field("fx"));
  c.fy = jsonf::positive(jsonf::require(j, "fy", w), w.field("fy"));
  c.cx = jsonf::number(jsonf::require(j, "cx", w), w.field("cx"));
  c.cy = jsonf::number(jsonf::require(j, "cy", w), w.field("cy"));
  c.depthScale = jsonf::positive(jsonf::require(j, "depth_scale", w), w.field("depth_scale"));
  try {
    c.validate(file.string());
  } catch (const InvalidArgument& e) {
    throw DataError(e.what());
  }
  return c;
}

SequenceLabels readLabels(const fs::path& file, const std::vector<std::string>& activities,
                          std::optional<std::int64_t> frameCount) {
  const json j = files::parseJson(file, kMaxJsonBytes);
  const jsonf::Where w{file.string(), ""};
  const std::int64_t lastFrame = frameCount ? *frameCount - 1 : kMaxFrames - 1;
  SequenceLabels labels;
  const auto wp = w.field("people");
  const json& people = jsonf::array(jsonf::require(j, "people", w), wp);
  std::set<int> ids;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const auto wi = wp.item(i);
    PersonSegments p;
    p.id = int(jsonf::integer(jsonf::require(people[i], "id", wi), wi.field("id"), 0, 1 << 30));
    if (!ids.insert(p.id).second)
      wi.field("id").fail("person " + std::to_string(p.id) + " listed twice");
    const auto wsg = wi.field("segments");
    const json& segs = jsonf::array(jsonf::require(people[i], "segments", wi), wsg);
    for (std::size_t k = 0; k < segs.size(); ++k) {
      const auto wk = wsg.item(k);
      Segment s;
      s.activity = jsonf::string(jsonf::require(segs[k], "activity", wk), wk.field("activity"));
      if (std::find(activities.begin(), activities.end(), s.activity) == activities.end())
        wk.field("activity").fail("\"" + s.activity + "\" is not in dataset.json's activities");
      s.start =
          jsonf::integer(jsonf::require(segs[k], "start", wk), wk.field("start"), 0, lastFrame);
      s.end = jsonf::integer(jsonf::require(segs[k], "end", wk), wk.field("end"), 0, lastFrame);
      if (s.end < s.start)
        wk.fail("end " + std::to_string(s.end) + " before start " + std::to_string(s.start));
      p.segments.push_back(s);
    }
    auto sorted = p.segments;
    std::sort(sorted.begin(), sorted.end(),
              [](const Segment& a, const Segment& b) { return a.start < b.start; });
    for (std::size_t k = 1; k < sorted.size(); ++k)
      if (sorted[k].start <= sorted[k - 1].end)
        wsg.fail("segments overlap at frame " + std::to_string(sorted[k].start));
    labels.people.push_back(std::move(p));
  }
  const auto wf = w.field("frames");
  const json& frames = jsonf::array(jsonf::require(j, "frames", w), wf);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto wi = wf.item(i);
    const std::int64_t t =
        jsonf::integer(jsonf::require(frames[i], "t", wi), wi.field("t"), 0, lastFrame);
    if (labels.frames.count(t)) wi.field("t").fail("frame " + std::to_string(t) + " listed twice");
    labels.frames[t] = readFramePeople(jsonf::require(frames[i], "people", wi), wi.field("people"));
  }
  return labels;
}

SequenceSource::SequenceSource(const fs::path& dir, const std::vector<std::string>& activities)
    : dir_(dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw DataError(dir.string() + ": sequence folder missing");
  camera_ = readCamera(dir / "camera.json");
  if (!fs::is_directory(dir / "depth", ec)) throw DataError((dir / "depth").string() + ": missing");
  frameCount_ = countFrames(dir / "depth");
  hasColor_ = fs::exists(dir / "rgb", ec);
  if (hasColor_) {
    const std::int64_t rgb = countFrames(dir / "rgb");
    if (rgb != frameCount_)
      throw DataError((dir / "rgb").string() + ": " + std::to_string(rgb) +
                      " frames, but depth/ has " + std::to_string(frameCount_) +
                      " (missing frame " + frameName(std::min(rgb, frameCount_)) + ")");
  }
  labels_ = readLabels(dir / "labels.json", activities, frameCount_);
}

RgbdFrame SequenceSource::frame(std::int64_t index) const {
  if (index < 0 || index >= frameCount_)
    throw InvalidArgument(dir_.string() + ": frame " + std::to_string(index) + " of " +
                          std::to_string(frameCount_));
  RgbdFrame f;
  f.index = index;
  f.timestampS = double(index) / camera_.fps;
  f.camera = camera_;
  const cv::Mat d = readPng(dir_ / "depth" / frameName(index), CV_16UC1, camera_);
  f.depthM = Image<float>(camera_.width, camera_.height);
  for (int y = 0; y < d.rows; ++y) {
    const auto* row = d.ptr<std::uint16_t>(y);
    for (int x = 0; x < d.cols; ++x) f.depthM.at(x, y) = float(double(row[x]) * camera_.depthScale);
  }
  if (hasColor_) {
    const cv::Mat c = readPng(dir_ / "rgb" / frameName(index), CV_8UC3, camera_);
    f.color = Image<Rgb8>(camera_.width, camera_.height);
    for (int y = 0; y < c.rows; ++y) {
      const auto* row = c.ptr<cv::Vec3b>(y);  // OpenCV decodes to B, G, R
      for (int x = 0; x < c.cols; ++x) f.color.at(x, y) = {row[x][2], row[x][1], row[x][0]};
    }
  }
  if (auto it = labels_.frames.find(index); it != labels_.frames.end())
    f.truth = it->second;
  else
    f.truth = std::vector<PersonTruth>{};
  return f;
}

std::optional<RgbdFrame> SequenceSource::read() {
  if (cursor_ >= frameCount_) return std::nullopt;
  return frame(cursor_++);
}

DatasetSummary check(const fs::path& root) {
  const DatasetIndex index = readIndex(root);
  DatasetSummary s;
  s.sequences = index.sequences.size();
  for (const auto& a : index.activities) s.instances[a];
  for (const auto& e : index.sequences) {
    SequenceSource seq(root / e.id, index.activities);
    s.frames += seq.frameCount();
    s.depthOnly = s.depthOnly && !seq.hasColor();
    s.people += seq.labels().people.size();
    const char* split = e.split ? splitName(*e.split) : "unsplit";
    for (const auto& p : seq.labels().people)
      for (const auto& g : p.segments) ++s.instances[g.activity][split];
    while (seq.next()) {
    }
  }
  return s;
}

// ---- writer ------------------------------------------------------------------

namespace {

// Staging folders `PREFIX<pid>` in `parent` left by a writer whose process is
// gone (killed with SIGKILL, or a crash): removed.
void removeStaleStaging(const fs::path& parent, const std::string& prefix) {
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (!n.starts_with(prefix) || n.size() == prefix.size() || n.size() > prefix.size() + 9)
      continue;
    const std::string digits = n.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code rec;
    fs::remove_all(it->path(), rec);
  }
}

}  // namespace

DatasetWriter::DatasetWriter(fs::path root, std::vector<std::string> activities)
    : root_(std::move(root)) {
  if (activities.empty()) throw InvalidArgument("dataset writer: no activities");
  index_.activities = std::move(activities);
  std::error_code ec;
  if (fs::exists(root_, ec) && !fs::is_empty(root_, ec) && !fs::exists(root_ / "dataset.json", ec))
    throw Error(root_.string() + ": exists and is not an ARMI dataset; refusing to replace it");
  const fs::path parent = root_.has_parent_path() ? root_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  // A hidden sibling on the same file system, so that commit() can rename it.
  const std::string prefix = "." + root_.filename().string() + ".partial-";
  staging_ = parent / (prefix + std::to_string(::getpid()));
  removeStaleStaging(parent, prefix);
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec))
    throw Error(staging_.string() + ": cannot create: " + ec.message());
  stagingGuard_ = std::make_unique<StagingGuard>(staging_);
}

DatasetWriter::~DatasetWriter() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void DatasetWriter::beginSequence(const std::string& id, std::optional<Split> split,
                                  const CameraIntrinsics& camera, const std::string& subject) {
  if (open_) throw InvalidArgument("dataset writer: sequence " + *open_ + " is still open");
  if (!safeId(id)) throw InvalidArgument("dataset writer: \"" + id + "\" is not a folder name");
  if (subject.size() > kMaxSubjectLength)
    throw InvalidArgument("dataset writer: sequence " + id + ": a subject of " +
                          std::to_string(subject.size()) + " characters (at most " +
                          std::to_string(kMaxSubjectLength) + ")");
  for (const auto& e : index_.sequences)
    if (e.id == id) throw InvalidArgument("dataset writer: sequence " + id + " written twice");
  camera.validate("dataset writer: sequence " + id + ": camera");
  const fs::path dir = staging_ / id;
  fs::create_directories(dir / "depth");
  json cam = {{"width", camera.width}, {"height", camera.height},
              {"fps", camera.fps},     {"fx", camera.fx},
              {"fy", camera.fy},       {"cx", camera.cx},
              {"cy", camera.cy},       {"depth_scale", camera.depthScale}};
  files::writeAtomically(dir / "camera.json", cam.dump(1) + "\n");
  index_.sequences.push_back({id, split, subject});
  open_ = id;
  camera_ = camera;
  nextFrame_ = 0;
  color_.reset();
}

void DatasetWriter::writeFrame(const RgbdFrame& f) {
  if (!open_) throw InvalidArgument("dataset writer: writeFrame without beginSequence");
  const std::string where =
      "dataset writer: sequence " + *open_ + " frame " + std::to_string(nextFrame_);
  if (nextFrame_ >= kMaxFrames) throw InvalidArgument(where + ": more than 999999 frames");
  if (f.depthM.width() != camera_.width || f.depthM.height() != camera_.height)
    throw InvalidArgument(where + ": depth is " + std::to_string(f.depthM.width()) + "x" +
                          std::to_string(f.depthM.height()) + ", camera is " +
                          std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  if (!color_) color_ = f.hasColor();
  if (*color_ != f.hasColor())
    throw InvalidArgument(where + ": color present in some frames and absent in others");
  const fs::path dir = staging_ / *open_;
  cv::Mat d(camera_.height, camera_.width, CV_16UC1);
  for (int y = 0; y < d.rows; ++y) {
    auto* row = d.ptr<std::uint16_t>(y);
    for (int x = 0; x < d.cols; ++x) {
      const double units = std::round(double(f.depthM.at(x, y)) / camera_.depthScale);
      // 0 = no reading: invalid depth, and depth the format cannot hold.
      row[x] = std::isfinite(units) && units > 0 && units <= 65535 ? std::uint16_t(units) : 0;
    }
  }
  const std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, pngCompression_};
  // Color is encoded on a second thread while depth is encoded on this one.
  std::future<std::vector<uchar>> colorWritten;
  if (*color_) {
    if (f.color.width() != camera_.width || f.color.height() != camera_.height)
      throw InvalidArgument(where + ": color and depth sizes differ");
    fs::create_directories(dir / "rgb");
    colorWritten = std::async(std::launch::async, [&] {
      cv::Mat c(camera_.height, camera_.width, CV_8UC3);
      for (int y = 0; y < c.rows; ++y) {
        auto* row = c.ptr<cv::Vec3b>(y);
        for (int x = 0; x < c.cols; ++x) {
          const Rgb8 p = f.color.at(x, y);
          row[x] = {p.b, p.g, p.r};
        }
      }
      return encodePng(c, params, where + ": color");
    });
  }
  // Encoded in memory and written with every write() checked: cv::imwrite
  // reports success on a full disk and leaves a truncated PNG (found by
  // tests/test_faults.cpp).
  const std::vector<uchar> depthPng = encodePng(d, params, where + ": depth");
  const std::vector<uchar> colorPng =
      colorWritten.valid() ? colorWritten.get() : std::vector<uchar>{};
  auto write = [&](const char* sub, const std::vector<uchar>& png) {
    const fs::path file = dir / sub / frameName(nextFrame_);
    try {
      files::writeChecked(file, {reinterpret_cast<const char*>(png.data()), png.size()});
    } catch (const Error& e) {
      throw Error(where + ": " + e.what() + "; " + root_.string() + " is untouched");
    }
  };
  write("depth", depthPng);
  if (*color_) write("rgb", colorPng);
  ++nextFrame_;
}

void DatasetWriter::endSequence(const SequenceLabels& labels) {
  if (!open_) throw InvalidArgument("dataset writer: endSequence without beginSequence");
  json people = json::array();
  for (const auto& p : labels.people) {
    json segs = json::array();
    for (const auto& s : p.segments)
      segs.push_back({{"activity", s.activity}, {"start", s.start}, {"end", s.end}});
    people.push_back({{"id", p.id}, {"segments", segs}});
  }
  json frames = json::array();
  for (const auto& [t, ps] : labels.frames) {
    json arr = json::array();
    for (const auto& p : ps) {
      json o = {{"id", p.id},
                {"box", boxJson(p.box)},
                {"center", json::array({p.center[0], p.center[1], p.center[2]})}};
      if (p.visible) o["visible"] = *p.visible;
      arr.push_back(o);
    }
    frames.push_back({{"t", t}, {"people", arr}});
  }
  const fs::path file = staging_ / *open_ / "labels.json";
  files::writeAtomically(file, json({{"people", people}, {"frames", frames}}).dump() + "\n");
  // What was written must read back: the writer never produces a dataset the reader rejects.
  readLabels(file, index_.activities, nextFrame_);
  open_.reset();
}

void DatasetWriter::commit() {
  if (open_) throw InvalidArgument("dataset writer: sequence " + *open_ + " is still open");
  if (committed_) throw InvalidArgument("dataset writer: committed twice");
  json seqs = json::array();
  for (const auto& e : index_.sequences) {
    json o = {{"id", e.id}};
    if (e.split) o["split"] = splitName(*e.split);
    if (!e.subject.empty()) o["subject"] = e.subject;
    seqs.push_back(o);
  }
  files::writeAtomically(
      staging_ / "dataset.json",
      json({{"format", kFormat}, {"activities", index_.activities}, {"sequences", seqs}}).dump(1) +
          "\n");
  // Every file of the staging folder on disk before it replaces anything.
  if (const int fd = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); fd >= 0) {
    const bool synced = ::syncfs(fd) == 0;
    const std::string why = std::strerror(errno);
    ::close(fd);
    if (!synced) throw Error(root_.string() + ": cannot flush the new dataset: " + why);
  }
  std::error_code ec;
  if (fs::exists(root_, ec)) {
    // Swap in one step, so there is never a moment without a dataset at root_.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, root_.c_str(), RENAME_EXCHANGE) != 0)
      throw Error(root_.string() + ": cannot replace: " + std::strerror(errno));
    fs::remove_all(staging_, ec);  // now the old dataset
  } else if (::rename(staging_.c_str(), root_.c_str()) != 0) {
    throw Error(root_.string() + ": cannot create: " + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace adhuc::armi
