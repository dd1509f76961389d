#include "adhuc/features/harris3d.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "adhuc/error.hpp"
#include "adhuc/kernel_abi.h"
#include "whole_frame.hpp"

namespace adhuc::features {

namespace {

// Sampled Gaussian of variance `variance`, radius ceil(3 sigma), summing to 1.
std::vector<float> gaussianTaps(double variance) {
  const double sigma = std::sqrt(variance);
  const int r = int(std::ceil(3.0 * sigma));
  std::vector<double> g(std::size_t(2 * r + 1));
  double sum = 0;
  for (int j = -r; j <= r; ++j) sum += g[std::size_t(j + r)] = std::exp(-j * j / (2.0 * variance));
  std::vector<float> out;
  for (double v : g) out.push_back(float(v / sum));
  return out;
}

int radius(const std::vector<float>& taps) { return int(taps.size() / 2); }

// Separable spatial Gaussian; the frame's edge is repeated outward (no
// gradient across the border).
Image<float> blur(const Image<float>& in, const std::vector<float>& taps) {
  Image<float> out(in.width(), in.height());
  const cv::Mat k(int(taps.size()), 1, CV_32F, const_cast<float*>(taps.data()));
  const cv::Mat src(in.height(), in.width(), CV_32F, const_cast<float*>(in.data()));
  cv::Mat dst(out.height(), out.width(), CV_32F, out.data());
  cv::sepFilter2D(src, dst, CV_32F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  return out;
}

// sum_j taps[j] frames[j]: the temporal Gaussian over a window of frames.
template <class Get>
Image<float> weighted(const std::vector<float>& taps, int width, int height, Get frame) {
  Image<float> out(width, height);
  float* o = out.data();
  const std::size_t n = out.pixels().size();
  for (std::size_t j = 0; j < taps.size(); ++j) {
    const float w = taps[j];
    const float* f = frame(j).data();
    for (std::size_t i = 0; i < n; ++i) o[i] += w * f[i];
  }
  return out;
}

}  // namespace

Harris3dDetector::Harris3dDetector(Harris3dParameters p) : p_(p) {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(p.sigmaSq) || !positive(p.tauSq) || !positive(p.s) || !(p.k >= 0) ||
      !std::isfinite(p.k) || !(p.threshold >= 0) || !std::isfinite(p.threshold))
    throw InvalidArgument("harris3d: scales and s must be positive, k and the threshold >= 0");
  // Bounded so that the filters' taps stay small (a model file gives these).
  if (std::max(p.sigmaSq, p.tauSq) * std::max(p.s, 1.0) > 100.0)
    throw InvalidArgument("harris3d: local or integration scales past 10 pixels or frames");
  localSpace_ = gaussianTaps(p.sigmaSq);
  localTime_ = gaussianTaps(p.tauSq);
  integSpace_ = gaussianTaps(p.s * p.sigmaSq);
  integTime_ = gaussianTaps(p.s * p.tauSq);
  // L lags rt frames, its time derivative one more, mu ri more, the
  // maximum over t +- 1 one more.
  latency_ = radius(localTime_) + 1 + radius(integTime_) + 1;
}

std::vector<Feature> Harris3dDetector::process(const saliency::ChannelFrame& frame) {
  if (!p_.depth && !frame.hasColor())
    throw InvalidArgument("color-harris3d needs color frames; frame " +
                          std::to_string(frame.index) + " has depth only");
  if (frame.index != next_ || frame.width() != width_ || frame.height() != height_) {
    smoothed_.clear(), local_.clear(), products_.clear(), harris_.clear();
    width_ = frame.width(), height_ = frame.height();
  }
  next_ = frame.index + 1;
  const int w = width_, h = height_;
  if (w < 3 || h < 3) return {};

  // The channel as samples: luma / 255, or centimetres / 255 (1 = 2.55 m).
  Image<float> f(w, h);
  const Image<std::uint16_t>& source = p_.depth ? frame.depthCm : frame.intensity;
  for (std::size_t i = 0; i < f.pixels().size(); ++i)
    f.data()[i] = float(source.data()[i]) / 255.0f;

  smoothed_.push_back(blur(f, localSpace_));
  if (smoothed_.size() > localTime_.size()) smoothed_.pop_front();
  if (smoothed_.size() < localTime_.size()) return {};

  // L at frame n - rt.
  local_.push_back(weighted(localTime_, w, h,
                            [&](std::size_t j) -> const Image<float>& { return smoothed_[j]; }));
  if (local_.size() > 3) local_.pop_front();
  if (local_.size() < 3) return {};

  // grad L at frame n - rt - 1 by central differences (one-sided 0 at the edge).
  const Image<float>& L = local_[1];
  Products P;
  for (auto& v : P.v) v = Image<float>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float lx = x > 0 && x < w - 1 ? 0.5f * (L.at(x + 1, y) - L.at(x - 1, y)) : 0.0f;
      const float ly = y > 0 && y < h - 1 ? 0.5f * (L.at(x, y + 1) - L.at(x, y - 1)) : 0.0f;
      const float lt = 0.5f * (local_[2].at(x, y) - local_[0].at(x, y));
      P.v[0].at(x, y) = lx * lx, P.v[1].at(x, y) = ly * ly, P.v[2].at(x, y) = lt * lt;
      P.v[3].at(x, y) = lx * ly, P.v[4].at(x, y) = lx * lt, P.v[5].at(x, y) = ly * lt;
    }
  for (auto& v : P.v) v = blur(v, integSpace_);
  products_.push_back(std::move(P));
  if (products_.size() > integTime_.size()) products_.pop_front();
  if (products_.size() < integTime_.size()) return {};

