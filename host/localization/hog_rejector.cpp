// The HOG + linear SVM rejector (METHOD.md sec. 2, rejector 4); decisions in
// docs/localization.md.
#include "adhuc/localization/hog_rejector.hpp"

#include <pcl/people/hog.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/objdetect.hpp>
#include <sstream>

#include "localization/candidate_geometry.hpp"
#include "localization/embedded_models.hpp"
#include "localization/fnv1a.hpp"
#include "sources/files.hpp"
#include "sources/json_fields.hpp"

namespace adhuc::localization {

namespace {

constexpr const char* kModelFormat = "adhuc-hog-rejector/1";

cv::HOGDescriptor dalalTriggs(int width, int height, bool gamma = false) {
  return cv::HOGDescriptor(cv::Size(width, height), cv::Size(16, 16), cv::Size(8, 8),
                           cv::Size(8, 8), 9, 1, -1, cv::HOGDescriptor::L2Hys, 0.2, gamma);
}

const char* descriptorName(HogDescriptor d) {
  return d == HogDescriptor::Pcl ? "pcl" : "dalal-triggs";
}

}  // namespace

PersonWindow depthWindow() {
  PersonWindow w;
  w.width = 64, w.height = 96, w.metresTall = 1.2f, w.maskBackground = true;
  w.anchor = WindowAnchor::Top, w.input = WindowInput::Depth;
  return w;
}

std::size_t HogModel::featureCount() const {
  if (descriptor == HogDescriptor::Pcl) return 3024;  // (16-2) x (8-2) blocks x 36
  return dalalTriggs(window.width, window.height).getDescriptorSize();
}

double HogModel::score(const std::vector<float>& features) const {
  double s = bias;
  for (std::size_t i = 0; i < features.size(); ++i) s += double(weights[i]) * features[i];
  return s;
}

std::string HogModel::fingerprint() const {
  // Every value the score depends on, each least significant byte first, so
  // the same model gives the same text on any machine and from any file.
  detail::Fnv1a f;
  auto feedFloat = [&f](float v) { f.u32(std::bit_cast<std::uint32_t>(v)); };
  f.u32(std::uint32_t(descriptor));
  f.u32(std::uint32_t(window.width));
  f.u32(std::uint32_t(window.height));
  feedFloat(window.metresTall);
  feedFloat(window.personFraction);
  f.u32(window.maskBackground ? 1u : 0u);
  // Fed only when not the default, so that the fingerprints of models from
  // before these fields existed (recorded by recognition models) stay.
  if (window.anchor != WindowAnchor::Ground) f.u32(0x100u + std::uint32_t(window.anchor));
  if (window.input != WindowInput::Color) f.u32(0x200u + std::uint32_t(window.input));
  f.u32(gammaCorrection ? 1u : 0u);
  feedFloat(bias);
  feedFloat(threshold);
  f.u32(std::uint32_t(weights.size()));
  for (float w : weights) feedFloat(w);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(f.h));
  return text;
}

std::string HogModel::toJson() const {
  nlohmann::json j;
  j["format"] = kModelFormat;
  j["name"] = name;
  j["descriptor"] = descriptorName(descriptor);
  j["window"] = {{"width", window.width},
                 {"height", window.height},
                 {"metres_tall", window.metresTall},
                 {"person_fraction", window.personFraction},
                 {"mask_background", window.maskBackground}};
  if (window.anchor == WindowAnchor::Top) j["window"]["anchor"] = "top";
  if (window.input == WindowInput::Depth) j["window"]["input"] = "depth";
  j["bias"] = bias;
  j["threshold"] = threshold;
  if (gammaCorrection) j["gamma_correction"] = true;
  j["weights"] = weights;
  return j.dump(1);
}

void HogModel::save(const std::filesystem::path& path) const {
  files::writeAtomically(path, toJson() + "\n");
}

