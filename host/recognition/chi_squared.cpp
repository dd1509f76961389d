#include "adhuc/recognition/chi_squared.hpp"

#include <cfloat>
#include <cmath>
#include <cstdint>

namespace adhuc::recognition {

void ChiSquaredInput::validate() const {
  if (a.width() != b.width())
    throw InvalidArgument("chi-squared: histograms of " + std::to_string(a.width()) + " and " +
                          std::to_string(b.width()) + " bins");
  // Branch-free, so that it vectorizes (a frame checks the model's 268,000
  // training values): NaN fails both comparisons, infinity the second.
  std::uint32_t bad = 0;
  for (const Image<float>* m : {&a, &b})
    for (const float v : m->pixels())
      bad |= std::uint32_t(!(v >= 0.0f)) | std::uint32_t(!(v <= FLT_MAX));
  if (bad) throw InvalidArgument("chi-squared: a histogram value is negative or not finite");
}

// sec. 5: D(x, y) = sum_i (x_i - y_i)^2 / (x_i + y_i), in the order kernel_abi.h fixes.
Image<float> chiSquaredReference(const ChiSquaredInput& in) {
  in.validate();
  Image<float> out(in.b.height(), in.a.height());
  for (int i = 0; i < in.a.height(); ++i)
    for (int j = 0; j < in.b.height(); ++j) {
      float d = 0.0f;
      for (int k = 0; k < in.a.width(); ++k) {
        const float x = in.a.at(k, i), y = in.b.at(k, j);
        const float s = x + y;
        if (s > 0.0f) {
          const float diff = x - y;
          const float num = diff * diff;
          d = d + num / s;
        }
      }
      out.at(j, i) = d;
    }
  return out;
}

Image<float> chiSquaredKernel(const Image<float>& distances, double gamma) {
  Image<float> k(distances.width(), distances.height());
  for (std::size_t i = 0; i < k.pixelCount(); ++i)
    k.data()[i] = float(std::exp(-gamma * double(distances.data()[i])));
  return k;
}

Image<float> histogramRows(const std::vector<std::vector<float>>& histograms, int bins) {
  Image<float> m(bins, int(histograms.size()));
  for (std::size_t i = 0; i < histograms.size(); ++i) {
    if (int(histograms[i].size()) != bins)
      throw InvalidArgument("histogram " + std::to_string(i) + " has " +
                            std::to_string(histograms[i].size()) + " bins, expected " +
                            std::to_string(bins));
    for (int k = 0; k < bins; ++k) m.at(k, int(i)) = histograms[i][std::size_t(k)];
  }
  return m;
}

}  // namespace adhuc::recognition
