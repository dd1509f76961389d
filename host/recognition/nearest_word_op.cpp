#include "recognition/nearest_word_op.hpp"

#include <random>

#include "adhuc/kernel_abi.h"

namespace adhuc::recognition {

NearestWordProblem NearestWordOp::makeProblem(int rows, int dims, int words, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Problem p{"", DescriptorMatrix(dims), DescriptorMatrix(dims)};
  std::vector<std::uint16_t> r(static_cast<std::size_t>(dims));
  auto randomRow = [&] {
    for (auto& v : r) {
      const auto u = rng() % 10;
      v = u < 4   ? 0
          : u < 5 ? ADHUC_MAX_WORD_VALUE
                  : std::uint16_t(rng() % (ADHUC_MAX_WORD_VALUE + 1));
    }
  };
  for (int i = 0; i < rows; ++i) {
    randomRow();
    p.descriptors.addQuantized(r);
  }
  for (int w = 0; w < words; ++w) {
    const auto u = rng() % 8;
    if (u == 0 && rows > 0) {
      p.words.addQuantized(p.descriptors.row(int(rng() % std::uint64_t(rows))));  // distance 0
    } else if (u == 1 && w > 0) {
      const auto tie = p.words.row(int(rng() % std::uint64_t(w)));  // a tie between words
      r.assign(tie.begin(), tie.end());  // copied: adding may move the rows
      p.words.addQuantized(r);
    } else {
      randomRow();
      p.words.addQuantized(r);
    }
  }
  p.label = std::to_string(rows) + " descriptors of " + std::to_string(dims) + " against " +
            std::to_string(words) + " words, seed " + std::to_string(seed);
  return p;
}

std::vector<NearestWordProblem> NearestWordOp::conformanceProblems(
    const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed + 13000;
  auto add = [&](int rows, int dims, int words) {
    problems.push_back(makeProblem(rows, dims, words, seed++));
  };
  add(0, 1920, 5);  // no descriptor
  add(1, 1, 1);
  add(7, 3, 15);
  add(33, 17, 16);       // exactly one block of words
  add(65, 1920, 17);     // a block and one
  add(300, 1920, 1000);  // the paper's codebook
  add(12, 1920, 1000);   // one frame's features: the words split into 16 chunks
  add(2000, 1920, 1);    // one k-means++ seeding step
  add(1000, 1920, 64);
  std::mt19937_64 rng(options.seed ^ 0x30d5ull);
  for (int i = 0; i < options.randomCases; ++i)
    add(int(rng() % 300), 1 + int(rng() % 200), 1 + int(rng() % 70));
  return problems;
}

ChiSquaredProblem ChiSquaredOp::makeProblem(int rowsA, int rowsB, int bins, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto histograms = [&](int rows) {
    Image<float> m(bins, rows);
    for (int i = 0; i < rows; ++i) {
      const int kind = int(rng() % 6);
      std::vector<std::uint32_t> counts(std::size_t(bins), 0);
      const int draws = kind == 0 ? 0 : kind == 1 ? 1 : 1 + int(rng() % 5000);
      const int used = 1 + int(rng() % std::uint64_t(bins));  // only some bins occur
      for (int k = 0; k < draws; ++k) ++counts[std::size_t(rng() % std::uint64_t(used))];
      std::uint64_t total = 0;
      for (const auto c : counts) total += c;
      for (int k = 0; k < bins; ++k)
        m.at(k, i) = total ? float(double(counts[std::size_t(k)]) / double(total)) : 0.0f;
    }
    return m;
  };
  Problem p{"", histograms(rowsA), histograms(rowsB)};
  p.label = std::to_string(rowsA) + " x " + std::to_string(rowsB) + " histograms of " +
            std::to_string(bins) + " bins, seed " + std::to_string(seed);
  return p;
}

std::vector<ChiSquaredProblem> ChiSquaredOp::conformanceProblems(
    const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed + 15000;
  auto add = [&](int m, int n, int bins) { problems.push_back(makeProblem(m, n, bins, seed++)); };
  add(0, 5, 1000);
  add(5, 0, 1000);
  add(1, 1, 1);
  add(3, 7, 13);
  add(17, 19, 1000);
  add(273, 273, 1000);  // a training kernel matrix of the benchmark's size
  add(20, 300, 1000);   // prediction
  std::mt19937_64 rng(options.seed ^ 0xc412ull);
  for (int i = 0; i < options.randomCases; ++i)
    add(int(rng() % 40), int(rng() % 40), 1 + int(rng() % 1200));
  return problems;
}

}  // namespace adhuc::recognition