namespace {

HogModel fromJson(const nlohmann::json& j, const std::string& file) {
  using namespace jsonf;
  const Where top{file, ""};
  const auto& format = require(j, "format", top);
  if (!format.is_string() || format.get<std::string>() != kModelFormat)
    top.field("format").fail(std::string("expected \"") + kModelFormat + "\", got " +
                             format.dump());
  HogModel m;
  if (const auto* n = optional(j, "name"); n && n->is_string()) m.name = n->get<std::string>();
  const auto& d = require(j, "descriptor", top);
  if (d == "dalal-triggs")
    m.descriptor = HogDescriptor::DalalTriggs;
  else if (d == "pcl")
    m.descriptor = HogDescriptor::Pcl;
  else
    top.field("descriptor").fail("expected \"dalal-triggs\" or \"pcl\", got " + d.dump());
  const Where w = top.field("window");
  const auto& win = require(j, "window", top);
  m.window.width = int(integer(require(win, "width", w), w.field("width"), 8, 1024));
  m.window.height = int(integer(require(win, "height", w), w.field("height"), 8, 1024));
  m.window.metresTall = float(number(require(win, "metres_tall", w), w.field("metres_tall")));
  m.window.personFraction =
      float(number(require(win, "person_fraction", w), w.field("person_fraction")));
  const auto& mask = require(win, "mask_background", w);
  if (!mask.is_boolean()) w.field("mask_background").fail("expected true or false");
  m.window.maskBackground = mask.get<bool>();
  if (const auto* a = optional(win, "anchor")) {
    if (*a == "top")
      m.window.anchor = WindowAnchor::Top;
    else if (*a != "ground")
      w.field("anchor").fail("expected \"ground\" or \"top\", got " + a->dump());
  }
  if (const auto* in = optional(win, "input")) {
    if (*in == "depth")
      m.window.input = WindowInput::Depth;
    else if (*in != "color")
      w.field("input").fail("expected \"color\" or \"depth\", got " + in->dump());
  }
  if (m.window.anchor == WindowAnchor::Top && !(m.window.metresTall > 0))
    w.field("anchor").fail("a top-anchored window needs metres_tall > 0");
  if (m.window.metresTall < 0 ||
      (m.window.metresTall == 0 && !(m.window.personFraction > 0 && m.window.personFraction <= 1)))
    w.fail("needs metres_tall > 0, or metres_tall 0 and person_fraction in (0, 1]");
  if (m.descriptor == HogDescriptor::DalalTriggs &&
      (m.window.width % 8 || m.window.height % 8 || m.window.width < 16 || m.window.height < 16))
    w.fail("a dalal-triggs window needs sides that are multiples of 8, at least 16");
  if (m.descriptor == HogDescriptor::Pcl && (m.window.width != 64 || m.window.height != 128))
    w.fail("the pcl descriptor needs a 64x128 window");
  m.bias = float(number(require(j, "bias", top), top.field("bias")));
  m.threshold = float(number(require(j, "threshold", top), top.field("threshold")));
  if (const auto* g = optional(j, "gamma_correction")) {
    if (!g->is_boolean()) top.field("gamma_correction").fail("expected true or false");
    if (g->get<bool>() && m.descriptor != HogDescriptor::DalalTriggs)
      top.field("gamma_correction").fail("only a dalal-triggs descriptor has it");
    m.gammaCorrection = g->get<bool>();
  }
  const auto& ws = require(j, "weights", top);
  if (!ws.is_array()) top.field("weights").fail("expected an array of numbers");
  if (ws.size() != m.featureCount())
    top.field("weights").fail("expected " + std::to_string(m.featureCount()) +
                              " numbers for this descriptor and window, got " +
                              std::to_string(ws.size()));
  m.weights.reserve(ws.size());
  for (std::size_t i = 0; i < ws.size(); ++i)
    m.weights.push_back(float(number(ws[i], top.field("weights").item(i))));
  return m;
}

}  // namespace

HogModel HogModel::load(const std::filesystem::path& path) {
  return fromJson(files::parseJson(path, 64u << 20), path.string());
}

std::shared_ptr<const HogModel> HogModel::simDefault() {
  static const std::shared_ptr<const HogModel> model = std::make_shared<const HogModel>(
      fromJsonText(embeddedSimRejectorModel(), "models/hog_rejector_sim.json"));
  return model;
}

std::shared_ptr<const HogModel> HogModel::simDepthDefault() {
  static const std::shared_ptr<const HogModel> model = std::make_shared<const HogModel>(
      fromJsonText(embeddedSimDepthRejectorModel(), "models/hog_rejector_depth_sim.json"));
  return model;
}

