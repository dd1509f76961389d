// Dalal-Triggs sliding windows: include/adhuc/localization/baseline_localizer.hpp.
#include "adhuc/localization/baseline_localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "adhuc/error.hpp"
#include "adhuc/sources/frame_source.hpp"  // DataError
#include "localization/candidate_geometry.hpp"
#include "localization/embedded_models.hpp"

namespace adhuc::localization {

std::string localizerKindName(LocalizerKind kind) {
  return kind == LocalizerKind::Baseline ? "baseline" : "adhuc";
}

LocalizerKind localizerKindNamed(const std::string& name) {
  if (name == "adhuc") return LocalizerKind::AdHuC;
  if (name == "baseline") return LocalizerKind::Baseline;
  throw InvalidArgument("unknown localizer '" + name + "' (known: adhuc, baseline)");
}

std::shared_ptr<const HogModel> simWindowModel() {
  static const std::shared_ptr<const HogModel> model = std::make_shared<const HogModel>(
      HogModel::fromJsonText(embeddedSimWindowModel(), "models/baseline_windows_sim.json"));
  return model;
}

std::shared_ptr<const HogModel> windowModelFromSpec(const std::string& spec) {
  if (spec == "sim") return simWindowModel();
  if (spec == "opencv") {
    // The same weights as the rejector's "opencv", over whole windows, with
    // the gamma correction OpenCV trained and runs them with (the
    // rejector's "opencv" keeps it off, as its measured figures were).
    HogModel m = HogModel::openCvPedestrian();
    m.window.maskBackground = false;
    m.gammaCorrection = true;
    return std::make_shared<const HogModel>(std::move(m));
  }
  if (spec.empty() || spec == "pcl" || spec.starts_with("pcl:"))
    throw InvalidArgument(
        "baseline window model: expected sim, opencv or a file from "
        "train-baseline, got '" +
        spec + "'");
  HogModel m = HogModel::load(spec);
  if (m.descriptor != HogDescriptor::DalalTriggs || m.window.maskBackground ||
      m.window.metresTall != 0)
    throw DataError(spec +
                    ": window: not a sliding-window model (a masked, metric or PCL-descriptor "
                    "window is a HOG rejector; train one with train-baseline)");
  // Recognition models record who found their people by this name.
  if (m.name.empty()) m.name = spec;
  return std::make_shared<const HogModel>(std::move(m));
}

std::vector<double> searchScales(int w, int h, int ww, int wh, double first, double step) {
  std::vector<double> s;
  for (double k = first; w / k >= ww && h / k >= wh; k *= step) s.push_back(k);
  return s;
}

SelectedLocalizer::SelectedLocalizer(LocalizerKind kind, const Localizer::Parameters& engine,
                                     bool engineOnDepthOnly,
                                     const BaselineLocalizer::Parameters& baseline) {
  if (kind == LocalizerKind::Baseline) baseline_.emplace(baseline);
  if (kind == LocalizerKind::AdHuC || engineOnDepthOnly) engine_.emplace(engine);
}

LocalizationResult SelectedLocalizer::localize(const RgbdFrame& frame) {
  if (baseline_ && (frame.hasColor() || !engine_)) return baseline_->localize(frame);
  return engine_->localize(frame);
}

namespace {

std::int64_t windowsAt(int w, int h, int ww, int wh, const std::vector<double>& scales,
                       int stride) {
  std::int64_t n = 0;
  for (double k : scales) {
    const int sw = int(std::lround(w / k)), sh = int(std::lround(h / k));
    n += std::int64_t((sw - ww) / stride + 1) * ((sh - wh) / stride + 1);
  }
  return n;
}

// The share of the weaker detection `a` that lies inside the stronger `b`.
double overlapOfWeaker(const Rect& a, const Rect& b) {
  const int x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const int x1 = std::min(a.x + a.width, b.x + b.width),
            y1 = std::min(a.y + a.height, b.y + b.height);
  const double i = x1 > x0 && y1 > y0 ? double(x1 - x0) * double(y1 - y0) : 0.0;
  return i / double(a.area());
}

}  // namespace

BaselineLocalizer::BaselineLocalizer() : BaselineLocalizer(Parameters{}) {}
BaselineLocalizer::BaselineLocalizer(Parameters p) : p_(std::move(p)) {
  if (p_.windows < 1 || !(p_.scaleStep > 1) || !(p_.firstScale > 0))
    throw InvalidArgument("BaselineLocalizer: needs windows >= 1, scaleStep > 1, firstScale > 0");
  if (!p_.model) p_.model = simWindowModel();
  const HogModel& m = *p_.model;
  if (m.descriptor != HogDescriptor::DalalTriggs || m.window.maskBackground ||
      m.window.metresTall != 0 || m.weights.size() != m.featureCount())
    throw InvalidArgument("BaselineLocalizer: model " + m.name +
                          " is not an unmasked Dalal-Triggs window model");
  detector_ = m.weights;
  detector_.push_back(m.bias);  // cv::HOGDescriptor adds the last element to the sum
}

std::vector<ScoredWindow> BaselineLocalizer::scoredWindows(const Image<Rgb8>& color,
                                                           double threshold) {
  const int W = color.width(), H = color.height();
  const int ww = p_.model->window.width, wh = p_.model->window.height;
  const auto scales = searchScales(W, H, ww, wh, p_.firstScale, p_.scaleStep);
  if (W != width_ || H != height_) {
    width_ = W, height_ = H;
    stride_ = 8;
    while (windowsAt(W, H, ww, wh, scales, stride_) > p_.windows && stride_ < 4096) stride_ += 8;
    windowsPerFrame_ = windowsAt(W, H, ww, wh, scales, stride_);
  }
  cv::Mat img(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    auto* r = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const Rgb8& p = color.at(x, y);
      r[x] = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  // Dalal and Triggs' parameters: 8x8 cells, 16x16 blocks, stride 8, 9 bins.
  cv::HOGDescriptor hog(cv::Size(ww, wh), cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8), 9, 1,
                        -1, cv::HOGDescriptor::L2Hys, 0.2, p_.model->gammaCorrection);
  hog.setSVMDetector(detector_);
  std::vector<ScoredWindow> hits;
  for (double k : scales) {
    cv::Mat small;
    cv::resize(img, small, cv::Size(int(std::lround(W / k)), int(std::lround(H / k))), 0, 0,
               cv::INTER_AREA);
    std::vector<cv::Point> found;
    std::vector<double> weights;
    hog.detect(small, found, weights, threshold, cv::Size(stride_, stride_));
    for (std::size_t i = 0; i < found.size(); ++i)
      hits.push_back(
          {weights[i], Rect{int(found[i].x * k), int(found[i].y * k), int(ww * k), int(wh * k)}});
  }
  return hits;
}

LocalizationResult BaselineLocalizer::localize(const RgbdFrame& frame) {
  LocalizationResult res;
  const auto t0 = std::chrono::steady_clock::now();
  res.cloud = OrganizedCloud::fromFrame(frame, p_.gridStep);
  res.hogSkipped = frame.hasColor() ? "" : "depth only";
  if (!frame.hasColor()) return res;
  const int W = frame.color.width(), H = frame.color.height();
  std::vector<ScoredWindow> hits = scoredWindows(frame.color, p_.model->threshold);
  // Greedy non-maximum suppression, strongest first, by the share of the
  // weaker box inside a stronger one (Felzenszwalb et al.'s rule, PAMI 2010,
  // their released nms.m): intersection over union keeps a small window on
  // a person's chest beside the large one on the whole person, each a
  // report of its own (docs/localization.md).
  std::stable_sort(hits.begin(), hits.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<ScoredWindow> kept;
  for (const auto& h : hits) {
    bool overlaps = false;
    for (const auto& k : kept)
      overlaps = overlaps || overlapOfWeaker(h.box, k.box) > p_.groupOverlap;
    if (!overlaps) kept.push_back(h);
  }
  // Each detection's points: its depth pixels near the median depth in the
  // middle of the box (the person, not the background around them). The
  // box is the window's middle, personFraction of it each way: the share a
  // person fills in the model's training windows (the rest is the context
  // Dalal and Triggs keep around a person, floor and wall).
  const OrganizedCloud& cloud = res.cloud;
  const Vec3 lateral = detail::lateralAxis(std::nullopt);
  const double keep = std::clamp(double(p_.model->window.personFraction), 0.1, 1.0);
  for (const auto& [score, window] : kept) {
    const int pw = int(std::lround(window.width * keep)),
              ph = int(std::lround(window.height * keep));
    const cv::Rect r(window.x + (window.width - pw) / 2, window.y + (window.height - ph) / 2, pw,
                     ph);
    const cv::Rect box = r & cv::Rect(0, 0, W, H);
    if (box.empty()) continue;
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
