#pragma once
// Online AdaBoost with feature selection (Grabner and Bischof, "On-line
// Boosting and Vision", CVPR 2006): the per-person appearance model of the
// tight association (METHOD.md sec. 2). Selectors pick, from one shared pool
// of weak classifiers (one per feature), the one with the least weighted
// error so far; each sample's importance is passed down the selectors as in
// Oza and Russell's online boosting. Deterministic: no random replacement.
#include <cstdint>
#include <vector>

namespace adhuc::tracking {

class OnlineBoostedClassifier {
 public:
  struct Parameters {
    int selectors = 16;  // weak classifiers in the strong one
    // Each weak classifier keeps a Gaussian per class, estimated by a Kalman
    // filter (Grabner's ClassifierThreshold); processNoise keeps it adapting
    // to an appearance that changes (turning, lighting) instead of freezing.
    float measurementNoise = 0.01f;
    float processNoise = 0.001f;
  };
  explicit OnlineBoostedClassifier(int features);
  OnlineBoostedClassifier(int features, Parameters p);

  // One labelled sample: positive (this person) or negative (anyone or anything else).
  void update(const std::vector<float>& x, bool positive);
  // In [-1, 1]: sum of alpha_n h_n(x) over the selectors, divided by the sum
  // of alpha_n. 0 until both classes have been seen.
  float confidence(const std::vector<float>& x) const;
  bool trained() const { return positives_ > 0 && negatives_ > 0; }
  int features() const { return int(weak_.size()); }

 private:
  struct Gaussian {
    float mean = 0, variance = 1, p = 1000;  // p: the Kalman filter's error variance
    bool seen = false;
    void update(float x, float r, float q);
  };
  struct Weak {
    Gaussian pos, neg;
    int classify(float x) const;  // +1 or -1; 0 before both classes
  };
  struct Selector {
    std::vector<double> correct, wrong;  // lambda sums per weak classifier
    int chosen = -1;
    double alpha = 0;
  };
  Parameters p_;
  std::vector<Weak> weak_;
  std::vector<Selector> selectors_;
  std::int64_t positives_ = 0, negatives_ = 0;
};

}  // namespace adhuc::tracking