HogModel HogModel::fromJsonText(const std::string& text, const std::string& where) {
  return fromJson(files::parseJsonText(text, where), where);
}

HogModel HogModel::pcl(const std::filesystem::path& yaml) {
  // PCL's file: "window_height: 128", "window_width: 64", "b: 4.1", "weights: [...]".
  const std::string text = files::readText(yaml, 16u << 20);
  HogModel m;
  m.name = "pcl:" + yaml.string();
  m.descriptor = HogDescriptor::Pcl;
  m.window = {64, 128, 0.0f, 0.75f, true};
  auto fail = [&](const std::string& what) { throw DataError(yaml.string() + ": " + what); };
  auto valueOf = [&](const std::string& key) -> std::string {
    const std::size_t at = text.find(key + ":");
    if (at == std::string::npos) fail(key + ": missing");
    const std::size_t start = at + key.size() + 1;
    return text.substr(start, text.find('\n', start) - start);
  };
  auto parseFloat = [&](const std::string& s, const std::string& key) {
    try {
      std::size_t used = 0;
      const float v = std::stof(s, &used);
      if (!std::isfinite(v)) fail(key + ": not finite");
      return v;
    } catch (const std::logic_error&) {
      fail(key + ": expected a number, got '" + s + "'");
    }
    return 0.0f;  // not reached: fail() throws
  };
  if (std::lround(parseFloat(valueOf("window_height"), "window_height")) != 128 ||
      std::lround(parseFloat(valueOf("window_width"), "window_width")) != 64)
    fail("window_height/window_width: PCL's HOG needs a 64x128 window");
  // PCL: confidence = w . hog - b.
  m.bias = -parseFloat(valueOf("b"), "b");
  std::string list = valueOf("weights");
  const std::size_t open = list.find('['), close = list.find(']');
  if (open == std::string::npos || close == std::string::npos || close < open)
    fail("weights: expected [n, n, ...] on one line");
  std::stringstream ss(list.substr(open + 1, close - open - 1));
  std::string item;
  while (std::getline(ss, item, ','))
    m.weights.push_back(parseFloat(item, "weights[" + std::to_string(m.weights.size()) + "]"));
  if (m.weights.size() != m.featureCount())
    fail("weights: expected " + std::to_string(m.featureCount()) + " numbers, got " +
         std::to_string(m.weights.size()));
  // PCL's people detector keeps clusters above -1.5 (its tutorials' default).
  m.threshold = -1.5f;
  return m;
}

HogModel HogModel::openCvPedestrian() {
  HogModel m;
  m.name = "opencv";
  m.descriptor = HogDescriptor::DalalTriggs;
  m.window = {64, 128, 0.0f, 0.75f, true};
  const std::vector<float> d = cv::HOGDescriptor::getDefaultPeopleDetector();
  m.weights.assign(d.begin(), d.end() - 1);
  m.bias = d.back();
  m.threshold = 0.0f;  // cv::HOGDescriptor::detect's default hit threshold
  return m;
}

HogModel HogModel::fromSpec(const std::string& spec) {
  if (spec == "sim") return *simDefault();
  if (spec == "sim-depth") return *simDepthDefault();
  if (spec == "opencv") return openCvPedestrian();
  if (spec.starts_with("pcl:")) return pcl(spec.substr(4));
  if (spec.empty() || spec == "pcl")
    throw InvalidArgument(
        "HOG model: expected sim, sim-depth, opencv, pcl:YAML or a model file, got '" + spec + "'");
  return load(spec);
}

