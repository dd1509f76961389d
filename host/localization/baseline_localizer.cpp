// Dalal-Triggs sliding windows: include/adhuc/localization/baseline_localizer.hpp.
#include "adhuc/localization/baseline_localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "adhuc/error.hpp"
#include "localization/candidate_geometry.hpp"

namespace adhuc::localization {

std::string localizerKindName(LocalizerKind kind) {
  return kind == LocalizerKind::Baseline ? "baseline" : "adhuc";
}

LocalizerKind localizerKindNamed(const std::string& name) {
  if (name == "adhuc") return LocalizerKind::AdHuC;
  if (name == "baseline") return LocalizerKind::Baseline;
  throw InvalidArgument("unknown localizer '" + name + "' (known: adhuc, baseline)");
}

SelectedLocalizer::SelectedLocalizer(LocalizerKind kind, const Localizer::Parameters& engine,
                                     bool engineOnDepthOnly) {
  if (kind == LocalizerKind::Baseline) baseline_.emplace();
  if (kind == LocalizerKind::AdHuC || engineOnDepthOnly) engine_.emplace(engine);
}

LocalizationResult SelectedLocalizer::localize(const RgbdFrame& frame) {
  if (baseline_ && (frame.hasColor() || !engine_)) return baseline_->localize(frame);
  return engine_->localize(frame);
}

namespace {

std::vector<double> scalesFor(int w, int h, double first, double step) {
  std::vector<double> s;
  for (double k = first; w / k >= 64 && h / k >= 128; k *= step) s.push_back(k);
  return s;
}

std::int64_t windowsAt(int w, int h, const std::vector<double>& scales, int stride) {
  std::int64_t n = 0;
  for (double k : scales) {
    const int sw = int(std::lround(w / k)), sh = int(std::lround(h / k));
    n += std::int64_t((sw - 64) / stride + 1) * ((sh - 128) / stride + 1);
  }
  return n;
}

double iou(const cv::Rect& a, const cv::Rect& b) {
  const double i = (a & b).area();
  return i / (a.area() + b.area() - i);
}

}  // namespace

BaselineLocalizer::BaselineLocalizer() : BaselineLocalizer(Parameters{}) {}
BaselineLocalizer::BaselineLocalizer(Parameters p) : p_(p) {
  if (p.windows < 1 || !(p.scaleStep > 1) || !(p.firstScale > 0))
    throw InvalidArgument("BaselineLocalizer: needs windows >= 1, scaleStep > 1, firstScale > 0");
}

LocalizationResult BaselineLocalizer::localize(const RgbdFrame& frame) {
  LocalizationResult res;
  const auto t0 = std::chrono::steady_clock::now();
  res.cloud = OrganizedCloud::fromFrame(frame, p_.gridStep);
  res.hogSkipped = frame.hasColor() ? "" : "depth only";
  if (!frame.hasColor()) return res;
  const int W = frame.color.width(), H = frame.color.height();
  const auto scales = scalesFor(W, H, p_.firstScale, p_.scaleStep);
  if (W != width_ || H != height_) {
    width_ = W, height_ = H;
    stride_ = 8;
    while (windowsAt(W, H, scales, stride_) > p_.windows && stride_ < 4096) stride_ += 8;
    windowsPerFrame_ = windowsAt(W, H, scales, stride_);
  }
  cv::Mat img(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    auto* r = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const Rgb8& p = frame.color.at(x, y);
      r[x] = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  static const std::vector<float> detector = cv::HOGDescriptor::getDefaultPeopleDetector();
  cv::HOGDescriptor hog;  // 64x128, Dalal and Triggs' parameters
  hog.setSVMDetector(detector);
  std::vector<std::pair<double, cv::Rect>> hits;
  for (double k : scales) {
    cv::Mat small;
    cv::resize(img, small, cv::Size(int(std::lround(W / k)), int(std::lround(H / k))), 0, 0,
               cv::INTER_AREA);
    std::vector<cv::Point> found;
    std::vector<double> weights;
    hog.detect(small, found, weights, p_.hitThreshold, cv::Size(stride_, stride_));
    for (std::size_t i = 0; i < found.size(); ++i)
      hits.push_back({weights[i], cv::Rect(int(found[i].x * k), int(found[i].y * k), int(64 * k),
                                           int(128 * k))});
  }
  // Greedy non-maximum suppression, strongest first.
  std::sort(hits.begin(), hits.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::pair<double, cv::Rect>> kept;
  for (const auto& h : hits) {
    bool overlaps = false;
    for (const auto& k : kept) overlaps = overlaps || iou(h.second, k.second) > p_.groupOverlap;
    if (!overlaps) kept.push_back(h);
  }
  // Each detection's points: its depth pixels near the median depth in the
  // middle of the box (the person, not the background around them).
  const OrganizedCloud& cloud = res.cloud;
  const Vec3 lateral = detail::lateralAxis(std::nullopt);
  for (const auto& [score, r] : kept) {
    const cv::Rect box = r & cv::Rect(0, 0, W, H);
    std::vector<float> zs;
    const int u0 = box.x / cloud.step, u1 = (box.x + box.width - 1) / cloud.step;
    const int v0 = box.y / cloud.step, v1 = (box.y + box.height - 1) / cloud.step;
    for (int v = v0 + (v1 - v0) / 4; v <= v1 - (v1 - v0) / 4; ++v)
      for (int u = u0 + (u1 - u0) / 4; u <= u1 - (u1 - u0) / 4; ++u)
        if (cloud.at(u, v)[2] > 0) zs.push_back(cloud.at(u, v)[2]);
    if (zs.empty()) continue;
    std::nth_element(zs.begin(), zs.begin() + std::ptrdiff_t(zs.size() / 2), zs.end());
    const float zm = zs[zs.size() / 2];
    Candidate c;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const float z = cloud.at(u, v)[2];
        if (z > 0 && std::abs(z - zm) < p_.depthBandM) c.points.push_back(v * cloud.width + u);
      }
    if (c.points.empty()) continue;
    detail::measure(c, cloud, std::nullopt, lateral);
    c.hogScore = float(score);
    res.people.push_back(std::move(c));
  }
  std::sort(res.people.begin(), res.people.end(),
            [](const Candidate& a, const Candidate& b) { return a.box.x < b.box.x; });
  res.stageMs[4] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace adhuc::localization
