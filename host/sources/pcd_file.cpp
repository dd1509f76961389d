// Our own PCD v0.7 reader (pointclouds.org/documentation/tutorials/
// pcd_file_format). PCL's PCDReader trusts what the header says and crashed,
// aborted or read out of bounds on fuzzed files (fuzz/regressions/pcd/); the
// header checks we put in front of it did not end that, each fuzz run found
// another way (the last: a second FIELDS line; docs/reliability.md). This
// reader checks every
// count against the bytes before using it, and tests/test_pcd_sources.cpp
// holds it to PCL's own reading, value for value, on real and PCL-written
// files of all three encodings.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>

#include "adhuc/sources/pcd_sequence.hpp"

namespace fs = std::filesystem;

namespace adhuc::pcd {

namespace {

struct Field {
  std::string name;
  std::size_t size = 0;   // bytes of one value: 1, 2, 4 or 8
  char type = 0;          // F float, U unsigned, I signed
  std::size_t count = 1;  // values per point
  std::size_t bytes() const { return size * count; }
};

struct Header {
  std::vector<Field> fields;
  std::uint64_t width = 0, height = 0, points = 0;
  std::string data;           // ascii, binary or binary_compressed
  std::size_t bodyStart = 0;  // first byte after the DATA line
};

constexpr std::uint64_t kMostPoints = 100'000'000;  // 1.2 GB of x y z alone
// What one file may unpack to, and be: a 640x480 x y z rgba frame is 4.9 MB
// binary, about 20 MB ascii; a header cannot make us allocate more.
constexpr std::uint64_t kMostPayloadBytes = 1ull << 30;
constexpr std::uint64_t kMostFileBytes = 1ull << 30;
constexpr std::size_t kMostValuesPerPoint = 4096;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw DataError(where + ": not a readable PCD file (" + what + ")");
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t e = i;
    while (e < line.size() && line[e] != ' ' && line[e] != '\t' && line[e] != '\r') ++e;
    if (e > i) out.push_back(line.substr(i, e - i));
    i = e;
  }
  return out;
}

std::string shown(std::string_view s) { return std::string(s.substr(0, 20)); }

std::uint64_t count(std::string_view v, const std::string& key, const std::string& where) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
  if (ec != std::errc() || end != v.data() + v.size())
    fail(where, key + " \"" + shown(v) + "\" is not a count");
  return n;
}

