#include "adhuc/recognition/codebook.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>

#include "adhuc/backend.hpp"
#include "adhuc/kernel_abi.h"

namespace adhuc::recognition {

namespace {
std::uint64_t nextGeneration() {
  static std::atomic<std::uint64_t> counter{1};
  return counter.fetch_add(1);
}
}  // namespace

std::uint16_t quantizeDescriptorValue(float v) noexcept {
  if (!(v > 0.0f)) return 0;  // also NaN
  const double q = std::round(double(v) * (1 << ADHUC_WORD_FRAC_BITS));
  return std::uint16_t(std::min<double>(q, ADHUC_MAX_WORD_VALUE));
}

DescriptorMatrix::DescriptorMatrix(int dims) : dims_(dims), generation_(nextGeneration()) {
  if (dims < 1 || dims > ADHUC_MAX_WORD_DIMS)
    throw InvalidArgument("descriptor matrix: " + std::to_string(dims) + " dimensions (1-" +
                          std::to_string(ADHUC_MAX_WORD_DIMS) + ")");
}

void DescriptorMatrix::add(std::span<const float> d) {
  if (int(d.size()) != dims_)
    throw InvalidArgument("descriptor matrix: a descriptor of " + std::to_string(d.size()) +
                          " values, expected " + std::to_string(dims_));
  for (const float v : d) values_.push_back(quantizeDescriptorValue(v));
  generation_ = nextGeneration();
}

void DescriptorMatrix::addQuantized(std::span<const std::uint16_t> r) {
  // `r` may be one of this matrix's own rows: check it before the storage moves.
  if (int(r.size()) != dims_)
    throw InvalidArgument("descriptor matrix: a row of " + std::to_string(r.size()) +
                          " values, expected " + std::to_string(dims_));
  for (const auto v : r)
    if (v > ADHUC_MAX_WORD_VALUE)
      throw InvalidArgument("descriptor matrix: value " + std::to_string(v) + " > " +
                            std::to_string(ADHUC_MAX_WORD_VALUE));
  const std::vector<std::uint16_t> copy(r.begin(), r.end());
  values_.insert(values_.end(), copy.begin(), copy.end());
  generation_ = nextGeneration();
}

void NearestWordInput::validate() const {
  if (descriptors.dims() != words.dims())
    throw InvalidArgument("nearest word: descriptors have " + std::to_string(descriptors.dims()) +
                          " dimensions, words " + std::to_string(words.dims()));
  if (words.rows() < 1) throw InvalidArgument("nearest word: no word");
}

Image<std::int64_t> nearestWordReference(const NearestWordInput& in) {
  in.validate();
  Image<std::int64_t> out(2, in.descriptors.rows());
  for (int i = 0; i < in.descriptors.rows(); ++i) {
    const auto x = in.descriptors.row(i);
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    int bestWord = 0;
    for (int w = 0; w < in.words.rows(); ++w) {
      const auto c = in.words.row(w);
      std::int64_t d = 0;
      for (std::size_t k = 0; k < x.size(); ++k) {
        const std::int64_t diff = std::int64_t(x[k]) - std::int64_t(c[k]);
        d += diff * diff;
      }
      if (d < best) best = d, bestWord = w;
    }
    out.at(0, i) = bestWord;
    out.at(1, i) = best;
  }
  return out;
}

Codebook trainCodebook(Backend& backend, const DescriptorMatrix& all, const CodebookParameters& p,
                       const Progress& progress) {
  if (p.words < 1 || p.samples < 1 || p.maxIterations < 0)
    throw InvalidArgument("codebook: words, samples must be >= 1");
  std::mt19937_64 rng(p.seed);
  // A seeded sample without replacement (partial Fisher-Yates), in row order.
  std::vector<int> index(std::size_t(all.rows()));
  for (int i = 0; i < all.rows(); ++i) index[std::size_t(i)] = i;
  const int n = std::min(all.rows(), p.samples);
  for (int i = 0; i < n; ++i)
    std::swap(index[std::size_t(i)],
              index[std::size_t(i) + std::size_t(rng() % std::uint64_t(all.rows() - i))]);
  index.resize(std::size_t(n));
  std::sort(index.begin(), index.end());
  if (n < p.words)
    throw InvalidArgument("codebook: " + std::to_string(n) + " descriptors for " +
                          std::to_string(p.words) + " words");
  DescriptorMatrix x(all.dims());
  x.reserve(std::size_t(n));
  for (const int i : index) x.addQuantized(all.row(i));

  // k-means++ (Arthur and Vassilvitskii): each next centre drawn with
  // probability proportional to the squared distance to the nearest so far.
  DescriptorMatrix centres(all.dims());
  std::vector<std::int64_t> nearest(std::size_t(n), std::numeric_limits<std::int64_t>::max());
  int pick = int(rng() % std::uint64_t(n));
  for (int c = 0; c < p.words; ++c) {
    centres.addQuantized(x.row(pick));
    DescriptorMatrix one(all.dims());
    one.addQuantized(x.row(pick));
    const Image<std::int64_t> d = backend.nearestWord({x, one});
    std::int64_t total = 0;
    for (int i = 0; i < n; ++i) {
      nearest[std::size_t(i)] = std::min(nearest[std::size_t(i)], d.at(1, i));
      total += nearest[std::size_t(i)];
    }
    if (progress) progress("seeding", c + 1, p.words);
    if (c + 1 == p.words) break;
    if (total == 0) {  // every descriptor is already a centre: take the next distinct row
      pick = (pick + 1) % n;
      continue;
    }
    std::int64_t target = std::int64_t(rng() % std::uint64_t(total));
    pick = n - 1;
    for (int i = 0; i < n; ++i) {
      target -= nearest[std::size_t(i)];
      if (target < 0) {
        pick = i;
        break;
      }
    }
  }

  // Lloyd iterations: assignment on the backend, means on the host in exact
  // integers (rounded half up).
  Codebook book;
  std::vector<int> label(std::size_t(n), -1);
  const int dims = all.dims();
  for (int it = 0; it < p.maxIterations; ++it) {
    const Image<std::int64_t> a = backend.nearestWord({x, centres});
    std::int64_t changed = 0;
    for (int i = 0; i < n; ++i) {
      changed += label[std::size_t(i)] != int(a.at(0, i));
      label[std::size_t(i)] = int(a.at(0, i));
    }
    book.iterations = it + 1;
    book.changed = changed;
    if (progress) progress("iteration", it + 1, p.maxIterations);
    if (changed == 0) break;
    std::vector<std::int64_t> sum(std::size_t(p.words) * std::size_t(dims), 0);
    std::vector<std::int64_t> count(std::size_t(p.words), 0);
    for (int i = 0; i < n; ++i) {
      const auto r = x.row(i);
      std::int64_t* s = &sum[std::size_t(label[std::size_t(i)]) * std::size_t(dims)];
      for (int k = 0; k < dims; ++k) s[k] += r[std::size_t(k)];
      ++count[std::size_t(label[std::size_t(i)])];
    }
    // An empty word takes the descriptor farthest from its own word (the
    // lowest index on a tie), which then leaves that word.
    std::vector<std::int64_t> distance(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) distance[std::size_t(i)] = a.at(1, i);
    DescriptorMatrix next(dims);
    std::vector<std::uint16_t> row(static_cast<std::size_t>(dims));
    for (int w = 0; w < p.words; ++w) {
      if (count[std::size_t(w)] == 0) {
        const int far = int(std::max_element(distance.begin(), distance.end()) - distance.begin());
        distance[std::size_t(far)] = -1;
        next.addQuantized(x.row(far));
        continue;
      }
      const std::int64_t c = count[std::size_t(w)];
      for (int k = 0; k < dims; ++k)
        row[std::size_t(k)] = std::uint16_t(
            (2 * sum[std::size_t(w) * std::size_t(dims) + std::size_t(k)] + c) / (2 * c));
      next.addQuantized(row);
    }
    centres = std::move(next);
  }
  book.words = std::move(centres);
  return book;
}

std::vector<int> assignWords(Backend& backend, const DescriptorMatrix& descriptors,
                             const Codebook& codebook) {
  std::vector<int> words(std::size_t(descriptors.rows()));
  if (descriptors.rows() == 0) return words;
  const Image<std::int64_t> a = backend.nearestWord({descriptors, codebook.words});
  for (int i = 0; i < descriptors.rows(); ++i) words[std::size_t(i)] = int(a.at(0, i));
  return words;
}

std::vector<float> wordHistogram(std::span<const int> words, int wordCount) {
  std::vector<double> h(std::size_t(std::max(wordCount, 0)), 0.0);
  for (const int w : words) {
    if (w < 0 || w >= wordCount)
      throw InvalidArgument("word histogram: word " + std::to_string(w) + " of " +
                            std::to_string(wordCount));
    h[std::size_t(w)] += 1.0;
  }
  std::vector<float> out(h.size(), 0.0f);
  if (!words.empty())
    for (std::size_t i = 0; i < h.size(); ++i) out[i] = float(h[i] / double(words.size()));
  return out;
}

std::vector<float> wordHistogram(std::span<const int> words, std::span<const int> channels,
                                 int wordCount, int channelCount) {
  if (channels.size() != words.size())
    throw InvalidArgument("word histogram: " + std::to_string(channels.size()) + " channels for " +
                          std::to_string(words.size()) + " words");
  if (channelCount < 1 || wordCount < 0 || std::int64_t(wordCount) * channelCount > (1 << 30))
    throw InvalidArgument("word histogram: " + std::to_string(channelCount) + " channels of " +
                          std::to_string(wordCount) + " words");
  std::vector<int> bins(words.size());
  for (std::size_t i = 0; i < words.size(); ++i) {
    const int w = words[i], c = channels[i];
    if (w < 0 || w >= wordCount || c < 0 || c >= channelCount)
      throw InvalidArgument("word histogram: word " + std::to_string(w) + " of " +
                            std::to_string(wordCount) + " in channel " + std::to_string(c) +
                            " of " + std::to_string(channelCount));
    bins[i] = c * wordCount + w;
  }
  return wordHistogram(bins, wordCount * channelCount);
}

int temporalCells(int levels) {
  if (levels < 1 || levels > kMaxTemporalLevels)
    throw InvalidArgument("temporal pyramid: " + std::to_string(levels) + " levels (from 1 to " +
                          std::to_string(kMaxTemporalLevels) + ")");
  return (1 << levels) - 1;
}

std::vector<float> pyramidHistogram(std::span<const int> words, std::span<const int> channels,
                                    std::span<const std::int64_t> frames, int wordCount,
                                    int channelCount, int levels) {
  const int cells = temporalCells(levels);
  if (levels == 1) return wordHistogram(words, channels, wordCount, channelCount);
  if (frames.size() != words.size())
    throw InvalidArgument("temporal pyramid: " + std::to_string(frames.size()) + " frames for " +
                          std::to_string(words.size()) + " words");
  const std::vector<float> flat =
      wordHistogram(words, channels, wordCount, channelCount);  // checks
  const std::size_t block = flat.size();
  std::vector<double> counts(block * std::size_t(cells), 0.0);
  if (words.empty()) return std::vector<float>(counts.size(), 0.0f);
  const auto [lo, hi] = std::minmax_element(frames.begin(), frames.end());
  const std::int64_t first = *lo, span = *hi - *lo + 1;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::size_t bin =
        std::size_t(channels[i]) * std::size_t(wordCount) + std::size_t(words[i]);
    for (int l = 0, offset = 0; l < levels; offset += 1 << l, ++l) {
      const std::int64_t cell = ((frames[i] - first) << l) / span;  // in [0, 2^l)
      counts[std::size_t(offset + cell) * block + bin] += 1.0;
    }
  }
  const double total = double(words.size()) * double(levels);
  std::vector<float> out(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) out[i] = float(counts[i] / total);
  return out;
}

}  // namespace adhuc::recognition