namespace {

// Where the window lies in the frame: its top and bottom rows, its left
// column, and frame pixels per window pixel.
struct WindowPlacement {
  double top = 0, bottom = 0, left = 0, scale = 0;
};

Vec3 along(const Vec3& p, const Vec3& n, float t) {
  return {p[0] + n[0] * t, p[1] + n[1] * t, p[2] + n[2] * t};
}

// The window's vertical span in pixels, from its two ends in 3D (on the
// line through the centroid along `up`); false if either is behind the camera.
bool spanBetween(const CameraIntrinsics& k, const Vec3& upper, const Vec3& lower,
                 WindowPlacement& out) {
  if (!(upper[2] > 0.1f && lower[2] > 0.1f)) return false;
  out.top = k.fy * upper[1] / upper[2] + k.cy;
  out.bottom = k.fy * lower[1] / lower[2] + k.cy;
  return true;
}

std::optional<WindowPlacement> placeWindow(const CameraIntrinsics& k, const OrganizedCloud& cloud,
                                           const Candidate& c, const std::optional<Plane>& ground,
                                           const PersonWindow& w) {
  WindowPlacement at;
  if (w.metresTall > 0 && w.anchor == WindowAnchor::Ground) {
    if (!ground) return std::nullopt;
    // The ground point below the centroid, and the point metresTall above it.
    const float h = ground->distance(c.centroid);
    const Vec3 foot = along(c.centroid, ground->normal, -h);
    if (!spanBetween(k, along(foot, ground->normal, w.metresTall), foot, at)) return std::nullopt;
  } else if (w.metresTall > 0) {
    // Top-anchored: a tenth of the span above the highest point along up.
    const Vec3 up = ground ? ground->normal : Vec3{0, -1, 0};
    float highest = -1e30f;
    for (int i : c.points) {
      const Vec3& q = cloud.points[std::size_t(i)];
      highest = std::max(highest, up[0] * q[0] + up[1] * q[1] + up[2] * q[2]);
    }
    const float above = highest -
                        (up[0] * c.centroid[0] + up[1] * c.centroid[1] + up[2] * c.centroid[2]) +
                        0.1f * w.metresTall;
    const Vec3 upper = along(c.centroid, up, above);
    if (!spanBetween(k, upper, along(upper, up, -w.metresTall), at)) return std::nullopt;
  } else {
    // Scaled to the candidate: its actual height (top point down to the
    // ground, or its own extent without a ground) is personFraction of it.
    const double personPx = c.topHeightM * k.fy / c.centroid[2];
    double headRow = 1e30;
    for (int i : c.points) headRow = std::min(headRow, double((i / cloud.width) * cloud.step));
    const double centre = headRow + personPx / 2;
    const double span = personPx / w.personFraction;
    at.top = centre - span / 2, at.bottom = centre + span / 2;
  }
  at.scale = (at.bottom - at.top) / w.height;
  if (!(at.scale > 1e-3) || !std::isfinite(at.scale)) return std::nullopt;
  const double col = k.fx * c.centroid[0] / c.centroid[2] + k.cx;
  at.left = col - at.scale * w.width / 2;
  return at;
}

// A depth reading as the depth window's grey (WindowInput::Depth).
unsigned depthGrey(float z, float centreM) {
  if (!(z > 0) || !std::isfinite(z)) return 0;
  return unsigned(std::clamp(std::lround(160.0f + (centreM - z) * 190.0f), 64l, 255l));
}

// What projectCandidate samples: the frame, the blob's mask on its grid
// box, and per sample column and row its frame coordinate and mask cell
// (-1 outside the frame or the box).
struct WindowSamples {
  const RgbdFrame& frame;
  bool depth;
  float centreM;
  bool maskBackground;
  const std::vector<std::uint8_t>& mask;
  int gw;
  const std::vector<int>&xs, &us, &ys, &vs;
};

// Each window pixel the mean of its N x N samples, those outside the frame
// or the blob black (integer sums: any order gives the same pixel).
template <int N>
void sampleWindow(const WindowSamples& s, Image<Rgb8>& out) {
  const std::uint8_t one = 1;
  constexpr unsigned d = unsigned(N * N);
  for (int i = 0; i < out.height(); ++i) {
    for (int j = 0; j < out.width(); ++j) {
      unsigned r = 0, g = 0, bl = 0;
      for (int b = 0; b < N; ++b) {
        const int y = s.ys[std::size_t(i * N + b)], v = s.vs[std::size_t(i * N + b)];
        if (y < 0 || v < 0) continue;
        const std::uint8_t* maskRow =
            s.maskBackground ? &s.mask[std::size_t(v) * std::size_t(s.gw)] : &one;
        for (int a = 0; a < N; ++a) {
          const int x = s.xs[std::size_t(j * N + a)], u = s.us[std::size_t(j * N + a)];
          if (x < 0 || u < 0 || !maskRow[u]) continue;
          if (s.depth) {
            const unsigned grey = depthGrey(s.frame.depthM.at(x, y), s.centreM);
            r += grey, g += grey, bl += grey;
            continue;
          }
          const Rgb8& p = s.frame.color.at(x, y);
          r += p.r, g += p.g, bl += p.b;
        }
      }
      out.at(j, i) = Rgb8{std::uint8_t((r + d / 2) / d), std::uint8_t((g + d / 2) / d),
                          std::uint8_t((bl + d / 2) / d)};
    }
  }
}

}  // namespace