Header readHeader(std::string_view bytes, const std::string& where) {
  Header h;
  std::map<std::string, bool> seen;
  std::vector<std::string_view> names, sizes, types, counts;
  std::size_t pos = 0;
  while (h.data.empty()) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos || eol - pos > 4096) fail(where, "header ends before DATA");
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!std::all_of(line.begin(), line.end(), [](unsigned char c) {
          return c == '\t' || c == '\r' || (c >= 0x20 && c < 0x7f);
        }))
      fail(where, "a header line holds bytes that are not ASCII text");
    const auto tok = tokens(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string key(tok[0]);
    static const char* const kKeys[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                        "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
      fail(where, "unknown header line \"" + shown(line) + "\"");
    if (seen[key]) fail(where, key + " given twice");
    seen[key] = true;
    const std::vector<std::string_view> rest(tok.begin() + 1, tok.end());
    auto one = [&]() -> std::string_view {
      if (rest.size() != 1) fail(where, key + " takes one value");
      return rest[0];
    };
    if (key == "FIELDS")
      names = rest;
    else if (key == "SIZE")
      sizes = rest;
    else if (key == "TYPE")
      types = rest;
    else if (key == "COUNT")
      counts = rest;
    else if (key == "WIDTH")
      h.width = count(one(), key, where);
    else if (key == "HEIGHT")
      h.height = count(one(), key, where);
    else if (key == "POINTS")
      h.points = count(one(), key, where);
    else if (key == "DATA")
      h.data = std::string(one());
  }
  h.bodyStart = pos;
  if (names.empty()) fail(where, "FIELDS missing");
  if (sizes.size() != names.size()) fail(where, "FIELDS and SIZE disagree");
  if (types.size() != names.size()) fail(where, "FIELDS and TYPE disagree");
  if (!counts.empty() && counts.size() != names.size()) fail(where, "FIELDS and COUNT disagree");
  std::size_t values = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Field f;
    f.name = std::string(names[i]);
    f.size = std::size_t(count(sizes[i], "SIZE", where));
    if (types[i].size() != 1 || std::string_view("FUI").find(types[i][0]) == std::string::npos)
      fail(where, "TYPE \"" + shown(types[i]) + "\" is not F, U or I");
    f.type = types[i][0];
    if (!counts.empty()) f.count = std::size_t(count(counts[i], "COUNT", where));
    if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)
      fail(where, "SIZE of " + f.name + " is not 1, 2, 4 or 8");
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      fail(where, "SIZE of float field " + f.name + " is not 4 or 8");
    if (f.count < 1 || f.count > kMostValuesPerPoint)
      fail(where, "COUNT of " + f.name + " is out of range");
    values += f.count;
    h.fields.push_back(f);
  }
  if (values > kMostValuesPerPoint) fail(where, "more than 4096 values per point");
  if (!seen["WIDTH"] || !seen["HEIGHT"]) fail(where, "WIDTH or HEIGHT missing");
  if (h.width == 0 || h.height == 0 || h.width > kMostPoints || h.height > kMostPoints ||
      h.width * h.height > kMostPoints)
    fail(where, "WIDTH x HEIGHT out of range");
  if (!seen["POINTS"]) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    fail(where, "POINTS " + std::to_string(h.points) + " != WIDTH x HEIGHT " +
                    std::to_string(h.width * h.height));
  return h;
}

// liblzf's format (Marc Lehmann; PCL writes binary_compressed with it): a
// control byte below 32 starts a run of ctrl + 1 literal bytes; any other is a
// back reference of (ctrl >> 5) + 2 bytes (7 means: plus the next byte) at
// distance ((ctrl & 31) << 8) + next byte + 1. Every read and copy is bounded.
bool lzfDecompress(std::string_view in, std::vector<unsigned char>& out) {
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    const unsigned ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (ip + len > in.size() || op + len > out.size()) return false;
      std::memcpy(out.data() + op, in.data() + ip, len);
      ip += len, op += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in.size()) return false;
        len += static_cast<unsigned char>(in[ip++]);
      }
      if (ip >= in.size()) return false;
      const std::size_t back = ((ctrl & 31u) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
      len += 2;
      if (back > op || op + len > out.size()) return false;
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // may overlap
    }
  }
  return op == out.size();
}

// One value of a field, from its bytes (PCD is little-endian, as written by
// PCL on every platform it supports).
double numberAt(const unsigned char* p, const Field& f) {
  auto get = [p]<class T>(T) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return double(v);
  };
  switch (f.type) {
    case 'F':
      return f.size == 4 ? get(float{}) : get(double{});
    case 'U':
      return f.size == 1   ? get(std::uint8_t{})
             : f.size == 2 ? get(std::uint16_t{})
             : f.size == 4 ? get(std::uint32_t{})
                           : get(std::uint64_t{});
    default:
      return f.size == 1   ? get(std::int8_t{})
             : f.size == 2 ? get(std::int16_t{})
             : f.size == 4 ? get(std::int32_t{})
                           : get(std::int64_t{});
  }
}

