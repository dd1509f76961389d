// Training the HOG rejector: include/adhuc/localization/rejector_training.hpp.
#include "adhuc/localization/rejector_training.hpp"

#include <algorithm>
#include <cmath>

namespace adhuc::localization {

namespace {

float distance(const Vec3& a, const std::array<double, 3>& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return float(std::sqrt(dx * dx + dy * dy + dz * dz));
}

// The share of a candidate's grid points whose pixels show a person.
double personShare(const Image<std::int8_t>& labels, const OrganizedCloud& cloud,
                   const Candidate& c) {
  if (c.points.empty()) return 0;
  std::size_t person = 0;
  for (int i : c.points) {
    const int x = (i % cloud.width) * cloud.step, y = (i / cloud.width) * cloud.step;
    person += x < labels.width() && y < labels.height() && labels.at(x, y) >= 0;
  }
  return double(person) / double(c.points.size());
}

// The window with every row from `row` down black (cut off there).
Image<Rgb8> cutBelow(Image<Rgb8> w, int row) {
  for (int y = std::max(0, row); y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x) w.at(x, y) = Rgb8{0, 0, 0};
  return w;
}

// The silhouette's bounding rectangle filled with its mean grey: a thing of
// the person's size and depth with none of a person's outline.
Image<Rgb8> filledBox(const Image<Rgb8>& w) {
  int x0 = w.width(), x1 = -1, y0 = w.height(), y1 = -1;
  std::uint64_t sum = 0, n = 0;
  for (int y = 0; y < w.height(); ++y)
    for (int x = 0; x < w.width(); ++x)
      if (const unsigned g = w.at(x, y).r; g > 0)
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y),
        sum += g, ++n;
  Image<Rgb8> out(w.width(), w.height(), Rgb8{0, 0, 0});
  if (n == 0) return out;
  const auto g = std::uint8_t((sum + n / 2) / n);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) out.at(x, y) = Rgb8{g, g, g};
  return out;
}

}  // namespace

void collectRejectorSamples(FrameSource& source, const RejectorTraining& o,
                            RejectorSamples& samples, const PixelLabels& pixelLabels) {
  Localizer::Parameters lp;
  lp.useHog = false;  // every candidate the geometric stages keep, and their rejects
  lp.useDepthHog = false;
  Localizer localizer(lp);
  for (std::int64_t n = 0; o.maxFrames < 0 || n < o.maxFrames; ++n) {
    std::optional<RgbdFrame> f = source.next();
    if (!f) break;
    // The planes are followed from frame to frame even where no sample is taken.
    const bool use = n % std::max(1, o.every) == 0;
    if (!use) {
      localizer.localize(*f);
      continue;
    }
    if (!f->truth && !o.nobodyInView)
      throw DataError(source.name() + ": frame " + std::to_string(f->index) +
                      ": truth: no ground truth persons (needed for training)");
    if (o.window.input == WindowInput::Color && !f->hasColor())
      throw DataError(source.name() + ": frame " + std::to_string(f->index) +
                      ": color: the HOG rejector trains on color frames");
    const LocalizationResult r = localizer.localize(*f);
    static const std::vector<PersonTruth> nobody;
    const Image<std::int8_t>* labels = pixelLabels ? pixelLabels() : nullptr;
    ++samples.frames;
    auto add = [&](const Candidate& c) {
      float nearest = 1e9f;
      bool positive = false;
      for (const auto& t : o.nobodyInView ? nobody : *f->truth) {
        const float d = distance(c.centroid, t.center);
        nearest = std::min(nearest, d);
        positive =
            positive || (d <= o.positiveDistanceM && t.visible.value_or(1.0) >= o.minVisible);
      }
      // Beside a person: a negative only where the pixels say it shows
      // nobody; body parts and people mostly hidden stay left out.
      const bool beside = !positive && nearest <= o.negativeDistanceM;
      if (beside && !(labels && personShare(*labels, r.cloud, c) <= o.maxPersonShareOfNegative)) {
        ++samples.ignored;
        return;
      }
      const Image<Rgb8> w = projectCandidate(*f, r.cloud, c, r.ground, o.window);
      if (w.empty()) return;
      auto push = [&](const Image<Rgb8>& image, bool person) {
        samples.x.push_back(hogFeatures(image, HogDescriptor::DalalTriggs));
        samples.y.push_back(person ? 1 : -1);
        ++(person ? samples.positives : samples.negatives);
      };
      push(w, positive);
      samples.negativesBesidePeople += beside;
      if (!(positive && o.augmentDepth && o.window.input == WindowInput::Depth)) return;
      const int row = w.height() * 3 / 8 + int(samples.augmented / 3 % (w.height() * 3 / 8));
      const Image<Rgb8> box = filledBox(w);
      push(cutBelow(w, row), true);
      push(box, false);
      push(cutBelow(box, row), false);
      samples.augmented += 3;
    };
    for (const auto& c : r.people) add(c);
    // Rejects of the surface-normal and size stages are the clutter the
    // HOG stage must also refuse if the geometry is borderline.
    for (std::size_t i = 0; i < r.rejected.size(); ++i)
      if (r.rejectedBy[i] == Rejector::SurfaceNormal || r.rejectedBy[i] == Rejector::Size)
        add(r.rejected[i]);
  }
}

TrainedRejector trainRejector(const RejectorSamples& s, const RejectorTraining& o,
                              const std::string& name) {
  if (s.positives == 0 || s.negatives == 0)
    throw InvalidArgument("train-rejector: needs positive and negative samples (got " +
                          std::to_string(s.positives) + " and " + std::to_string(s.negatives) +
                          ")");
  const LinearSvm svm = trainLinearSvm(s.x, s.y, o.svm);
  TrainedRejector out;
  out.model.name = name;
  out.model.descriptor = HogDescriptor::DalalTriggs;
  out.model.window = o.window;
  out.model.weights = svm.weights;
  out.model.bias = svm.bias;
  std::vector<float> pos, neg;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    (s.y[i] == 1 ? pos : neg).push_back(float(out.model.score(s.x[i])));
  // The threshold keeps targetRecall of the training positives: a person
  // lost here is lost to every later stage, while a false candidate still
  // has to survive the tracker's confirmation.
  std::sort(pos.begin(), pos.end());
  const std::size_t k = std::min(
      pos.size() - 1, std::size_t(std::floor((1.0 - o.targetRecall) * double(pos.size()))));
  out.model.threshold = std::min(0.0f, pos[k]);
  const auto tp =
      std::count_if(pos.begin(), pos.end(), [&](float v) { return v >= out.model.threshold; });
  const auto fp =
      std::count_if(neg.begin(), neg.end(), [&](float v) { return v >= out.model.threshold; });
  out.trainRecall = double(tp) / double(pos.size());
  out.trainPrecision = tp + fp ? double(tp) / double(tp + fp) : 1.0;
  return out;
}

}  // namespace adhuc::localization