Image<Rgb8> projectCandidate(const RgbdFrame& frame, const OrganizedCloud& cloud,
                             const Candidate& c, const std::optional<Plane>& ground,
                             const PersonWindow& w) {
  const bool depth = w.input == WindowInput::Depth;
  if ((!depth && !frame.hasColor()) || c.points.empty()) return {};
  const std::optional<WindowPlacement> at = placeWindow(frame.camera, cloud, c, ground, w);
  if (!at) return {};
  const double scale = at->scale;
  // The blob's mask on the grid around its box.
  std::vector<std::uint8_t> mask;
  const int gu0 = c.box.x / cloud.step, gv0 = c.box.y / cloud.step;
  const int gw = c.box.width / cloud.step + 1, gh = c.box.height / cloud.step + 1;
  if (w.maskBackground) {
    mask.assign(std::size_t(gw) * std::size_t(gh), 0);
    const detail::GridRow rowOf(cloud);
    for (int i : c.points) {
      const int row = rowOf(i);
      const int u = i - row * cloud.width - gu0, v = row - gv0;
      if (u >= 0 && v >= 0 && u < gw && v < gh)
        mask[std::size_t(v) * std::size_t(gw) + std::size_t(u)] = 1;
    }
  }
  // Each window pixel is the mean of an n x n grid of frame pixels over its
  // footprint (an area filter, sampled so that its cost does not grow with
  // nearness); samples outside the frame or the blob count as black.
  const int n = std::clamp(int(std::ceil(scale / 2)), 1, 4);
  const int fw = depth ? frame.depthM.width() : frame.color.width();
  const int fh = depth ? frame.depthM.height() : frame.color.height();
  // The sample positions, once per column and per row: frame coordinate and
  // mask cell, -1 where the sample is outside the frame (or the blob's box).
  std::vector<int> xs(std::size_t(w.width * n)), us(xs.size()), ys(std::size_t(w.height * n)),
      vs(ys.size());
  for (int j = 0; j < w.width * n; ++j) {
    const int x = int(std::floor(at->left + (j / n + (j % n + 0.5) / n) * scale));
    const int u = x / cloud.step - gu0;
    xs[std::size_t(j)] = x >= 0 && x < fw ? x : -1;
    us[std::size_t(j)] = !w.maskBackground ? 0 : x >= 0 && u >= 0 && u < gw ? u : -1;
  }
  for (int i = 0; i < w.height * n; ++i) {
    const int y = int(std::floor(at->top + (i / n + (i % n + 0.5) / n) * scale));
    const int v = y / cloud.step - gv0;
    ys[std::size_t(i)] = y >= 0 && y < fh ? y : -1;
    vs[std::size_t(i)] = !w.maskBackground ? 0 : y >= 0 && v >= 0 && v < gh ? v : -1;
  }
  Image<Rgb8> out(w.width, w.height);
  const WindowSamples samples{.frame = frame,
                              .depth = depth,
                              .centreM = c.centroid[2],
                              .maskBackground = w.maskBackground,
                              .mask = mask,
                              .gw = gw,
                              .xs = xs,
                              .us = us,
                              .ys = ys,
                              .vs = vs};
  switch (n) {  // the samples per side as a constant: the mean's division a multiply
    case 1:
      sampleWindow<1>(samples, out);
      break;
    case 2:
      sampleWindow<2>(samples, out);
      break;
    case 3:
      sampleWindow<3>(samples, out);
      break;
    default:
      sampleWindow<4>(samples, out);
      break;
  }
  return out;
}

