// Training the baseline's sliding-window model: include/adhuc/localization/window_training.hpp.
#include "adhuc/localization/window_training.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "adhuc/error.hpp"
#include "localization/fnv1a.hpp"

namespace adhuc::localization {

namespace {

constexpr int kWindowWidth = 64, kWindowHeight = 128;  // Dalal and Triggs' window

// The frame's pixels (R, G, B order kept: HOG takes the strongest gradient
// of the three channels, whatever their order) without a copy.
cv::Mat view(const Image<Rgb8>& color) {
  return cv::Mat(color.height(), color.width(), CV_8UC3, const_cast<Rgb8*>(color.data()));
}

Image<Rgb8> toImage(const cv::Mat& m) {
  Image<Rgb8> out(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) {
    const auto* r = m.ptr<cv::Vec3b>(y);
    for (int x = 0; x < m.cols; ++x) out.at(x, y) = Rgb8{r[x][0], r[x][1], r[x][2]};
  }
  return out;
}

// The frame region r (which may reach beyond the frame: its edge pixels are
// repeated there) resized to the model window with area filtering.
Image<Rgb8> windowAt(const Image<Rgb8>& color, cv::Rect r) {
  const cv::Mat frame = view(color);
  const cv::Rect inside = r & cv::Rect(0, 0, frame.cols, frame.rows);
  if (inside.empty()) return {};
  cv::Mat crop = frame(inside);
  if (inside != r) {
    cv::Mat padded;
    cv::copyMakeBorder(crop, padded, inside.y - r.y, r.y + r.height - inside.y - inside.height,
                       inside.x - r.x, r.x + r.width - inside.x - inside.width,
                       cv::BORDER_REPLICATE);
    crop = padded;
  }
  cv::Mat out;
  cv::resize(crop, out, cv::Size(kWindowWidth, kWindowHeight), 0, 0, cv::INTER_AREA);
  return toImage(out);
}

// The largest share of any person's box that the window holds.
double personShare(const Rect& w, const std::vector<PersonTruth>& truth) {
  double most = 0;
  for (const auto& t : truth) {
    const int x0 = std::max(w.x, t.box.x), y0 = std::max(w.y, t.box.y);
    const int x1 = std::min(w.x + w.width, t.box.x + t.box.width);
    const int y1 = std::min(w.y + w.height, t.box.y + t.box.height);
    if (x1 <= x0 || y1 <= y0 || t.box.area() == 0) continue;
    most = std::max(most, double(x1 - x0) * double(y1 - y0) / double(t.box.area()));
  }
  return most;
}

// SplitMix64: the random negatives' positions, the same on every platform.
std::uint64_t mix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::uint64_t hashName(const std::string& s) {
  detail::Fnv1a f;
  f.bytes(s);
  return f.h;
}

void add(WindowSamples& s, const Image<Rgb8>& window, int label) {
  if (window.empty()) return;
  s.x.push_back(hogFeatures(window, HogDescriptor::DalalTriggs));
  s.y.push_back(label);
}

}  // namespace

Image<Rgb8> personWindow(const Image<Rgb8>& color, const Rect& box, float personFraction) {
  if (box.empty() || !(personFraction > 0 && personFraction <= 1)) return {};
  // The body's extent fills personFraction of the window's height, or of
  // its width for a pose wider than half its height (arms out, bending).
  const double span =
      std::max(double(box.height), 2.0 * double(box.width)) / double(personFraction);
  const double cx = box.x + box.width / 2.0, cy = box.y + box.height / 2.0;
  const int h = std::max(2, int(std::lround(span))), w = std::max(1, h / 2);
  return windowAt(color,
                  cv::Rect(int(std::lround(cx - w / 2.0)), int(std::lround(cy - h / 2.0)), w, h));
}

void collectWindowSamples(FrameSource& source, const WindowTraining& o, WindowSamples& samples,
                          const HogModel* mining) {
  std::optional<BaselineLocalizer> search;
  if (mining) {
    BaselineLocalizer::Parameters p = o.search;
    p.model = std::make_shared<const HogModel>(*mining);
    search.emplace(p);
  }
  for (std::int64_t n = 0; o.maxFrames < 0 || n < o.maxFrames; ++n) {
    std::optional<RgbdFrame> f = source.next();
    if (!f) break;
    if (n % std::max(1, o.every) != 0) continue;
    if (!f->truth)
      throw DataError(source.name() + ": frame " + std::to_string(f->index) +
                      ": truth: no ground truth persons (needed for training)");
    if (!f->hasColor())
      throw DataError(source.name() + ": frame " + std::to_string(f->index) +
                      ": color: the baseline's sliding windows train on color frames");
    ++samples.frames;
    const std::vector<PersonTruth>& truth = *f->truth;
    const int W = f->color.width(), H = f->color.height();
    if (search) {
      // Hard negatives: the first model's strongest windows on no person.
      std::vector<ScoredWindow> hits = search->scoredWindows(f->color, o.hardNegativeScore);
      std::stable_sort(hits.begin(), hits.end(),
                       [](const auto& a, const auto& b) { return a.score > b.score; });
      int taken = 0;
      for (const auto& h : hits) {
        if (taken >= o.hardNegativesPerFrame) break;
        if (personShare(h.box, truth) >= o.maxPersonShare) continue;
        const std::size_t before = samples.x.size();
        add(samples, windowAt(f->color, cv::Rect(h.box.x, h.box.y, h.box.width, h.box.height)), -1);
        if (samples.x.size() > before) ++taken, ++samples.negatives, ++samples.hardNegatives;
      }
      continue;
    }
    for (const auto& t : truth) {
      const bool whole =
          t.box.x > 0 && t.box.y > 0 && t.box.x + t.box.width < W && t.box.y + t.box.height < H;
      if (!whole || t.visible.value_or(1.0) < o.minVisible || t.box.height < o.minPersonPx)
        continue;
      const Image<Rgb8> win = personWindow(f->color, t.box, o.personFraction);
      if (win.empty()) continue;
      cv::Mat mirrored;
      cv::flip(view(win), mirrored, 1);  // Dalal and Triggs' left-right reflections
      add(samples, win, 1);
      add(samples, toImage(mirrored), 1);
      samples.positives += 2;
    }
    // Random negatives at the search's scales, on no person.
    const std::vector<double> scales =
        searchScales(W, H, kWindowWidth, kWindowHeight, o.search.firstScale, o.search.scaleStep);
    if (scales.empty()) continue;
    std::uint64_t state = o.seed ^ hashName(source.name()) ^ (std::uint64_t(f->index) << 20);
    int drawn = 0;
    for (int attempt = 0;
         attempt < 50 * o.randomNegativesPerFrame && drawn < o.randomNegativesPerFrame; ++attempt) {
      const double k = scales[mix(state) % scales.size()];
      const int w = int(std::lround(kWindowWidth * k)), h = int(std::lround(kWindowHeight * k));
      if (w > W || h > H) continue;
      const Rect r{int(mix(state) % std::uint64_t(W - w + 1)),
                   int(mix(state) % std::uint64_t(H - h + 1)), w, h};
      if (personShare(r, truth) >= o.maxPersonShare) continue;
      add(samples, windowAt(f->color, cv::Rect(r.x, r.y, r.width, r.height)), -1);
      ++drawn, ++samples.negatives;
    }
  }
}

HogModel trainWindowModel(const WindowSamples& s, const WindowTraining& o,
                          const std::string& name) {
  if (s.positives == 0 || s.negatives == 0)
    throw InvalidArgument("train-baseline: needs positive and negative windows (got " +
                          std::to_string(s.positives) + " and " + std::to_string(s.negatives) +
                          ")");
  const LinearSvm svm = trainLinearSvm(s.x, s.y, o.svm);
  HogModel m;
  m.name = name;
  m.descriptor = HogDescriptor::DalalTriggs;
  m.window = {kWindowWidth, kWindowHeight, 0.0f, o.personFraction, false};
  m.weights = svm.weights;
  m.bias = svm.bias;
  m.threshold = 0.0f;
  return m;
}

}  // namespace adhuc::localization
