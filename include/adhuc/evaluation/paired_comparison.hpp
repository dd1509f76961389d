#pragma once
// Two classifiers scored on the same test instances, instance by instance:
// whether a difference in accuracy is more than the instances' noise.
// McNemar's test in its exact form (McNemar 1947; the exact binomial
// version as Dietterich 1998 recommends for comparing two learned
// classifiers on one test set): only the instances exactly one of the two
// gets right carry information; under "equally good" each of those is
// either one's with probability 1/2, so the count of the first's is
// Binomial(b + c, 1/2), and the two-sided p-value is twice its smaller tail,
// at most 1. Used by `adhuc compare` to pair every row with AdHuC's
// (docs/recognition.md, "Paired differences").
#include <string>
#include <vector>

namespace adhuc::evaluation {

// The two-sided exact McNemar p-value for `onlyFirst` instances only the
// first got right and `onlySecond` only the second: 1 when both are 0.
// InvalidArgument for a negative count.
double mcnemarExactP(int onlyFirst, int onlySecond);

struct PairedComparison {
  int paired = 0;      // instances both were scored on
  int onlyFirst = 0;   // the first right, the second wrong
  int onlySecond = 0;  // the second right, the first wrong
  double p = 1.0;      // mcnemarExactP(onlyFirst, onlySecond)
};

// One scored instance, named so that two runs' lists can be paired.
struct ScoredInstance {
  std::string key;  // the same instance has the same key in both lists
  bool correct = false;
};

// Pairs the instances of `first` and `second` by key (each key at most once
// in each list; InvalidArgument naming a repeated key) and tests the
// difference; instances in only one list are left out (`paired` says how
// many were used).
PairedComparison comparePaired(const std::vector<ScoredInstance>& first,
                               const std::vector<ScoredInstance>& second);

}  // namespace adhuc::evaluation
