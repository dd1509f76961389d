#include "adhuc/sources/utd_mhad.hpp"

#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

namespace fs = std::filesystem;

namespace adhuc::utd {

namespace {

// matio reports problems through a log function; keep the last message so
// that it can go into our error instead of onto stderr.
thread_local std::string lastMatioMessage;
void matioLog(int, char* message) { lastMatioMessage = message ? message : ""; }

struct MatFile {
  mat_t* mat = nullptr;
  matvar_t* var = nullptr;
  ~MatFile() {
    if (var) Mat_VarFree(var);
    if (mat) Mat_Close(mat);
  }
};

}  // namespace

std::optional<FileName> parseFileName(const std::string& name) {
  // aA_sS_tT_depth.mat, A 1-2 digits, S and T one digit each.
  std::size_t i = 0;
  auto digits = [&](std::size_t maxLen) -> std::optional<int> {
    const std::size_t start = i;
    while (i < name.size() && i - start < maxLen && name[i] >= '0' && name[i] <= '9') ++i;
    if (i == start) return std::nullopt;
    return std::stoi(name.substr(start, i - start));
  };
  auto literal = [&](const char* text) {
    const std::size_t n = std::strlen(text);
    if (name.compare(i, n, text) != 0) return false;
    i += n;
    return true;
  };
  if (!literal("a")) return std::nullopt;
  const auto a = digits(2);
  if (!a || !literal("_s")) return std::nullopt;
  const auto s = digits(1);
  if (!s || !literal("_t")) return std::nullopt;
  const auto t = digits(1);
  if (!t || !literal("_depth.mat") || i != name.size()) return std::nullopt;
  FileName f{*a, *s, *t};
  if (f.action < 1 || f.action > 27 || f.subject < 1 || f.subject > 8 || f.trial < 1 || f.trial > 4)
    return std::nullopt;
  return f;
}

const std::string& actionName(int action) {
  // The 27 actions in the order of the data set's paper (Table I).
  static const std::vector<std::string> names = {"swipe_left",
                                                 "swipe_right",
                                                 "wave",
                                                 "clap",
                                                 "throw",
                                                 "arm_cross",
                                                 "basketball_shoot",
                                                 "draw_x",
                                                 "draw_circle_cw",
                                                 "draw_circle_ccw",
                                                 "draw_triangle",
                                                 "bowling",
                                                 "boxing",
                                                 "baseball_swing",
                                                 "tennis_swing",
                                                 "arm_curl",
                                                 "tennis_serve",
                                                 "push",
                                                 "knock",
                                                 "catch",
                                                 "pickup_throw",
                                                 "jog",
                                                 "walk",
                                                 "sit_to_stand",
                                                 "stand_to_sit",
                                                 "lunge",
                                                 "squat"};
  if (action < 1 || action > 27)
    throw InvalidArgument("UTD-MHAD: no action " + std::to_string(action));
  return names[std::size_t(action - 1)];
}

CameraIntrinsics camera() {
  CameraIntrinsics c;
  c.width = 320;
  c.height = 240;
  c.fps = 30.0;
  c.fx = c.fy = 575.8157496 / 2.0;
  c.cx = 159.5;
  c.cy = 119.5;
  c.depthScale = 0.001;
  return c;
}

std::vector<Image<std::uint16_t>> readDepthMat(const fs::path& file) {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("adhuc", matioLog); });
  const std::string where = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(where + ": missing");
  if (fs::file_size(file, ec) < 128)  // the MAT 5 header alone is 128 bytes
    throw DataError(where + ": not a MATLAB MAT file (shorter than its 128-byte header)");
  lastMatioMessage.clear();
  MatFile f;
  f.mat = Mat_Open(file.c_str(), MAT_ACC_RDONLY);
  if (!f.mat)
    throw DataError(where + ": not a MATLAB MAT file" +
                    (lastMatioMessage.empty() ? "" : " (" + lastMatioMessage + ")"));
  f.var = Mat_VarReadInfo(f.mat, "d_depth");
  if (!f.var) throw DataError(where + ": d_depth: missing (or the file is truncated)");
  if (f.var->rank != 3)
    throw DataError(where + ": d_depth: rank " + std::to_string(f.var->rank) +
                    ", expected 3 (240 x 320 x N)");
  const std::size_t rows = f.var->dims[0], cols = f.var->dims[1], n = f.var->dims[2];
  if (rows != 240 || cols != 320 || n == 0 || n > 100000)
    throw DataError(where + ": d_depth: " + std::to_string(rows) + " x " + std::to_string(cols) +
                    " x " + std::to_string(n) + ", expected 240 x 320 x N");
  if (f.var->class_type != MAT_C_UINT16 && f.var->class_type != MAT_C_DOUBLE)
    throw DataError(where + ": d_depth: class " + std::to_string(int(f.var->class_type)) +
                    ", expected uint16 depth in mm");
  lastMatioMessage.clear();
  // matio reports a truncated zlib stream only through its log, so any message
  // while reading the data is a failure.
  if (Mat_VarReadDataAll(f.mat, f.var) != 0 || !f.var->data || !lastMatioMessage.empty() ||
      f.var->nbytes < rows * cols * n * std::size_t(f.var->data_size))
    throw DataError(where + ": d_depth: cannot read the data (truncated or damaged)" +
                    (lastMatioMessage.empty() ? "" : ": " + lastMatioMessage));
  std::vector<Image<std::uint16_t>> frames;
  frames.reserve(n);
  for (std::size_t t = 0; t < n; ++t) {
    Image<std::uint16_t> img{int(cols), int(rows)};
    for (std::size_t x = 0; x < cols; ++x)
      for (std::size_t y = 0; y < rows; ++y) {
        const std::size_t i = y + rows * (x + cols * t);  // column-major
        std::uint16_t v;
        if (f.var->class_type == MAT_C_UINT16) {
          v = static_cast<const std::uint16_t*>(f.var->data)[i];
        } else {
          const double d = static_cast<const double*>(f.var->data)[i];
          v = std::isfinite(d) && d > 0 && d <= 65535 ? std::uint16_t(std::lround(d)) : 0;
        }
        img.at(int(x), int(y)) = v;
      }
    frames.push_back(std::move(img));
  }
  return frames;
}