// One ASCII value as the bytes the binary encodings would hold. PCL writes
// the float-typed "rgb" field as the integer of its bits ("several fully
// opaque colors are NaN as floats"), older writers as a float; both read.
bool parseValue(std::string_view t, const Field& f, unsigned char* out) {
  const char* b = t.data();
  const char* e = t.data() + t.size();
  auto store = [out]<class T>(T v) { std::memcpy(out, &v, sizeof v); };
  auto integer = [&]<class T>(T) {
    T v{};
    const auto [end, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || end != e) return false;
    store(v);
    return true;
  };
  if (f.type == 'F' && f.size == 4 && f.name == "rgb" && integer(std::uint32_t{})) return true;
  if (f.type == 'F') {
    // strtod/strtof read "nan" and "inf" as PCL's writer prints them.
    const std::string s(t);
    char* end = nullptr;
    if (f.size == 4) {
      const float v = std::strtof(s.c_str(), &end);
      store(v);
    } else {
      const double v = std::strtod(s.c_str(), &end);
      store(v);
    }
    return end == s.c_str() + s.size();
  }
  if (f.type == 'U')
    return f.size == 1   ? integer(std::uint8_t{})
           : f.size == 2 ? integer(std::uint16_t{})
           : f.size == 4 ? integer(std::uint32_t{})
                         : integer(std::uint64_t{});
  return f.size == 1   ? integer(std::int8_t{})
         : f.size == 2 ? integer(std::int16_t{})
         : f.size == 4 ? integer(std::int32_t{})
                       : integer(std::int64_t{});
}

}  // namespace

