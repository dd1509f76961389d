#pragma once
// The bag-of-features codebook, METHOD.md sec. 5: k-means (k-means++ seeding)
// over sampled HOG3D descriptors, 1000 words from 200,000 descriptors by
// default. Descriptors are quantized to integers (kernel_abi.h) so that the
// nearest-word step runs on the backend with exact arithmetic and the whole
// k-means is deterministic for a seed on every backend.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "adhuc/image.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::recognition {

// Rows of quantized descriptors (Q8, saturated at ADHUC_MAX_WORD_VALUE), one
// per row of `values` (width = dimensions). `generation` identifies the
// contents for device-side copies: it changes whenever rows are added.
class DescriptorMatrix {
 public:
  DescriptorMatrix() = default;
  explicit DescriptorMatrix(int dims);
  int dims() const noexcept { return dims_; }
  int rows() const noexcept { return int(values_.size() / std::size_t(std::max(dims_, 1))); }
  void add(std::span<const float> descriptor);  // quantizes; throws on a wrong length
  void addQuantized(std::span<const std::uint16_t> row);
  std::span<const std::uint16_t> row(int i) const {
    return {values_.data() + std::size_t(i) * std::size_t(dims_), std::size_t(dims_)};
  }
  const std::vector<std::uint16_t>& values() const noexcept { return values_; }
  std::uint64_t generation() const noexcept { return generation_; }
  void reserve(std::size_t rows) { values_.reserve(rows * std::size_t(dims_)); }

 private:
  int dims_ = 0;
  std::vector<std::uint16_t> values_;
  std::uint64_t generation_ = 0;
};

std::uint16_t quantizeDescriptorValue(float v) noexcept;

struct NearestWordInput {
  const DescriptorMatrix& descriptors;
  const DescriptorMatrix& words;  // same dims, >= 1 row
  void validate() const;
};

// The CPU reference: per descriptor row, (word index, squared distance).
Image<std::int64_t> nearestWordReference(const NearestWordInput& input);

struct CodebookParameters {
  int words = 1000;        // paper sec. IV
  int samples = 200000;    // descriptors sampled for k-means (all if fewer)
  int maxIterations = 20;  // Lloyd iterations at most (stops early when stable)
  std::uint64_t seed = 1;  // sampling and k-means++ seeding
};

struct Codebook {
  DescriptorMatrix words;
  int iterations = 0;        // Lloyd iterations run
  std::int64_t changed = 0;  // assignments that changed in the last one
};

// Progress: (stage, done, total), stage "seeding" or "iteration".
using Progress = std::function<void(const std::string&, int, int)>;

// k-means over (a seeded sample of) `descriptors`. Throws InvalidArgument
// if there are fewer descriptors than words.
Codebook trainCodebook(Backend& backend, const DescriptorMatrix& descriptors,
                       const CodebookParameters& p, const Progress& progress = {});

// Word index of each descriptor.
std::vector<int> assignWords(Backend& backend, const DescriptorMatrix& descriptors,
                             const Codebook& codebook);

// A bag-of-words histogram: counts of each word, divided by their sum (all
// zeros for no descriptor).
std::vector<float> wordHistogram(std::span<const int> words, int wordCount);

// A multi-channel bag of words (DLMC-STIP's depth layers): channel c's counts
// in bins [c wordCount, (c + 1) wordCount), all divided by their one sum, so
// that how a person's features spread over the channels is kept (Ni et al.
// concatenate the layers' histograms; the normalization is this engine's,
// docs/recognition.md). `channels` holds one channel per word, in
// [0, channelCount); one channel is wordHistogram.
std::vector<float> wordHistogram(std::span<const int> words, std::span<const int> channels,
                                 int wordCount, int channelCount);

// A temporal pyramid of bags of words (an option, not the paper's; Laptev et
// al., CVPR 2008, bin features by time; Lazebnik et al., CVPR 2006, stack
// such grids as a pyramid): level l in [0, levels) cuts the frames from the
// earliest word's to the latest's into 2^l equal cells, word i falling in
// cell floor((frames[i] - first) 2^l / (last - first + 1)); the histogram is
// every cell's multi-channel bag, level by level and cell by cell (cell k of
// all levels at bins [k channelCount wordCount, (k + 1) channelCount
// wordCount), k counted over the levels in order), each count divided by
// (words x levels), so every level sums to 1 / levels and the order of
// motion is kept (sit-to-stand against stand-to-sit). One level is
// wordHistogram(words, channels, ...) exactly.
constexpr int kMaxTemporalLevels = 4;
// Cells over all of `levels` levels: 2^levels - 1.
int temporalCells(int levels);
std::vector<float> pyramidHistogram(std::span<const int> words, std::span<const int> channels,
                                    std::span<const std::int64_t> frames, int wordCount,
                                    int channelCount, int levels);

}  // namespace adhuc::recognition
