#include "adhuc/sources/utd_mhad.hpp"

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string_view>

#include "sources/files.hpp"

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

// matio trusts the sizes in a file's tags and allocates what they say (found
// by fuzzing: a 300-byte file made it ask for 2.7 GB, docs/reliability.md).
// This walks the MAT 5 layout first (MATLAB's "MAT-File Format", level 5:
// 8-byte tags, small data elements, miCOMPRESSED holding a zlib stream) and
// lets matio see only files whose every size fits what is there: numeric
// arrays whose real (and imaginary) part holds exactly dims-product values.
class Mat5Layout {
 public:
  Mat5Layout(const std::string& bytes, std::string where) : where_(std::move(where)) {
    if (bytes.size() < 128) fail("shorter than its 128-byte header");
    if (bytes.compare(126, 2, "IM") == 0)
      swap_ = false;
    else if (bytes.compare(126, 2, "MI") == 0)
      swap_ = true;
    else
      fail("no MAT 5 endian indicator (a MAT 7.3/HDF5 or older file?)");
    std::string_view rest(bytes);
    rest.remove_prefix(128);
    while (!rest.empty()) topLevel(rest);
  }

 private:
  struct Element {
    std::uint32_t type = 0;
    std::string_view data;
  };

  [[noreturn]] void fail(const std::string& what) const {
    throw DataError(where_ + ": not a readable MAT 5 file (" + what + ")");
  }
  std::uint32_t u32(std::string_view b, std::size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return swap_ ? __builtin_bswap32(v) : v;
  }
  // The next element of `b` (consumed, with its padding unless `compressed`).
  Element next(std::string_view& b, bool padded = true) const {
    if (b.size() < 8) fail("a data element's tag is cut off: truncated?");
    const std::uint32_t first = u32(b, 0);
    if (first >> 16) {  // small data element: size and type in 4 bytes, data in the next 4
      const std::uint32_t n = first >> 16;
      if (n > 4) fail("a small data element claims " + std::to_string(n) + " bytes");
      Element e{first & 0xffff, b.substr(4, n)};
      b.remove_prefix(8);
      return e;
    }
    const std::uint64_t n = u32(b, 4);
    if (n > b.size() - 8)
      fail("a data element claims " + std::to_string(n) + " bytes, " +
           std::to_string(b.size() - 8) + " remain: truncated?");
    Element e{first, b.substr(8, std::size_t(n))};
    const std::uint64_t step = padded ? (8 + n + 7) / 8 * 8 : 8 + n;
    b.remove_prefix(std::size_t(std::min<std::uint64_t>(step, b.size())));
    return e;
  }
  void topLevel(std::string_view& b) const {
    const Element e = next(b, false);
    if (e.type == 15) {  // miCOMPRESSED
      const std::string inner = inflate(e.data);
      std::string_view v(inner);
      const Element m = next(v);
      if (m.type != 14) fail("a compressed element holds type " + std::to_string(m.type));
      matrix(m.data);
    } else if (e.type == 14) {  // miMATRIX
      if (e.data.size() % 8) fail("a matrix is not padded to 8 bytes");
      matrix(e.data);
    } else {
      fail("top-level element of type " + std::to_string(e.type));
    }
  }
  static std::size_t storageBytes(std::uint32_t type) {
    switch (type) {
      case 1:
      case 2:
        return 1;  // miINT8, miUINT8
      case 3:
      case 4:
        return 2;  // miINT16, miUINT16
      case 5:
      case 6:
      case 7:
        return 4;  // miINT32, miUINT32, miSINGLE
      case 9:
      case 12:
      case 13:
        return 8;  // miDOUBLE, miINT64, miUINT64
      default:
        return 0;
    }
  }
  void matrix(std::string_view b) const {
    const Element flags = next(b);
    if (flags.type != 6 || flags.data.size() != 8) fail("array flags missing");
    const std::uint32_t word = u32(flags.data, 0), cls = word & 0xff;
    const bool complex = word & 0x800;
    if (cls < 6 || cls > 15) fail("array class " + std::to_string(cls) + " is not numeric");
    const Element dims = next(b);
    if (dims.type != 5 || dims.data.size() < 8 || dims.data.size() % 4)
      fail("array dimensions missing");
    std::uint64_t count = 1;
    for (std::size_t i = 0; i < dims.data.size(); i += 4) {
      const std::int32_t d = std::int32_t(u32(dims.data, i));
      if (d < 0) fail("a negative dimension");
      count *= std::uint64_t(d);
      if (count > (std::uint64_t(1) << 40)) fail("dimensions too large");
    }
    const Element name = next(b);
    if (name.type != 1 && name.type != 2) fail("array name missing");
    for (int part = 0; part < (complex ? 2 : 1); ++part) {
      const Element values = next(b);
      const std::size_t size = storageBytes(values.type);
      if (size == 0) fail("array data of type " + std::to_string(values.type));
      if (values.data.size() != count * size)
        fail("array holds " + std::to_string(values.data.size()) + " bytes, its dimensions need " +
             std::to_string(count * size));
    }
  }
  // The zlib stream of a compressed element, at most 1032:1 (deflate's
  // largest ratio) and 1 GiB.
  std::string inflate(std::string_view in) const {
    const std::size_t cap =
        std::size_t(std::min<std::uint64_t>(std::uint64_t(in.size()) * 1032 + 64, 1ull << 30));
    std::string out;
    z_stream z{};
    if (inflateInit(&z) != Z_OK) fail("zlib cannot start");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
    z.avail_in = uInt(in.size());
    int rc = Z_OK;
    while (rc == Z_OK) {
      if (out.size() >= cap) break;
      const std::size_t have = out.size();
      out.resize(std::min(cap, std::max<std::size_t>(have * 2, 1 << 16)));
      const std::size_t room = out.size() - have;
      z.next_out = reinterpret_cast<Bytef*>(out.data() + have);
      z.avail_out = uInt(room);
      rc = ::inflate(&z, Z_NO_FLUSH);
      // What inflate left unwritten, dropped (erase: it never grows the string).
      out.erase(have + (room - std::min<std::size_t>(z.avail_out, room)));
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END) fail("a compressed element is damaged or truncated");
    return out;
  }