PcdCloud parsePcd(std::string_view bytes, const std::string& where) {
  const Header h = readHeader(bytes, where);
  const std::string_view body = bytes.substr(h.bodyStart);
  const std::size_t n = std::size_t(h.points);
  std::size_t pointBytes = 0;
  std::vector<std::size_t> offset;  // of each field inside one point
  for (const Field& f : h.fields) offset.push_back(pointBytes), pointBytes += f.bytes();
  const std::uint64_t payload = std::uint64_t(n) * pointBytes;
  if (payload > kMostPayloadBytes)
    fail(where, "POINTS x point size is " + std::to_string(payload) + " bytes, more than 1 GiB");

  // Every encoding ends as `payload` bytes; `at(p, i)` finds field i of
  // point p in them (points one after another, or fields one after another).
  std::vector<unsigned char> owned;
  const unsigned char* data = nullptr;
  bool fieldMajor = false;
  if (h.data == "binary") {
    if (body.size() < payload)
      fail(where, "binary data shorter than POINTS x point size (truncated)");
    data = reinterpret_cast<const unsigned char*>(body.data());
  } else if (h.data == "binary_compressed") {
    if (body.size() < 8) fail(where, "compressed data header missing (truncated)");
    std::uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, body.data(), 4);
    std::memcpy(&unpacked, body.data() + 4, 4);
    if (unpacked != payload)
      fail(where, "compressed data unpacks to " + std::to_string(unpacked) +
                      " bytes, POINTS need " + std::to_string(payload));
    if (body.size() - 8 < packed)
      fail(where, "compressed data shorter than its header says (truncated)");
    // LZF writes at most 264 bytes for 3 of input: a block cannot unpack past
    // 88 x its size (so a lying header cannot make us allocate).
    if (payload > 88ull * packed + 32)
      fail(where, "a compressed block of " + std::to_string(packed) + " bytes cannot unpack to " +
                      std::to_string(payload));
    owned.resize(std::size_t(payload));
    if (!lzfDecompress(body.substr(8, packed), owned))
      fail(where, "compressed data is damaged (LZF stream does not unpack to its size)");
    data = owned.data();
    fieldMajor = true;
  } else if (h.data == "ascii") {
    // One line per point, one number per value; blank lines are skipped.
    // Each value takes at least two bytes of text and at most 8 of binary.
    if (payload > 4 * (std::uint64_t(body.size()) + 1))
      fail(where, "ascii data of " + std::to_string(body.size()) + " bytes cannot hold " +
                      std::to_string(n) + " points (truncated)");
    owned.resize(std::size_t(payload));
    std::size_t pos = 0, p = 0;
    while (p < n && pos < body.size()) {
      std::size_t eol = body.find('\n', pos);
      if (eol == std::string_view::npos) eol = body.size();
      const auto tok = tokens(body.substr(pos, eol - pos));
      pos = eol + 1;
      if (tok.empty()) continue;
      std::size_t t = 0, values = 0;
      for (const Field& f : h.fields) values += f.count;
      if (tok.size() != values)
        fail(where, "point " + std::to_string(p) + " has " + std::to_string(tok.size()) +
                        " values, FIELDS and COUNT say " + std::to_string(values));
      unsigned char* out = owned.data() + p * pointBytes;
      for (const Field& f : h.fields)
        for (std::size_t c = 0; c < f.count; ++c, ++t, out += f.size)
          if (!parseValue(tok[t], f, out))
            fail(where, "point " + std::to_string(p) + ": \"" + shown(tok[t]) +
                            "\" is not a value of " + f.name + " (TYPE " + f.type + " SIZE " +
                            std::to_string(f.size) + ")");
      ++p;
    }
    if (p < n)
      fail(where, "ascii data has " + std::to_string(p) + " points, POINTS says " +
                      std::to_string(n) + " (truncated)");
    data = owned.data();
  } else {
    fail(where, "DATA " + shown(h.data) + " is not ascii, binary or binary_compressed");
  }
  std::vector<std::size_t> fieldStart;  // field-major: where each field's run begins
  for (std::size_t i = 0, s = 0; i < h.fields.size(); s += n * h.fields[i].bytes(), ++i)
    fieldStart.push_back(s);
  auto at = [&](std::size_t p, std::size_t i) {
    return data +
           (fieldMajor ? fieldStart[i] + p * h.fields[i].bytes() : p * pointBytes + offset[i]);
  };
  auto find = [&](const char* name) -> std::ptrdiff_t {
    for (std::size_t i = 0; i < h.fields.size(); ++i)
      if (h.fields[i].name == name) return std::ptrdiff_t(i);
    return -1;
  };

  PcdCloud c;
  c.width = int(h.width);
  c.height = int(h.height);
  std::vector<float>* axes[] = {&c.x, &c.y, &c.z};
  const char* const axisNames[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const std::ptrdiff_t i = find(axisNames[a]);
    if (i < 0) throw DataError(where + ": field " + axisNames[a] + " missing");
    const Field& f = h.fields[std::size_t(i)];
    if (f.type != 'F' || f.count != 1)
      throw DataError(where + ": field " + f.name + " is not one float per point (TYPE " + f.type +
                      " COUNT " + std::to_string(f.count) + ")");
    axes[a]->resize(n);
    for (std::size_t p = 0; p < n; ++p) (*axes[a])[p] = float(numberAt(at(p, std::size_t(i)), f));
  }
  std::ptrdiff_t rgb = find("rgb");
  if (rgb < 0) rgb = find("rgba");
  if (rgb >= 0) {
    const Field& f = h.fields[std::size_t(rgb)];
    if (f.size != 4 || f.count != 1)
      throw DataError(where + ": field " + f.name + " is not 4 packed bytes per point (SIZE " +
                      std::to_string(f.size) + " COUNT " + std::to_string(f.count) + ")");
    c.color.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
      std::uint32_t v;  // 0xAARRGGBB whatever TYPE says (PCL packs it so)
      std::memcpy(&v, at(p, std::size_t(rgb)), 4);
      c.color[p] = {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
    }
  }
  return c;
}

PcdCloud readPcdCloud(const fs::path& file) {
  const std::string where = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(where + ": missing");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw DataError(where + ": cannot be read (" + ec.message() + ")");
  if (size > kMostFileBytes)
    throw DataError(where + ": " + std::to_string(size) +
                    " bytes, more than a PCD frame can be (1 GiB)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(where + ": cannot be opened");
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  if (in.bad()) throw DataError(where + ": read failed");
  return parsePcd(bytes, where);
}

}  // namespace adhuc::pcd
