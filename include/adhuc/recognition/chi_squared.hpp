#pragma once
// The chi-squared kernel of the recognition SVMs, METHOD.md sec. 5:
// K(x, y) = exp(-gamma D(x, y)), D(x, y) = sum (x_i - y_i)^2 / (x_i + y_i).
// The distance matrix runs on the backend (kernel_abi.h fixes its float
// arithmetic); exp on the host.
#include <cstdint>
#include <vector>

#include "adhuc/image.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::recognition {

// Histograms as rows of equal length (width = bins).
struct ChiSquaredInput {
  const Image<float>& a;  // M x bins
  const Image<float>& b;  // N x bins
  void validate() const;  // same bins, finite and non-negative values
};

// The CPU reference: M x N distances (row i of a against row j of b at (j, i)).
Image<float> chiSquaredReference(const ChiSquaredInput& input);

// K = exp(-gamma D), entry by entry, in double then rounded to float.
Image<float> chiSquaredKernel(const Image<float>& distances, double gamma);

// Histograms as an image, one per row.
Image<float> histogramRows(const std::vector<std::vector<float>>& histograms, int bins);

}  // namespace adhuc::recognition
