#pragma once
// The nearest-word assignment (sec. 5) and the chi-squared distance matrix
// as operations, shared by their conformance tests, `adhuc conformance` and
// the benchmarks.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"

namespace adhuc::recognition {

struct NearestWordProblem {
  std::string label;
  DescriptorMatrix descriptors;
  DescriptorMatrix words;
  NearestWordInput input() const { return {descriptors, words}; }
};

struct NearestWordOp {
  static constexpr const char* kName = "recognition.nearest_word";
  using Problem = NearestWordProblem;
  using Output = Image<std::int64_t>;

  // Values over the whole quantized range (zeros, saturated values), some
  // words equal to descriptors and some to each other (ties).
  static Problem makeProblem(int rows, int dims, int words, std::uint64_t seed);
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);
  static Output runReference(const Problem& p) { return nearestWordReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) { return backend.nearestWord(p.input()); }
  // Descriptors once, the words once per block of descriptors (cached), the result.
  static double bytesMoved(const Problem& p) {
    return double(p.descriptors.values().size()) * 2.0 + double(p.words.values().size()) * 2.0 +
           double(p.descriptors.rows()) * 16.0;
  }
  // Integer multiply-adds: rows x words x dims.
  static double operations(const Problem& p) {
    return double(p.descriptors.rows()) * double(p.words.rows()) * double(p.descriptors.dims());
  }
};

struct ChiSquaredProblem {
  std::string label;
  Image<float> a, b;
  ChiSquaredInput input() const { return {a, b}; }
};

struct ChiSquaredOp {
  static constexpr const char* kName = "recognition.chi_squared";
  using Problem = ChiSquaredProblem;
  using Output = Image<float>;

  // Normalized word histograms of random counts (many empty bins, bins empty
  // in both, one-word histograms, all-zero rows).
  static Problem makeProblem(int rowsA, int rowsB, int bins, std::uint64_t seed);
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);
  static Output runReference(const Problem& p) { return chiSquaredReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) {
    return backend.chiSquaredDistances(p.input());
  }
  static double bytesMoved(const Problem& p) {
    return double(p.a.sizeBytes() + p.b.sizeBytes()) + 4.0 * p.a.height() * p.b.height();
  }
  // Per pair and bin: add, subtract, multiply, divide, add.
  static double operations(const Problem& p) {
    return 5.0 * double(p.a.height()) * double(p.b.height()) * double(p.a.width());
  }
};

}  // namespace adhuc::recognition
