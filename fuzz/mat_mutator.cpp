// A structure-aware libFuzzer mutator for MATLAB MAT 5 files (the utd_mat
// target only). Plain byte mutation cannot turn a real d_depth into a complex
// one: the flag is inside a zlib stream, and a complex array needs a second,
// equally long data element. This mutator parses the file into its elements
// (inflating compressed ones), changes one thing a hostile or damaged file
// could change (the complex, logical or class bits of the array flags, the
// imaginary part, the data type, a dimension, the compression), and writes it
// back; otherwise, or when the input is not a MAT file, libFuzzer's own
// byte mutation. docs/experiments/fuzzing-measurements.md has its runs.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize);

namespace {

constexpr std::uint32_t kMatrix = 14, kCompressed = 15, kUint32 = 6, kInt32 = 5;

struct Element {
  std::uint32_t type = 0;
  std::string data;
};

std::uint32_t u32(const std::string& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void putU32(std::string& b, std::uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); }

// Elements of `b` (small-format ones made normal); nullopt if damaged.
std::optional<std::vector<Element>> parse(const std::string& b) {
  std::vector<Element> out;
  std::size_t at = 0;
  while (at + 8 <= b.size()) {
    std::uint32_t type = u32(b, at), n = u32(b, at + 4);
    if (type >> 16) {  // small data element: size in the upper half, data in 4 bytes
      n = type >> 16, type &= 0xffff;
      if (n > 4) return std::nullopt;
      out.push_back({type, b.substr(at + 4, n)});
      at += 8;
      continue;
    }
    if (n > b.size() - at - 8) return std::nullopt;
    out.push_back({type, b.substr(at + 8, n)});
    at += 8 + n;
    if (type != kCompressed) at = (at + 7) & ~std::size_t(7);
  }
  return out;
}

std::string serialize(const std::vector<Element>& elements) {
  std::string out;
  for (const auto& e : elements) {
    putU32(out, e.type);
    putU32(out, std::uint32_t(e.data.size()));
    out += e.data;
    if (e.type != kCompressed) out.resize((out.size() + 7) & ~std::size_t(7), '\0');
  }
  return out;
}

std::optional<std::string> inflateAll(const std::string& z) {
  std::string out(std::max<std::size_t>(z.size() * 8, 1 << 16), '\0');
  for (int tries = 0; tries < 8; ++tries) {
    uLongf n = uLongf(out.size());
    const int rc = ::uncompress(reinterpret_cast<Bytef*>(out.data()), &n,
                                reinterpret_cast<const Bytef*>(z.data()), uLong(z.size()));
    if (rc == Z_OK) return out.substr(0, n);
    if (rc != Z_BUF_ERROR || out.size() > (64u << 20)) return std::nullopt;
    out.resize(out.size() * 4);
  }
  return std::nullopt;
}

std::string deflateAll(const std::string& raw) {
  uLongf n = ::compressBound(uLong(raw.size()));
  std::string out(n, '\0');
  ::compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(raw.data()),
              uLong(raw.size()), 1);
  out.resize(n);
  return out;
}

std::size_t storageBytes(std::uint32_t type) {
  switch (type) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 9:
    case 12:
    case 13:
      return 8;
    default:
      return 0;
  }
}

// One structural change to a matrix's sub-elements (flags, dims, name, parts).
void mutateMatrix(std::vector<Element>& m, std::mt19937& rng) {
  if (m.size() < 4 || m[0].type != kUint32 || m[0].data.size() != 8 || m[1].type != kInt32) return;
  std::uint32_t flags = u32(m[0].data, 0);
  const bool complex = flags & 0x800;
  switch (rng() % 7) {
    case 0:  // the complex flag alone: the parts no longer match it
      flags ^= 0x800;
      break;
    case 1:  // a complex array, as MATLAB writes one: the flag and an imaginary part
      if (complex && m.size() > 4) {
        m.pop_back();
      } else if (!complex) {
        m.push_back(m[3]);
      }
      flags ^= 0x800;
      break;
    case 2:  // logical
      flags ^= 0x200;
      break;
    case 3:  // another class (sparse, cell, struct, char, int8 ... uint64)
      flags = (flags & ~0xffu) | (rng() % 18);
      break;
    case 4: {  // another stored type for the data, its size following (or not)
      static const std::uint32_t types[] = {1, 2, 3, 4, 5, 6, 7, 9, 12, 13};
      const std::uint32_t t = types[rng() % 10];
      for (std::size_t k = 3; k < m.size(); ++k) {
        const std::size_t from = storageBytes(m[k].type), to = storageBytes(t);
        m[k].type = t;
        if (from && to && rng() % 4) m[k].data.resize(m[k].data.size() / from * to, '\x11');
      }
      break;
    }
    case 5: {  // a dimension changed: 0, 1, one more or less, or huge
      auto& d = m[1].data;
      if (d.size() < 4) break;
      const std::size_t k = (rng() % (d.size() / 4)) * 4;
      static const std::int32_t values[] = {0, 1, -1, 2, 239, 241, 319, 321, 0x7fffffff};
      std::int32_t v = values[rng() % 9];
      std::memcpy(d.data() + k, &v, 4);
      break;
    }
    default:  // a dimension added or dropped (rank 2 or 4)
      if (rng() % 2 && m[1].data.size() > 8)
        m[1].data.resize(m[1].data.size() - 4);
      else
        putU32(m[1].data, 1);
  }
  m[0].data.replace(0, 4, reinterpret_cast<const char*>(&flags), 4);
}

std::optional<std::string> mutateFile(const std::string& file, std::mt19937& rng,
                                      std::size_t maxSize) {
  if (file.size() < 136) return std::nullopt;
  auto top = parse(file.substr(128));
  if (!top || top->empty()) return std::nullopt;
  Element& e = top->front();
  bool compressed = e.type == kCompressed;
  std::string matrix;  // the miMATRIX element's own bytes (tag included)
  if (compressed) {
    auto raw = inflateAll(e.data);
    if (!raw) return std::nullopt;
    matrix = *raw;
  } else {
    matrix = serialize({e});
  }
  auto inner = parse(matrix);
  if (!inner || inner->size() != 1 || inner->front().type != kMatrix) return std::nullopt;
  auto sub = parse(inner->front().data);
  if (!sub) return std::nullopt;
  if (rng() % 8 == 0)
    compressed = !compressed;
  else
    mutateMatrix(*sub, rng);
  matrix = serialize({{kMatrix, serialize(*sub)}});
  if (!compressed && matrix.size() + 128 > maxSize) compressed = true;
  e = compressed ? Element{kCompressed, deflateAll(matrix)} : *parse(matrix)->begin();
  std::string out = file.substr(0, 128) + serialize(*top);
  if (out.size() > maxSize) return std::nullopt;
  return out;
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t maxSize, unsigned int seed) {
  std::mt19937 rng(seed);
  if (rng() % 4 != 0) {  // three times in four: a structural change
    const std::string file(reinterpret_cast<const char*>(data), size);
    if (auto out = mutateFile(file, rng, maxSize)) {
      std::memcpy(data, out->data(), out->size());
      return out->size();
    }
  }
  return LLVMFuzzerMutate(data, size, maxSize);
}
