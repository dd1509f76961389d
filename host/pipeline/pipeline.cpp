// The frame flow (include/adhuc/pipeline.hpp): a front half (localization
// and tracking, host code with state of its own, and the frame's channel
// samples for the features stage) and a back half (features, words, windows
// and decisions, on the backend). With threads = 2 the front
// half of frame t+1 runs on a worker while the back half of frame t runs on
// the caller's thread; the halves share no state, so the results are those
// of one thread.
#include "adhuc/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <future>
#include <map>
#include <sstream>

#include "adhuc/backend.hpp"
#include "adhuc/error.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/sources/simulator.hpp"

namespace adhuc {

const char* trackStateName(TrackState s) {
  switch (s) {
    case TrackState::Tentative: return "tentative";
    case TrackState::Confirmed: return "confirmed";
    case TrackState::Lost: return "lost";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Whether the engine's localizer runs the shipped HOG rejector, the one
// Tracker::Parameters::birthHogMargin's default was measured with.
bool usesShippedRejector(const localization::Localizer::Parameters& p) {
  if (!p.useHog) return false;
  return !p.hog || p.hog->fingerprint() == localization::HogModel::simDefault()->fingerprint();
}

tracking::Tracker::Parameters trackerParameters(const PipelineParameters& p) {
  tracking::Tracker::Parameters t = p.tracker;
  if (p.birthHogMargin)
    t.birthHogMargin = *p.birthHogMargin;
  else if (!usesShippedRejector(p.engine))
    t.birthHogMargin = 0;
  if (p.sourceFrames && *p.sourceFrames < t.confirmFrames)
    t.confirmFrames = int(std::max<std::int64_t>(1, *p.sourceFrames));
  return t;
}

std::string named(const std::string& name, const std::string& fingerprint) {
  return "'" + name + "'" + (fingerprint.empty() ? "" : " (fingerprint " + fingerprint + ")");
}

}  // namespace

std::optional<std::string> windowModelMismatch(const recognition::ActivityModel& m,
                                               const localization::BaselineLocalizer& used) {
  if (m.localizer != localization::LocalizerKind::Baseline) return std::nullopt;
  // By what the windows compute where the model recorded it; older files
  // recorded only the name.
  const auto& given = used.model();
  const bool same = m.baselineModelFingerprint.empty()
                        ? given.name == m.baselineModel
                        : given.fingerprint() == m.baselineModelFingerprint;
  if (same) return std::nullopt;
  return "the model was trained on people the baseline found with window model " +
         named(m.baselineModel, m.baselineModelFingerprint) + ", and the baseline's window model " +
         "is " + named(given.name, given.fingerprint()) + "; run it with the model it was trained " +
         "with (opencv, sim or its file)";
}

namespace {

struct PersonWindow {
  struct Word {
    std::int64_t frame;
    int word, channel;  // channel: features::Feature::channel
  };
  std::deque<Word> words;  // in the window
  std::string activity;
  std::vector<double> scores;
  std::int64_t lastSeen = 0;
};

}  // namespace

struct Pipeline::Impl {
  Impl(Backend& b, PipelineParameters p, const recognition::ActivityModel* m);

  void check(const RgbdFrame& f);
  // The front half's result, with the frame's channels for the features
  // stage (made here: host work that needs nothing from earlier frames,
  // taken off the back half, which sets the rate with threads = 2).
  struct Front {
    FrameResult result;
    std::optional<saliency::ChannelFrame> channels;
  };
  Front front(const RgbdFrame& f);
  void back(const RgbdFrame& f, Front& r);
  void recognize(const RgbdFrame& f, FrameResult& r);

  Backend& backend;
  PipelineParameters p;
  std::optional<recognition::ActivityModel> model;
  localization::SelectedLocalizer localizer;
  tracking::Tracker tracker;
  std::optional<features::PersonFeatures> extractor;
  std::map<int, PersonWindow> people;
  std::optional<std::string> mismatch;
  std::optional<std::pair<int, int>> size;  // the first frame's
  std::optional<std::int64_t> lastIndex;    // the last frame's RgbdFrame::index
  // threads = 2: the frame whose front half is running or done, waiting
  // for its back half.
  struct InFlight {
    std::shared_ptr<RgbdFrame> frame;  // where the worker reads it: never moved meanwhile
    std::future<Front> front;
  };
  std::optional<InFlight> inFlight;
  bool broken = false;
};

namespace {

localization::LocalizerKind kindOf(const PipelineParameters& p,
                                   const recognition::ActivityModel* m) {
  if (p.localizer) return *p.localizer;
  return m ? m->localizer : localization::LocalizerKind::AdHuC;
}

features::Representation representationOf(const PipelineParameters& p,
                                          const recognition::ActivityModel* m) {
  if (m && p.representation && *p.representation != m->representation)
    throw InvalidArgument("pipeline: the model is of representation " +
                          features::representationName(m->representation) +
                          ", the parameters name " +
                          features::representationName(*p.representation));
  if (m) return m->representation;
  return p.representation.value_or(features::Representation::AdHuC);
}

}  // namespace

Pipeline::Impl::Impl(Backend& b, PipelineParameters params, const recognition::ActivityModel* m)
    : backend(b),
      p(std::move(params)),
      model(m ? std::optional(*m) : std::nullopt),
      localizer(kindOf(p, m), p.engine, p.engineOnDepthOnly, p.baseline),
      tracker(trackerParameters(p)) {
  if (p.threads < 1 || p.threads > 2)
    throw InvalidArgument("pipeline: threads must be 1 or 2, got " + std::to_string(p.threads));
  if (p.windowFrames < 1)
    throw InvalidArgument("pipeline: windowFrames must be at least 1, got " +
                          std::to_string(p.windowFrames));
  const auto representation = representationOf(p, m);
  p.representation = representation;
  if (model)
    extractor.emplace(representation, model->features);
  else if (p.extractFeatures)
    extractor.emplace(representation, p.features);
  if (model && localizer.baseline()) mismatch = windowModelMismatch(*model, *localizer.baseline());
}

void Pipeline::Impl::check(const RgbdFrame& f) {
  if (broken)
    throw InvalidArgument("pipeline: an earlier frame failed; reset() before frame " +
                          std::to_string(f.index));
  if (f.depthM.empty())
    throw InvalidArgument("pipeline: frame " + std::to_string(f.index) +
                          " has no depth (the engine needs depth; color is optional)");
  if (f.hasColor() && (f.color.width() != f.depthM.width() || f.color.height() != f.depthM.height()))
    throw InvalidArgument("pipeline: frame " + std::to_string(f.index) + ": color is " +
                          std::to_string(f.color.width()) + "x" + std::to_string(f.color.height()) +
                          ", depth " + std::to_string(f.depthM.width()) + "x" +
                          std::to_string(f.depthM.height()));
  if (lastIndex && f.index <= *lastIndex)
    throw InvalidArgument("pipeline: frame " + std::to_string(f.index) + " after frame " +
                          std::to_string(*lastIndex) + ": frames must come in order");
  const std::pair<int, int> wh{f.depthM.width(), f.depthM.height()};
  if (!size) size = wh;
  if (*size != wh)
    throw InvalidArgument("pipeline: frame " + std::to_string(f.index) + " is " +
                          std::to_string(wh.first) + "x" + std::to_string(wh.second) +
                          ", the stream's first frame " + std::to_string(size->first) + "x" +
                          std::to_string(size->second) + " (one Pipeline per stream; reset() " +
                          "for a new one)");
  lastIndex = f.index;
  if (mismatch && f.hasColor() && localizer.baseline())
    throw InvalidArgument("frame " + std::to_string(f.index) +
                          " has color, where the baseline runs: " + *mismatch);
}

// Localization and tracking: the tracks' states are read here, before the
// next frame's front half moves them on.
Pipeline::Impl::Front Pipeline::Impl::front(const RgbdFrame& f) {
  Front out;
  FrameResult& r = out.result;
  r.frame = f.index;
  r.timestampS = f.timestampS;
  const auto t0 = Clock::now();
  r.localization = localizer.localize(f);
  const auto t1 = Clock::now();
  r.regions = tracker.update(f, r.localization);
  r.ms.localizeMs = msBetween(t0, t1);
  r.ms.trackMs = msBetween(t1, Clock::now());
  for (std::size_t k = 0; k < r.regions.size(); ++k)
    r.people.push_back({r.regions[k].id, TrackState::Confirmed, r.regions[k].centroid, int(k), {}});
  for (const auto& t : tracker.tracks()) {
    const bool inView = std::any_of(r.regions.begin(), r.regions.end(),
                                    [&](const auto& reg) { return reg.id == t.id; });
    if (!inView)
      r.people.push_back(
          {t.id, t.confirmed ? TrackState::Lost : TrackState::Tentative, t.position, -1, {}});
  }
  if (extractor) {  // its time counts as the features stage's (FrameResult::ms)
    const auto t2 = Clock::now();
    out.channels = saliency::makeChannelFrame(f);
    r.ms.featuresMs = msBetween(t2, Clock::now());
  }
  return out;
}

void Pipeline::Impl::back(const RgbdFrame& f, Front& done) {
  if (!extractor) return;
  FrameResult& r = done.result;
  const auto t0 = Clock::now();
  r.features = extractor->process(backend, f, r.regions, std::move(*done.channels));
  const auto t1 = Clock::now();
  r.ms.featuresMs += msBetween(t0, t1);
  if (!model) return;
  recognize(f, r);
  r.ms.recognizeMs = msBetween(t1, Clock::now());
}

// Each feature's word into its person's window; a decision for everyone in
// view from the words of their last windowFrames frames (METHOD.md sec. 5).
void Pipeline::Impl::recognize(const RgbdFrame& f, FrameResult& r) {
  recognition::DescriptorMatrix d(description::kDescriptorLength);
  for (const auto& ft : r.features) d.add(ft.descriptor);
  const auto words = recognition::assignWords(backend, d, model->codebook);
  for (std::size_t i = 0; i < r.features.size(); ++i)
    people[r.features[i].person].words.push_back(
        {r.features[i].frame, words[i], r.features[i].channel});
  std::vector<std::vector<float>> histograms;
  std::vector<int> ids;
  for (const auto& reg : r.regions) {
    auto& w = people[reg.id];
    w.lastSeen = f.index;
    while (!w.words.empty() && w.words.front().frame <= f.index - p.windowFrames)
      w.words.pop_front();
    if (w.words.empty()) continue;
    std::vector<int> ws, cs;
    std::vector<std::int64_t> fs;
    for (const auto& x : w.words) {
      ws.push_back(x.word);
      cs.push_back(x.channel);
      fs.push_back(x.frame);
    }
    histograms.push_back(model->histogram(ws, cs, fs));
    ids.push_back(reg.id);
  }
  if (p.forgetUnseen)
    for (auto it = people.begin(); it != people.end();)
      it = it->second.lastSeen < f.index - p.windowFrames - extractor->latencyFrames()
               ? people.erase(it)
               : std::next(it);
  if (!histograms.empty()) {
    const auto dec =
        model->decisions(backend, recognition::histogramRows(histograms, model->histogramBins()));
    for (std::size_t k = 0; k < ids.size(); ++k) {
      auto& w = people[ids[k]];
      w.scores.assign(std::size_t(dec.width()), 0.0);
      int best = 0;
      for (int a = 0; a < dec.width(); ++a) {
        w.scores[std::size_t(a)] = dec.at(a, int(k));
        if (dec.at(a, int(k)) > dec.at(best, int(k))) best = a;
      }
      w.activity = model->activities[std::size_t(best)];
    }
  }
  for (auto& person : r.people) {
    if (person.region < 0) continue;
    const auto& w = people[person.id];
    PersonActivity a{w.activity, w.scores, int(w.words.size()), 0.0};
    if (!w.words.empty())
      a.windowFill = std::min(1.0, double(f.index - w.words.front().frame + 1) / p.windowFrames);
    person.activity = std::move(a);
  }
}

Pipeline::Pipeline(Backend& backend, PipelineParameters parameters)
    : impl_(std::make_unique<Impl>(backend, std::move(parameters), nullptr)) {}

Pipeline::Pipeline(const recognition::ActivityModel& model, Backend& backend,
                   PipelineParameters parameters)
    : impl_(std::make_unique<Impl>(backend, std::move(parameters), &model)) {}

Pipeline::~Pipeline() {
  // A front half still running uses the localizer and the tracker.
  if (impl_ && impl_->inFlight && impl_->inFlight->front.valid()) impl_->inFlight->front.wait();
}

FrameResult Pipeline::process(const RgbdFrame& frame) {
  if (impl_->inFlight)
    throw InvalidArgument("pipeline: process() with a frame in flight; flush() first");
  impl_->check(frame);
  try {
    Impl::Front r = impl_->front(frame);
    impl_->back(frame, r);
    return std::move(r.result);
  } catch (...) {
    impl_->broken = true;
    throw;
  }
}

std::optional<FrameResult> Pipeline::push(RgbdFrame frame) {
  Impl& m = *impl_;
  if (m.p.threads == 1) {
    FrameResult r = process(frame);
    r.input = std::move(frame);
    return r;
  }
  m.check(frame);
  // The front half of this frame starts at once; the back half of the one
  // before runs here meanwhile.
  std::optional<Impl::InFlight> previous = std::move(m.inFlight);
  m.inFlight.reset();
  Impl::InFlight next{std::make_shared<RgbdFrame>(std::move(frame)), {}};
  try {
    Impl::Front done;
    if (previous) done = previous->front.get();  // front(t), finished or nearly
    next.front = std::async(std::launch::async,
                            [&m, input = next.frame] { return m.front(*input); });
    std::optional<FrameResult> out;
    if (previous) {
      m.back(*previous->frame, done);
      done.result.input = std::move(*previous->frame);
      out = std::move(done.result);
    }
    m.inFlight.emplace(std::move(next));
    return out;
  } catch (...) {
    if (next.front.valid()) next.front.wait();
    m.broken = true;
    throw;
  }
}

std::optional<FrameResult> Pipeline::flush() {
  Impl& m = *impl_;
  if (!m.inFlight) return std::nullopt;
  Impl::InFlight last = std::move(*m.inFlight);
  m.inFlight.reset();
  try {
    Impl::Front r = last.front.get();
    m.back(*last.frame, r);
    r.result.input = std::move(*last.frame);
    return std::move(r.result);
  } catch (...) {
    m.broken = true;
    throw;
  }
}

void Pipeline::reset() {
  Impl& m = *impl_;
  if (m.inFlight && m.inFlight->front.valid()) m.inFlight->front.wait();
  m.inFlight.reset();
  m.localizer = localization::SelectedLocalizer(kindOf(m.p, m.model ? &*m.model : nullptr),
                                                m.p.engine, m.p.engineOnDepthOnly, m.p.baseline);
  m.tracker = tracking::Tracker(trackerParameters(m.p));
  if (m.extractor)
    m.extractor.emplace(*m.p.representation, m.model ? m.model->features : m.p.features);
  m.people.clear();
  m.size.reset();
  m.lastIndex.reset();
  m.broken = false;
}

int Pipeline::warmUp(int maxFrames) const {
  const Impl& m = *impl_;
  // The CPU reference builds nothing: its first frame costs what the others do.
  if (!m.model || !m.extractor || m.backend.kind() == BackendKind::CpuReference) return 0;
  auto scene = sim::SimConfig::preset("paper");
  scene.players = 3;
  scene.rounds = 1;
  sim::SceneSimulator source(scene, 1);
  PipelineParameters p = m.p;
  p.sourceFrames.reset();
  Pipeline warm(*m.model, m.backend, p);
  int frames = 0, after = -1;  // after: frames run since the first decided activity
  auto look = [&](const std::optional<FrameResult>& r) {
    if (!r || after >= 0) return;
    for (const auto& person : r->people)
      if (person.activity && !person.activity->label.empty()) after = 0;
  };
  while (frames < maxFrames && after < 3) {
    auto f = source.next();
    if (!f) break;
    // A baseline whose window model the model was not trained with is
    // refused on color frames only (check): it warms up on depth.
    if (m.mismatch) f->color = {};
    look(warm.push(std::move(*f)));
    ++frames;
    if (after >= 0) ++after;
  }
  look(warm.flush());
  return frames;
}

int Pipeline::latencyFrames() const noexcept {
  return impl_->extractor ? impl_->extractor->latencyFrames() : 0;
}
const PipelineParameters& Pipeline::parameters() const noexcept { return impl_->p; }
const localization::SelectedLocalizer& Pipeline::localizer() const noexcept {
  return impl_->localizer;
}
const tracking::Tracker& Pipeline::tracker() const noexcept { return impl_->tracker; }
bool Pipeline::hasModel() const noexcept { return impl_->model.has_value(); }
const std::vector<std::string>& Pipeline::activities() const noexcept {
  static const std::vector<std::string> none;
  return impl_->model ? impl_->model->activities : none;
}

std::string Pipeline::describe() const {
  auto orOff = [](float v, const char* unit) {
    if (!(v > 0)) return std::string("off");
    std::ostringstream s;
    s << v << unit;
    return s.str();
  };
  const auto& l = impl_->localizer;
  std::string d;
  if (const auto* b = l.baseline()) {
    d = "baseline HOG sliding windows (model: " + b->model().name + ", fingerprint " +
        b->model().fingerprint() + ", " + std::to_string(b->windowsPerFrame()) +
        " windows per frame, stride " + std::to_string(b->stride()) + ")";
  } else {
    const auto& p = l.engine()->parameters();
    d = std::string("AdHuC, HOG rejector: ") +
        (l.engine()->hogModel() ? l.engine()->hogModel()->name : "none") +
        ", depth-only rejector: " +
        (l.engine()->depthHogModel() ? l.engine()->depthHogModel()->name : "none") +
        ", body depth cut: " + orOff(p.bodyDepthM, " m") +
        ", last-person merge: " + orOff(p.lastPersonMergeM, " m") +
        ", sudden-join cut: " + orOff(p.suddenGrowthFactor, "x") +
        ", contact slices: " + (p.contactSlices > 0 ? std::to_string(p.contactSlices) : "off") +
        ", fragments joined: " + orOff(p.fragmentShare, "");
  }
  const auto& t = impl_->tracker.parameters();
  return d + ", hidden birth: " + orOff(t.hiddenBirthDepthM, " m") +
         ", birth margin: " + orOff(t.birthHogMargin, "");
}

}  // namespace adhuc