std::vector<float> hogFeatures(const Image<Rgb8>& window, HogDescriptor descriptor, bool gamma) {
  const int W = window.width(), H = window.height();
  if (descriptor == HogDescriptor::Pcl) {
    if (W != 64 || H != 128) throw InvalidArgument("pcl HOG: the window must be 64x128");
    // PCL's layout: column-major planes r, g, b in [0, 1] (PersonClassifier::evaluate).
    std::vector<float> planar(std::size_t(W) * std::size_t(H) * 3);
    const std::size_t plane = std::size_t(W) * std::size_t(H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const Rgb8& p = window.at(x, y);
        const std::size_t i = std::size_t(y) + std::size_t(H) * std::size_t(x);
        planar[i] = p.r / 255.0f, planar[i + plane] = p.g / 255.0f,
        planar[i + 2 * plane] = p.b / 255.0f;
      }
    std::vector<float> out(3024, 0.0f);
    pcl::people::HOG().compute(planar.data(), out.data());
    return out;
  }
  cv::Mat m(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    auto* r = m.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const Rgb8& p = window.at(x, y);
      r[x] = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  std::vector<float> out;
  dalalTriggs(W, H, gamma).compute(m, out);
  return out;
}

float hogScore(const HogModel& model, const Image<Rgb8>& window) {
  const std::vector<float> f = hogFeatures(window, model.descriptor, model.gammaCorrection);
  if (f.size() != model.weights.size())
    throw InvalidArgument("HOG model " + model.name + ": " + std::to_string(model.weights.size()) +
                          " weights for " + std::to_string(f.size()) + " features");
  return float(model.score(f));
}

LinearSvm trainLinearSvm(const std::vector<std::vector<float>>& x, const std::vector<int>& y,
                         const LinearSvmTraining& o) {
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n)
    throw InvalidArgument("trainLinearSvm: no samples, or labels differ");
  const std::size_t d = x[0].size();
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (x[i].size() != d) throw InvalidArgument("trainLinearSvm: samples of different sizes");
    if (y[i] != 1 && y[i] != -1) throw InvalidArgument("trainLinearSvm: labels must be +1 or -1");
    pos += y[i] == 1;
  }
  if (pos == 0 || pos == n) throw InvalidArgument("trainLinearSvm: needs both classes");
  // Per-class C, so that each class weighs as much in total.
  const double cPos = o.c * double(n) / (2.0 * double(pos));
  const double cNeg = o.c * double(n) / (2.0 * double(n - pos));
  std::vector<double> w(d + 1, 0.0), alpha(n, 0.0), qii(n);
  for (std::size_t i = 0; i < n; ++i) {
    double s = 1.0;  // the bias feature
    for (float v : x[i]) s += double(v) * v;
    qii[i] = s;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::uint64_t state = o.seed * 0x9E3779B97F4A7C15ull + 1;
  auto rnd = [&]() {  // splitmix64: the same sweeps on every machine
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  LinearSvm out;
  for (int epoch = 0; epoch < o.maxEpochs; ++epoch) {
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rnd() % i]);
    double maxPg = -1e300, minPg = 1e300;
    for (std::size_t i : order) {
      const double yi = y[i], ci = y[i] == 1 ? cPos : cNeg;
      double wx = w[d];
      for (std::size_t k = 0; k < d; ++k) wx += w[k] * x[i][k];
      const double g = yi * wx - 1.0;
      double pg = g;
      if (alpha[i] == 0)
        pg = std::min(g, 0.0);
      else if (alpha[i] == ci)
        pg = std::max(g, 0.0);
      maxPg = std::max(maxPg, pg), minPg = std::min(minPg, pg);
      if (pg == 0) continue;
      const double old = alpha[i];
      alpha[i] = std::clamp(old - g / qii[i], 0.0, ci);
      const double step = (alpha[i] - old) * yi;
      for (std::size_t k = 0; k < d; ++k) w[k] += step * x[i][k];
      w[d] += step;
    }
    out.epochs = epoch + 1;
    if (maxPg - minPg < o.tolerance) break;
  }
  out.weights.assign(w.begin(), w.end() - 1);
  out.bias = float(w[d]);
  return out;
}

}  // namespace adhuc::localization