  // mu and H at frame n - rt - 1 - ri.
  Image<float> mu[6];
  for (int c = 0; c < 6; ++c)
    mu[c] = weighted(integTime_, w, h,
                     [&](std::size_t j) -> const Image<float>& { return products_[j].v[c]; });
  Image<float> H(w, h);
  for (std::size_t i = 0; i < H.pixels().size(); ++i) {
    const double a = mu[0].data()[i], b = mu[1].data()[i], c = mu[2].data()[i];
    const double d = mu[3].data()[i], e = mu[4].data()[i], g = mu[5].data()[i];
    // mu = [[a d e] [d b g] [e g c]]
    const double det = a * (b * c - g * g) - d * (d * c - g * e) + e * (d * g - b * e);
    const double trace = a + b + c;
    H.data()[i] = float(det - p_.k * trace * trace * trace);
  }
  harris_.push_back(std::move(H));
  if (harris_.size() > 3) harris_.pop_front();
  if (harris_.size() < 3) return {};

  // Space-time maxima of H at frame n - latency: above the threshold and
  // above all 26 neighbours (a plateau holds none).
  const std::int64_t t = frame.index - latency_;
  const Image<float>& now = harris_[1];
  const float threshold = float(p_.threshold);
  std::vector<Feature> out;
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x) {
      const float v = now.at(x, y);
      if (!(v > threshold)) continue;
      bool peak = true;
      for (int k = 0; k < 3 && peak; ++k)
        for (int dy = -1; dy <= 1 && peak; ++dy)
          for (int dx = -1; dx <= 1 && peak; ++dx)
            if ((k != 1 || dx || dy) && !(v > harris_[std::size_t(k)].at(x + dx, y + dy)))
              peak = false;
      if (!peak) continue;
      Feature ft;
      ft.frame = t;
      ft.person = -1;
      ft.x = x, ft.y = y;
      ft.response = std::int64_t(std::llround(double(v) * 1e12));
      out.push_back(std::move(ft));
    }
  return out;
}

Harris3dFeatures::Harris3dFeatures(Parameters p)
    : parameters_(p), detector_(p.detection), history_(1) {
  if (!(p.sideSigmas > 0) || !(p.framesTaus > 0) || !std::isfinite(p.sideSigmas) ||
      !std::isfinite(p.framesTaus))
    throw InvalidArgument("harris3d features: the volume's size must be positive");
  side_ = int(std::lround(p.sideSigmas * std::sqrt(p.detection.sigmaSq)));
  frames_ = int(std::lround(p.framesTaus * std::sqrt(p.detection.tauSq)));
  if (side_ < ADHUC_HOG3D_CELLS_X || side_ > ADHUC_HOG3D_MAX_SIDE ||
      frames_ < ADHUC_HOG3D_CELLS_T || frames_ > 255)
    throw InvalidArgument("harris3d features: a volume of " + std::to_string(side_) +
                          " pixels by " + std::to_string(frames_) +
                          " frames is outside what HOG3D describes");
  latency_ = detector_.latencyFrames();
  const int half = frames_ / 2;
  // HOG3D reads frames t - half - 1 .. t + frames - half; the detector's
  // latency must already cover the later ones.
  if (frames_ - half > latency_)
    throw InvalidArgument("harris3d features: " + std::to_string(frames_) +
                          " frames reach past the detector's latency");
  history_ = saliency::FrameHistory(latency_ + half + 2);
}

std::vector<Feature> Harris3dFeatures::process(Backend& backend, const RgbdFrame& frame,
                                               std::span<const tracking::AffiliationRegion> regions,
                                               saliency::ChannelFrame channels) {
  saliency::checkChannelsOf(channels, frame);
  std::vector<Feature> found = detector_.process(channels);
  history_.push(std::move(channels));
  regions_.push(frame.index, regions, latency_);
  const std::int64_t t = featureFrame_ = frame.index - latency_;
  const int half = frames_ / 2;
  const auto* people = regions_.at(t);
  if (found.empty() || !people || !history_.holds(t - half - 1, frame.index)) return {};
  const saliency::ChannelFrame& at = history_.at(t);
  for (auto& f : found) f.zM = at.depthM.at(f.x, f.y);
  std::vector<Feature> features =
      affiliateFixedSupports(std::move(found), *people, t, side_, frames_, unaffiliated_);
  if (parameters_.describe) describeAll(backend, history_, features);
  return features;
}

}  // namespace adhuc::features
