// A chunk-aware libFuzzer mutator for the armi_frame_png target (its input:
// one byte choosing depth or color, then a PNG). libpng checks every
// chunk's CRC, so a byte mutation inside a chunk mostly stops there and the
// checks behind the decoder (colour type, bit depth, transparency, size)
// are rarely reached. This mutator changes the PNG at the chunk level (the
// IHDR's bit depth, colour type or size; a tRNS, PLTE or unknown chunk
// added; a chunk dropped, repeated or cut) or lets libFuzzer mutate the
// bytes, and then makes every CRC right again.
// docs/experiments/fuzzing-measurements.md has its runs.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize);

namespace {

constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";

struct Chunk {
  std::string type, data;
};

std::uint32_t be32(const std::string& b, std::size_t at) {
  return std::uint32_t(std::uint8_t(b[at])) << 24 | std::uint32_t(std::uint8_t(b[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(b[at + 2])) << 8 | std::uint32_t(std::uint8_t(b[at + 3]));
}
void putBe32(std::string& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b += char((v >> s) & 0xff);
}

// The chunks of a PNG (after its signature), ignoring CRCs; empty if the
// layout is broken.
std::vector<Chunk> parse(const std::string& png) {
  std::vector<Chunk> out;
  if (png.size() < 8 || png.compare(0, 8, std::string(kSignature, 8)) != 0) return {};
  for (std::size_t at = 8; at + 12 <= png.size();) {
    const std::uint32_t n = be32(png, at);
    if (n > png.size() - at - 12) return {};
    out.push_back({png.substr(at + 4, 4), png.substr(at + 8, n)});
    at += 12 + n;
  }
  return out;
}

// Chunks back into a PNG, every CRC computed.
std::string serialize(const std::vector<Chunk>& chunks) {
  std::string out(kSignature, 8);
  for (const auto& c : chunks) {
    putBe32(out, std::uint32_t(c.data.size()));
    const std::string body = c.type + c.data;
    out += body;
    putBe32(out, std::uint32_t(::crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                       uInt(body.size()))));
  }
  return out;
}

// Every chunk's CRC made right in place (after a byte mutation).
void fixCrcs(std::string& png) {
  for (std::size_t at = 8; at + 12 <= png.size();) {
    const std::uint32_t n = be32(png, at);
    if (n > png.size() - at - 12) return;
    const auto crc = std::uint32_t(
        ::crc32(0, reinterpret_cast<const Bytef*>(png.data() + at + 4), uInt(n + 4)));
    for (int k = 0; k < 4; ++k) png[at + 8 + n + std::size_t(k)] = char((crc >> (24 - 8 * k)) & 0xff);
    at += 12 + n;
  }
}

void mutateChunks(std::vector<Chunk>& c, std::mt19937& rng) {
  Chunk* ihdr = !c.empty() && c[0].type == "IHDR" && c[0].data.size() == 13 ? &c[0] : nullptr;
  switch (rng() % 7) {
    case 0:  // bit depth
      if (ihdr) ihdr->data[8] = char("\x01\x02\x04\x08\x10"[rng() % 5]);
      break;
    case 1:  // colour type: gray, RGB, palette, gray + alpha, RGBA
      if (ihdr) ihdr->data[9] = char("\x00\x02\x03\x04\x06"[rng() % 5]);
      break;
    case 2: {  // width or height one more, one less, or far larger
      if (!ihdr) break;
      const std::size_t at = rng() % 2 ? 0 : 4;
      std::uint32_t v = be32(ihdr->data, at);
      const std::uint32_t choices[] = {v + 1, v - 1, v * 2, 0, 1u << 20};
      v = choices[rng() % 5];
      std::string b;
      putBe32(b, v);
      ihdr->data.replace(at, 4, b);
      break;
    }
    case 3: {  // a transparency chunk (2 bytes for gray, 6 for RGB, a table for palette)
      std::string t(std::size_t("\x02\x06\x01\x04"[rng() % 4]), '\0');
      for (auto& ch : t) ch = char(rng());
      c.insert(c.begin() + std::ptrdiff_t(std::min<std::size_t>(1, c.size())), {"tRNS", t});
      break;
    }
    case 4: {  // a palette, or an unknown ancillary or critical chunk
      const char* types[] = {"PLTE", "gAMA", "zzZz", "ZZZZ", "iCCP"};
      std::string d(std::size_t(3 * (1 + rng() % 4)), '\x20');
      c.insert(c.begin() + std::ptrdiff_t(std::min<std::size_t>(1, c.size())), {types[rng() % 5], d});
      break;
    }
    case 5:  // a chunk dropped or repeated
      if (c.size() > 1) {
        const std::size_t k = rng() % c.size();
        if (rng() % 2)
          c.erase(c.begin() + std::ptrdiff_t(k));
        else
          c.insert(c.begin() + std::ptrdiff_t(k), c[k]);
      }
      break;
    default:  // a chunk's data cut
      if (!c.empty()) {
        auto& d = c[rng() % c.size()].data;
        d.resize(d.empty() ? 0 : rng() % d.size());
      }
  }
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t maxSize, unsigned int seed) {
  std::mt19937 rng(seed);
  if (size < 2) return LLVMFuzzerMutate(data, size, maxSize);
  std::string png(reinterpret_cast<const char*>(data + 1), size - 1);
  const unsigned way = rng() % 4;
  if (way == 0) return LLVMFuzzerMutate(data, size, maxSize);  // bytes, CRCs as they fall
  if (way == 1) {  // bytes, then every CRC made right
    png.resize(maxSize - 1);
    png.resize(LLVMFuzzerMutate(reinterpret_cast<std::uint8_t*>(png.data()), size - 1,
                                maxSize - 1));
    fixCrcs(png);
  } else {
    auto chunks = parse(png);
    if (chunks.empty()) return LLVMFuzzerMutate(data, size, maxSize);
    mutateChunks(chunks, rng);
    png = serialize(chunks);
  }
  if (png.size() + 1 > maxSize) return LLVMFuzzerMutate(data, size, maxSize);
  std::memcpy(data + 1, png.data(), png.size());
  return png.size() + 1;
}
