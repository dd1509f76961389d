// Online AdaBoost with feature selection (Grabner and Bischof, CVPR 2006).
#include "adhuc/tracking/online_boosting.hpp"

#include <algorithm>
#include <cmath>

#include "adhuc/error.hpp"

namespace adhuc::tracking {

void OnlineBoostedClassifier::Gaussian::update(float x, float r, float q) {
  if (!seen) {
    mean = x, variance = 1e-4f, p = 1000, seen = true;
    return;
  }
  p += q;
  const float k = p / (p + r);
  mean = k * x + (1 - k) * mean;
  variance = k * (x - mean) * (x - mean) + (1 - k) * variance;
  p = (1 - k) * p;
}

int OnlineBoostedClassifier::Weak::classify(float x) const {
  if (!pos.seen || !neg.seen) return 0;
  // Grabner's threshold classifier: halfway between the class means, on
  // the positive class's side.
  const float theta = 0.5f * (pos.mean + neg.mean);
  const int polarity = pos.mean >= neg.mean ? 1 : -1;
  return x >= theta ? polarity : -polarity;
}

OnlineBoostedClassifier::OnlineBoostedClassifier(int features)
    : OnlineBoostedClassifier(features, Parameters{}) {}

OnlineBoostedClassifier::OnlineBoostedClassifier(int features, Parameters p)
    : p_(p), weak_(std::size_t(std::max(0, features))) {
  if (features < 1 || p.selectors < 1)
    throw InvalidArgument("OnlineBoostedClassifier: needs at least one feature and one selector");
  selectors_.resize(std::size_t(std::min(p.selectors, features)));
  for (auto& s : selectors_) s.correct.assign(weak_.size(), 1.0), s.wrong.assign(weak_.size(), 1.0);
}

void OnlineBoostedClassifier::update(const std::vector<float>& x, bool positive) {
  if (x.size() != weak_.size())
    throw InvalidArgument("OnlineBoostedClassifier: sample has " + std::to_string(x.size()) +
                          " features, expected " + std::to_string(weak_.size()));
  (positive ? positives_ : negatives_) += 1;
  // The shared pool learns the sample once.
  for (std::size_t m = 0; m < weak_.size(); ++m)
    (positive ? weak_[m].pos : weak_[m].neg).update(x[m], p_.measurementNoise, p_.processNoise);
  const int y = positive ? 1 : -1;
  std::vector<int> h(weak_.size());
  for (std::size_t m = 0; m < weak_.size(); ++m) h[m] = weak_[m].classify(x[m]);
  std::vector<char> taken(weak_.size(), 0);
  double lambda = 1.0;  // the sample's importance
  for (auto& s : selectors_) {
    int best = -1;
    double bestError = 1.0;
    for (std::size_t m = 0; m < weak_.size(); ++m) {
      if (h[m] == y)
        s.correct[m] += lambda;
      else
        s.wrong[m] += lambda;
      const double e = s.wrong[m] / (s.correct[m] + s.wrong[m]);
      if (!taken[m] && e < bestError) best = int(m), bestError = e;
    }
    if (best < 0) break;
    taken[std::size_t(best)] = 1;
    s.chosen = best;
    const double e = std::clamp(bestError, 1e-6, 1.0 - 1e-6);
    s.alpha = e < 0.5 ? 0.5 * std::log((1 - e) / e) : 0.0;
    // Oza-Russell: a correctly classified sample matters less to the next selector.
    lambda *= h[std::size_t(best)] == y ? 1.0 / (2 * (1 - e)) : 1.0 / (2 * e);
  }
}

float OnlineBoostedClassifier::confidence(const std::vector<float>& x) const {
  if (!trained() || x.size() != weak_.size()) return 0.0f;
  double sum = 0, norm = 0;
  for (const auto& s : selectors_) {
    if (s.chosen < 0 || s.alpha <= 0) continue;
    sum += s.alpha * weak_[std::size_t(s.chosen)].classify(x[std::size_t(s.chosen)]);
    norm += s.alpha;
  }
  return norm > 0 ? float(sum / norm) : 0.0f;
}

}  // namespace adhuc::tracking