std::optional<PersonTruth> personFromNonZero(const Image<std::uint16_t>& depthMm,
                                             const CameraIntrinsics& cam) {
  int x0 = depthMm.width(), y0 = depthMm.height(), x1 = -1, y1 = -1;
  double sx = 0, sy = 0, sz = 0;
  std::size_t n = 0;
  for (int y = 0; y < depthMm.height(); ++y)
    for (int x = 0; x < depthMm.width(); ++x) {
      const std::uint16_t v = depthMm.at(x, y);
      if (!v) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      const double z = v * cam.depthScale;
      sx += (x - cam.cx) * z / cam.fx;
      sy += (y - cam.cy) * z / cam.fy;
      sz += z;
      ++n;
    }
  if (!n) return std::nullopt;
  PersonTruth p;
  p.id = 1;
  p.box = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
  p.center = {sx / double(n), sy / double(n), sz / double(n)};
  return p;
}

ImportSummary importDataset(const fs::path& folder, const fs::path& out,
                            const std::function<void(std::size_t, std::size_t)>& onFile) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw DataError(folder.string() + ": not a folder");
  struct Entry {
    fs::path path;
    FileName name;
  };
  std::vector<Entry> entries;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    if (!n.ends_with(".mat")) continue;
    const auto parsed = parseFileName(n);
    if (!parsed)
      throw DataError(e.path().string() + ": not a UTD-MHAD depth file name (aA_sS_tT_depth.mat)");
    entries.push_back({e.path(), *parsed});
  }
  if (entries.empty()) throw DataError(folder.string() + ": no *_depth.mat files");
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.name.action, a.name.subject, a.name.trial) <
           std::tie(b.name.action, b.name.subject, b.name.trial);
  });
  std::vector<int> actions;
  for (const auto& e : entries)
    if (std::find(actions.begin(), actions.end(), e.name.action) == actions.end())
      actions.push_back(e.name.action);
  ImportSummary summary;
  for (int a : actions) summary.activities.push_back(actionName(a));

  const CameraIntrinsics cam = camera();
  armi::DatasetWriter writer(out, summary.activities);
  writer.setPngCompression(1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    const auto frames = readDepthMat(e.path);
    char id[32];
    std::snprintf(id, sizeof id, "a%02d_s%d_t%d", e.name.action, e.name.subject, e.name.trial);
    // The data set's standard protocol: odd subjects train, even subjects test.
    const armi::Split split = e.name.subject % 2 ? armi::Split::Train : armi::Split::Test;
    writer.beginSequence(id, split, cam);
    armi::SequenceLabels labels;
    labels.people.push_back({1, {{actionName(e.name.action), 0, std::int64_t(frames.size()) - 1}}});
    for (std::size_t t = 0; t < frames.size(); ++t) {
      RgbdFrame f;
      f.index = std::int64_t(t);
      f.camera = cam;
      f.depthM = Image<float>(cam.width, cam.height);
      for (std::size_t k = 0; k < frames[t].pixelCount(); ++k)
        f.depthM.data()[k] = float(double(frames[t].data()[k]) * cam.depthScale);
      writer.writeFrame(f);
      if (auto p = personFromNonZero(frames[t], cam)) labels.frames[std::int64_t(t)] = {*p};
    }
    writer.endSequence(labels);
    ++summary.sequences;
    (split == armi::Split::Train ? summary.train : summary.test) += 1;
    summary.frames += std::int64_t(frames.size());
    if (onFile) onFile(i + 1, entries.size());
  }
  writer.commit();
  return summary;
}

}  // namespace adhuc::utd
