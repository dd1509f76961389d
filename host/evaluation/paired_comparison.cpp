// McNemar's exact test: include/adhuc/evaluation/paired_comparison.hpp.
#include "adhuc/evaluation/paired_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "adhuc/error.hpp"

namespace adhuc::evaluation {

double mcnemarExactP(int onlyFirst, int onlySecond) {
  if (onlyFirst < 0 || onlySecond < 0)
    throw InvalidArgument("mcnemarExactP: counts must not be negative (got " +
                          std::to_string(onlyFirst) + " and " + std::to_string(onlySecond) + ")");
  const int n = onlyFirst + onlySecond, k = std::min(onlyFirst, onlySecond);
  if (n == 0) return 1.0;
  // P(X <= k) for X ~ Binomial(n, 1/2), each term in logs: C(n, i) / 2^n
  // under- and overflows doubles long before n reaches a test set's size.
  double tail = 0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

PairedComparison comparePaired(const std::vector<ScoredInstance>& first,
                               const std::vector<ScoredInstance>& second) {
  auto index = [](const std::vector<ScoredInstance>& list) {
    std::map<std::string, bool> m;
    for (const auto& s : list)
      if (!m.emplace(s.key, s.correct).second)
        throw InvalidArgument("comparePaired: instance '" + s.key + "' is listed twice");
    return m;
  };
  const auto a = index(first), b = index(second);
  PairedComparison r;
  for (const auto& [key, right] : a) {
    const auto it = b.find(key);
    if (it == b.end()) continue;
    ++r.paired;
    r.onlyFirst += right && !it->second;
    r.onlySecond += !right && it->second;
  }
  r.p = mcnemarExactP(r.onlyFirst, r.onlySecond);
  return r;
}

}  // namespace adhuc::evaluation