  std::string where_;
  bool swap_ = false;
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
  Mat5Layout(files::readText(file, std::size_t(1) << 30), where);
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
  // Everything matio says of the variable is checked before its data is read:
  // a complex variable's data is a pair of pointers (mat_complex_split_t),
  // not the numbers, and reading it as numbers reads past it.
  if (f.var->class_type != MAT_C_UINT16 && f.var->class_type != MAT_C_DOUBLE)
    throw DataError(where + ": d_depth: class " + std::to_string(int(f.var->class_type)) +
                    ", expected uint16 depth in mm");
  if (f.var->isComplex)
    throw DataError(where +
                    ": d_depth: complex (it has an imaginary part), expected real "
                    "uint16 depth in mm");
  if (f.var->isLogical) throw DataError(where + ": d_depth: logical, expected uint16 depth in mm");
  lastMatioMessage.clear();
  // matio reports a truncated zlib stream only through its log, so any message
  // while reading the data is a failure.
  const std::size_t valueBytes = f.var->class_type == MAT_C_UINT16 ? 2 : 8;
  if (Mat_VarReadDataAll(f.mat, f.var) != 0 || !f.var->data || !lastMatioMessage.empty() ||
      f.var->isComplex || std::size_t(f.var->data_size) != valueBytes ||
      f.var->nbytes < rows * cols * n * valueBytes)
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
                            const std::function<void(std::size_t, std::size_t)>& onFile,
                            const SubjectSplit& subjects) {
  if (subjects.train.empty() || subjects.test.empty())
    throw InvalidArgument("UTD-MHAD import: the train and test subject lists must not be empty");
  auto in = [](const std::vector<int>& list, int s) {
    return std::find(list.begin(), list.end(), s) != list.end();
  };
  for (const auto* list : {&subjects.train, &subjects.test})
    for (const int s : *list) {
      if (s < 1 || s > 8)
        throw InvalidArgument("UTD-MHAD import: subject " + std::to_string(s) +
                              " is not one of the data set's subjects 1-8");
      if (in(subjects.train, s) && in(subjects.test, s))
        throw InvalidArgument("UTD-MHAD import: subject " + std::to_string(s) +
                              " is in both the train and the test split");
    }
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
    if (in(subjects.train, parsed->subject) || in(subjects.test, parsed->subject))
      entries.push_back({e.path(), *parsed});
  }
  if (entries.empty())
    throw DataError(folder.string() + ": no *_depth.mat files of the chosen subjects");
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.name.action, a.name.subject, a.name.trial, a.path) <
           std::tie(b.name.action, b.name.subject, b.name.trial, b.path);
  });
  // a1_s1_t1 and a01_s1_t1 name one recording: which to keep is the user's call.
  for (std::size_t i = 1; i < entries.size(); ++i) {
    const auto& p = entries[i - 1].name;
    const auto& q = entries[i].name;
    if (std::tie(p.action, p.subject, p.trial) == std::tie(q.action, q.subject, q.trial))
      throw DataError(entries[i - 1].path.string() + " and " + entries[i].path.filename().string() +
                      ": both are action " + std::to_string(p.action) + ", subject " +
                      std::to_string(p.subject) + ", trial " + std::to_string(p.trial) +
                      " (one sequence); move one of them out of the folder");
  }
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
    const armi::Split split =
        in(subjects.train, e.name.subject) ? armi::Split::Train : armi::Split::Test;
    writer.beginSequence(id, split, cam, "s" + std::to_string(e.name.subject));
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
