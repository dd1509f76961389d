#include "adhuc/recognition/activity_model.hpp"

#include <libsvm/svm.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>

#include "adhuc/backend.hpp"
#include "adhuc/files.hpp"
#include "adhuc/kernel_abi.h"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/sources/frame_source.hpp"
#include "recognition/parameters_json.hpp"
#include "sources/files.hpp"

namespace adhuc::recognition {

namespace {

// ---- LIBSVM on a precomputed kernel ------------------------------------------

void quiet(const char*) {}

// PCL's pcl_ml library carries its own LIBSVM (3.11, another svm_parameter
// layout) under the same symbol names; a program that links pcl_ml ahead of
// this library gets its svm_train in place of Debian's, and models that are
// silently wrong (seen: CI's sanitizer test binary linked all of PCL,
// 2026-12-14: cross-validation accuracy 0.08 on separable data). The
// version symbol is interposed with the functions, so it tells. Only an
// older one is refused: Debian keeps libsvm.so.3 across compatible 3.x.
void requireTheLibsvmWeWereBuiltWith() {
  if (libsvm_version < LIBSVM_VERSION)
    throw Error("LIBSVM: this program's svm_train is LIBSVM " + std::to_string(libsvm_version) +
                ", older than the " + std::to_string(LIBSVM_VERSION) +
                " this library was built with: another copy of LIBSVM (PCL's pcl_ml carries one) "
                "comes first in the link order; link pcl_ml after adhuc, or not at all");
}

// One binary C-SVC on rows `train` of the kernel matrix K (N x N), labels
// +1 / -1. Returns the support vectors as indices into `train`'s rows of K.
BinarySvm trainBinary(const Image<float>& kernel, const std::vector<int>& train,
                      const std::vector<double>& y, double c) {
  const int n = int(train.size());
  std::vector<std::vector<svm_node>> nodes(static_cast<std::size_t>(n));
  std::vector<svm_node*> rows(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    auto& r = nodes[std::size_t(i)];
    r.resize(std::size_t(n) + 2);
    r[0] = {0, double(i + 1)};  // PRECOMPUTED: the sample's serial number
    for (int j = 0; j < n; ++j)
      r[std::size_t(j) + 1] = {j + 1,
                               double(kernel.at(train[std::size_t(j)], train[std::size_t(i)]))};
    r[std::size_t(n) + 1] = {-1, 0.0};
    rows[std::size_t(i)] = r.data();
  }
  std::vector<double> labels = y;
  svm_problem problem{n, labels.data(), rows.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = PRECOMPUTED;
  param.C = c;
  param.eps = 1e-3;
  param.cache_size = 64;
  param.shrinking = 1;
  param.probability = 0;
  requireTheLibsvmWeWereBuiltWith();
  if (const char* err = svm_check_parameter(&problem, &param))
    throw InvalidArgument(std::string("LIBSVM: ") + err);
  svm_set_print_string_function(quiet);
  svm_model* m = svm_train(&problem, &param);
  BinarySvm out;
  // LIBSVM's decision is for its first label: make it for +1.
  const double sign = m->nr_class == 2 && m->label[0] == -1 ? -1.0 : 1.0;
  if (m->nr_class == 2) {
    for (int k = 0; k < m->l; ++k) {
      out.supportVectors.push_back(train[std::size_t(int(m->SV[k][0].value) - 1)]);
      out.coefficients.push_back(sign * m->sv_coef[0][k]);
    }
    out.rho = sign * m->rho[0];
  } else {
    out.rho = m->label[0] == 1 ? -1.0 : 1.0;  // one class only: a constant decision
  }
  svm_free_and_destroy_model(&m);
  return out;
}

double decide(const BinarySvm& s, const Image<float>& kernel, int row) {
  double f = -s.rho;
  for (std::size_t k = 0; k < s.supportVectors.size(); ++k)
    f += s.coefficients[k] * double(kernel.at(s.supportVectors[k], row));
  return f;
}

// One-vs-all on `train`, then the accuracy of argmax on `test` (indices into K).
double foldAccuracy(const Image<float>& kernel, const std::vector<int>& labels, int classes,
                    const std::vector<int>& train, const std::vector<int>& test, double c) {
  std::vector<BinarySvm> svms;
  for (int a = 0; a < classes; ++a) {
    std::vector<double> y;
    for (const int i : train) y.push_back(labels[std::size_t(i)] == a ? 1.0 : -1.0);
    svms.push_back(trainBinary(kernel, train, y, c));
  }
  int correct = 0;
  for (const int i : test) {
    int best = 0;
    double bestValue = -1e300;
    for (int a = 0; a < classes; ++a) {
      const double v = decide(svms[std::size_t(a)], kernel, i);
      if (v > bestValue) bestValue = v, best = a;
    }
    correct += best == labels[std::size_t(i)];
  }
  return test.empty() ? 0.0 : double(correct) / double(test.size());
}

// ---- files -----------------------------------------------------------------------

std::string base64(const void* data, std::size_t bytes) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes; i += 3) {
    const unsigned v = unsigned(p[i]) << 16 | (i + 1 < bytes ? unsigned(p[i + 1]) << 8 : 0u) |
                       (i + 2 < bytes ? unsigned(p[i + 2]) : 0u);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < bytes ? t[(v >> 6) & 63] : '=';
    out += i + 2 < bytes ? t[v & 63] : '=';
  }
  return out;
}

std::vector<unsigned char> unbase64(const std::string& s, const std::string& where) {
  auto value = [&](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    throw DataError(where + ": not base64");
  };
  if (s.size() % 4 != 0)
    throw DataError(where + ": not base64 (length " + std::to_string(s.size()) + ")");
  std::vector<unsigned char> out;
  for (std::size_t i = 0; i < s.size(); i += 4) {
    const int a = value(s[i]), b = value(s[i + 1]);
    const int c = s[i + 2] == '=' ? 0 : value(s[i + 2]), d = s[i + 3] == '=' ? 0 : value(s[i + 3]);
    const unsigned v = unsigned(a) << 18 | unsigned(b) << 12 | unsigned(c) << 6 | unsigned(d);
    out.push_back((unsigned char)(v >> 16));
    if (s[i + 2] != '=') out.push_back((unsigned char)(v >> 8));
    if (s[i + 3] != '=') out.push_back((unsigned char)v);
  }
  return out;
}

// Arrays are deflated before base64: the codebook's Q8 values and the sparse
// histograms compress 3x and 18x (docs/recognition.md, model file).
std::string deflated(const void* data, std::size_t bytes) {
  uLongf size = compressBound(uLong(bytes));
  std::vector<unsigned char> out(size);
  if (compress2(out.data(), &size, static_cast<const Bytef*>(data), uLong(bytes),
                Z_BEST_COMPRESSION) != Z_OK)
    throw InvalidArgument("model file: zlib could not deflate " + std::to_string(bytes) + " bytes");
  return base64(out.data(), size);
}

// The size is known from the other fields, so a damaged or hostile stream can
// never inflate past it.
std::vector<unsigned char> inflated(const std::string& text, std::size_t bytes,
                                    const std::string& where) {
  const std::vector<unsigned char> packed = unbase64(text, where);
  // Deflate expands at most 1032:1 (zlib's technical details): anything more
  // is refused before the buffer is allocated.
  if (bytes / 1032 > packed.size())
    throw DataError(where + ": " + std::to_string(packed.size()) +
                    " deflated bytes cannot hold the " + std::to_string(bytes) +
                    " bytes its sizes say");
  std::vector<unsigned char> out(bytes);
  uLongf size = uLongf(bytes);
  const int rc = uncompress(out.data(), &size, packed.data(), uLong(packed.size()));
  if (rc == Z_BUF_ERROR)
    throw DataError(where + ": inflates to more than the " + std::to_string(bytes) +
                    " bytes its sizes say");
  if (rc != Z_OK) throw DataError(where + ": not a zlib stream (" + zError(rc) + ")");
  if (size != bytes)
    throw DataError(where + ": inflates to " + std::to_string(size) + " bytes, its sizes say " +
                    std::to_string(bytes));
  return out;
}

}  // namespace

namespace {

// |rho|, |coefficient|, gamma and C beyond this are no trained SVM's (a
// trained coefficient is at most C, from a grid up to 1e4): with at most 10^7
// support vectors and kernel values in [0, 1], every decision value stays
// finite.
constexpr double kLargestSvmValue = 1e12;

double inRange(double v, double lo, double hi, const std::string& where, const std::string& name) {
  if (!(v >= lo && v <= hi))  // NaN fails too
    throw DataError(where + ": " + name + " is " + std::to_string(v) + ", expected a number from " +
                    std::to_string(lo) + " to " + std::to_string(hi));
  return v;
}

void checkActivities(const std::vector<std::string>& a, const std::string& where) {
  if (a.size() < 2)
    throw DataError(where + ": activities: " + std::to_string(a.size()) +
                    " named, a model tells at least 2 apart");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].empty()) throw DataError(where + ": activities[" + std::to_string(i) + "] is empty");
    for (std::size_t j = 0; j < i; ++j)
      if (a[i] == a[j])
        throw DataError(where + ": activities[" + std::to_string(i) + "] '" + a[i] +
                        "' is named twice");
  }
}

// Bag-of-words histograms: each channel's bins are fractions of its
// features, in [0, 1], summing to 1 (or 0 for an empty channel).
void checkHistograms(const Image<float>& h, int channels, const std::string& where) {
  const int perChannel = h.width() / std::max(channels, 1);
  for (int i = 0; i < h.height(); ++i)
    for (int c = 0; c < channels; ++c) {
      double sum = 0;
      for (int b = c * perChannel; b < (c + 1) * perChannel; ++b) {
        const float v = h.at(b, i);
        if (!(v >= 0.0f && v <= 1.0f))
          throw DataError(where + ": svm.training_histograms: instance " + std::to_string(i) +
                          ", bin " + std::to_string(b) + " is " + std::to_string(v) +
                          ", expected a fraction from 0 to 1");
        sum += double(v);
      }
      if (sum > 1.0 + 1e-3)
        throw DataError(where + ": svm.training_histograms: instance " + std::to_string(i) +
                        (channels > 1 ? ", channel " + std::to_string(c) : std::string()) +
                        " sums to " + std::to_string(sum) + ", expected at most 1");
    }
}

}  // namespace

std::vector<float> ActivityModel::histogram(std::span<const int> words,
                                            std::span<const int> channels,
                                            std::span<const std::int64_t> frames) const {
  return pyramidHistogram(words, channels, frames, codebook.words.rows(),
                          features::histogramChannels(representation), temporalLevels);
}

Image<double> ActivityModel::decisions(Backend& backend, const Image<float>& histograms) const {
  const Image<float> d = backend.chiSquaredDistances({histograms, trainingHistograms});
  const Image<float> k = chiSquaredKernel(d, gamma);  // M x N, row = histogram
  Image<double> out(int(svms.size()), histograms.height());
  for (int i = 0; i < histograms.height(); ++i)
    for (std::size_t a = 0; a < svms.size(); ++a) {
      const BinarySvm& s = svms[a];
      double f = -s.rho;
      for (std::size_t j = 0; j < s.supportVectors.size(); ++j)
        f += s.coefficients[j] * double(k.at(s.supportVectors[j], i));
      // A loaded model's checked ranges keep f finite; a NaN would make
      // whichever activity came first the label, so it is an error instead.
      if (!std::isfinite(f))
        throw Error("model " + name + ": activity " + activities[a] +
                    "'s decision value is not finite (" + std::to_string(f) +
                    "): the model or the histogram is damaged");
      out.at(int(a), i) = f;
    }
  return out;
}

std::vector<int> ActivityModel::predict(Backend& backend, const Image<float>& histograms) const {
  const Image<double> d = decisions(backend, histograms);
  std::vector<int> out(std::size_t(d.height()), 0);
  for (int i = 0; i < d.height(); ++i)
    for (int a = 1; a < d.width(); ++a)
      if (d.at(a, i) > d.at(out[std::size_t(i)], i)) out[std::size_t(i)] = a;
  return out;
}

// Cross-validation folds: the groups in a seeded shuffle, the k-th of them
// in fold k mod folds, at most as many folds as groups. Each instance is its
// own group where `groups` is empty or names only one (a group cannot be
// split into folds). `visit`: the instances in the shuffled groups' order
// (each group's in index order); `fold`: each instance's fold; `groups`:
// how many `groups` named.
struct Folds {
  std::vector<int> visit, fold;
  int count = 2;
  std::size_t groups = 0;
};

Folds foldsOf(int n, const std::vector<std::string>& groups, int folds, std::uint64_t seed) {
  std::vector<int> group(static_cast<std::size_t>(n));
  std::map<std::string, int> number;
  for (std::size_t i = 0; i < groups.size(); ++i)
    group[i] = number.emplace(groups[i], int(number.size())).first->second;
  Folds out;
  out.groups = number.size();
  const bool byGroup = number.size() >= 2;
  if (!byGroup) std::iota(group.begin(), group.end(), 0);
  const int count = byGroup ? int(number.size()) : n;
  std::vector<int> order(static_cast<std::size_t>(count));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  for (int i = count - 1; i > 0; --i)
    std::swap(order[std::size_t(i)], order[rng() % std::uint64_t(i + 1)]);
  out.count = std::clamp(folds, 2, std::max(count, 2));
  std::vector<std::vector<int>> members(static_cast<std::size_t>(count));
  for (int i = 0; i < n; ++i) members[std::size_t(group[std::size_t(i)])].push_back(i);
  out.fold.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < count; ++k)
    for (const int i : members[std::size_t(order[std::size_t(k)])]) {
      out.fold[std::size_t(i)] = k % out.count;
      out.visit.push_back(i);
    }
  return out;
}

void trainSvms(Backend& backend, ActivityModel& model, const Image<float>& histograms,
               const std::vector<int>& labels, const SvmParameters& p,
               const std::function<void(const std::string&)>& log,
               const std::vector<std::string>& groups) {
  const int n = histograms.height(), classes = int(model.activities.size());
  if (n < 2 || int(labels.size()) != n || classes < 2)
    throw InvalidArgument("SVM training: " + std::to_string(n) + " instances, " +
                          std::to_string(classes) + " activities");
  for (const int l : labels)
    if (l < 0 || l >= classes) throw InvalidArgument("SVM training: label out of range");
  const Image<float> distances = backend.chiSquaredDistances({histograms, histograms});
  double mean = 0;
  for (const float v : distances.pixels()) mean += double(v);
  mean /= double(std::max<std::size_t>(distances.pixelCount() - std::size_t(n), 1));
  if (!(mean > 0)) mean = 1.0;
  if (!groups.empty() && int(groups.size()) != n)
    throw InvalidArgument("SVM training: " + std::to_string(groups.size()) + " groups for " +
                          std::to_string(n) + " instances");
  const Folds folds = foldsOf(n, groups, p.folds, p.seed);
  if (log && folds.groups >= 2)
    log("cross-validation: " + std::to_string(folds.count) + " folds over " +
        std::to_string(folds.groups) + " groups (a group's instances never in two folds)");
  if (log && folds.groups == 1)
    log("cross-validation: one group only (one subject or sequence): " +
        std::to_string(folds.count) + " folds over its instances");
  double best = -1;
  for (const double scale : p.gammaScales) {
    const Image<float> kernel = chiSquaredKernel(distances, scale / mean);
    for (const double c : p.cGrid) {
      double acc = 0;
      for (int f = 0; f < folds.count; ++f) {
        std::vector<int> train, test;
        for (const int i : folds.visit)
          (folds.fold[std::size_t(i)] == f ? test : train).push_back(i);
        acc += foldAccuracy(kernel, labels, classes, train, test, c) * double(test.size());
      }
      acc /= double(n);
      if (log) {
        std::ostringstream s;
        s << "cross-validation: gamma " << scale << "/mean, C " << c << ": " << acc;
        log(s.str());
      }
      if (acc > best) {
        best = acc;
        model.gamma = scale / mean;
        model.c = c;
      }
    }
  }
  model.crossValidationAccuracy = best;
  const Image<float> kernel = chiSquaredKernel(distances, model.gamma);
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  model.svms.clear();
  for (int a = 0; a < classes; ++a) {
    std::vector<double> y;
    for (const int l : labels) y.push_back(l == a ? 1.0 : -1.0);
    model.svms.push_back(trainBinary(kernel, all, y, model.c));
  }
  model.trainingHistograms = histograms;
}

namespace detail {

nlohmann::json featureParametersJson(const features::HumanCenteredFeatures::Parameters& p) {
  const auto& d = p.detection;
  const auto& h = p.harris3d;
  return {{"sigma_px", d.sigmaPx},
          {"delta_m", d.deltaM},
          {"tau", d.tau},
          {"omega_tau", d.omegaTau},
          {"alpha", d.alpha},
          {"threshold", d.threshold},
          {"suppression_radius_px", d.suppressionRadiusPx},
          {"sigma0", p.support.sigma0},
          {"tau0", p.support.tau0},
          {"fixed_support_depth_m", p.support.fixedSupportDepthM},
          {"cuboid_side_sigmas", p.cuboidSideSigmas},
          {"harris3d",
           {{"sigma_sq", h.sigmaSq},
            {"tau_sq", h.tauSq},
            {"s", h.s},
            {"k", h.k},
            {"threshold", h.threshold},
            {"side_sigmas", p.harris3dSideSigmas},
            {"frames_taus", p.harris3dFramesTaus}}}};
}

}  // namespace detail

void ActivityModel::save(const std::filesystem::path& file) const {
  using nlohmann::json;
  json featuresJson = detail::featureParametersJson(features);
  featuresJson["representation"] = features::representationName(representation);
  featuresJson["localizer"] = localization::localizerKindName(localizer);
  json svmJson = json::array();
  for (std::size_t a = 0; a < svms.size(); ++a)
    svmJson.push_back({{"activity", activities[a]},
                       {"rho", svms[a].rho},
                       {"support_vectors", svms[a].supportVectors},
                       {"coefficients", svms[a].coefficients}});
  const json doc{{"format", kFormat},
                 {"name", name},
                 {"activities", activities},
                 {"features", featuresJson},
                 {"codebook",
                  {{"words", codebook.words.rows()},
                   {"dims", codebook.words.dims()},
                   {"samples", codebookParameters.samples},
                   {"max_iterations", codebookParameters.maxIterations},
                   {"seed", codebookParameters.seed},
                   {"iterations", codebook.iterations},
                   {"values_u16_zlib_base64",
                    deflated(codebook.words.values().data(), codebook.words.values().size() * 2)}}},
                 {"histogram", {{"temporal_levels", temporalLevels}}},
                 {"svm",
                  {{"gamma", gamma},
                   {"c", c},
                   {"cross_validation_accuracy", crossValidationAccuracy},
                   {"training_instances", trainingHistograms.height()},
                   {"training_histograms_f32_zlib_base64",
                    deflated(trainingHistograms.data(), trainingHistograms.sizeBytes())},
                   {"one_vs_all", svmJson}}}};
  json out = doc;
  if (localizer == localization::LocalizerKind::Baseline && !baselineModel.empty())
    out["features"]["baseline_model"] = baselineModel;
  if (localizer == localization::LocalizerKind::Baseline && !baselineModelFingerprint.empty())
    out["features"]["baseline_model_fingerprint"] = baselineModelFingerprint;
  writeFileAtomically(file, out.dump() + "\n");
}

ActivityModel ActivityModel::load(const std::filesystem::path& file) {
  using nlohmann::json;
  const std::string where = file.string();
  // Bounded in size (a 1000-word model with 100,000 training histograms
  // deflates to well under 1 GiB) and in nesting (the file's own depth is 5),
  // so that a hostile file cannot exhaust memory or the stack.
  json doc;
  try {
    doc = files::parseJsonText(files::readText(file, std::size_t(1) << 30), where, 16);
  } catch (const DataError& e) {
    throw DataError(where + ": not a model file (" + e.what() + ")");
  }
  auto field = [&](const json& j, const char* key, const std::string& path) -> const json& {
    if (!j.is_object() || !j.contains(key))
      throw DataError(where + ": missing field " + path + key);
    return j.at(key);
  };
  try {
    const std::string format = field(doc, "format", "").get<std::string>();
    const bool v1 = format == kFormatV1;
    if (format != kFormat && !v1)
      throw DataError(where + ": format '" + format + "', this engine reads '" + kFormat +
                      "' and '" + kFormatV1 + "'");
    // v1 stored raw little-endian arrays in base64, v2 deflates them first.
    auto array = [&](const json& parent, const std::string& path, const std::string& stem,
                     std::size_t bytes) {
      const std::string key = stem + (v1 ? "_base64" : "_zlib_base64");
      const std::string name = where + ": " + path + key;
      const std::string text = field(parent, key.c_str(), path).get<std::string>();
      if (v1) {
        auto raw = unbase64(text, name);
        if (raw.size() != bytes)
          throw DataError(name + " holds " + std::to_string(raw.size()) + " bytes, its sizes say " +
                          std::to_string(bytes));
        return raw;
      }
      return inflated(text, bytes, name);
    };
    ActivityModel m;
    m.name = field(doc, "name", "").get<std::string>();
    m.activities = field(doc, "activities", "").get<std::vector<std::string>>();
    checkActivities(m.activities, where);
    const json& f = field(doc, "features", "");
    // Absent in files written before representations were selectable: AdHuC.
    if (f.contains("representation")) {
      try {
        m.representation = features::representationNamed(f.at("representation").get<std::string>());
      } catch (const InvalidArgument& e) {
        throw DataError(where + ": features.representation: " + e.what());
      }
    }
    // Absent in files written before it was recorded: every such model was
    // trained on people the engine's localizer found.
    if (f.contains("localizer")) {
      try {
        m.localizer = localization::localizerKindNamed(f.at("localizer").get<std::string>());
      } catch (const InvalidArgument& e) {
        throw DataError(where + ": features.localizer: " + e.what());
      }
    }
    // The baseline's window model; absent in files written before it was
    // recorded, which all used OpenCV's pedestrian model.
    if (m.localizer == localization::LocalizerKind::Baseline) {
      m.baselineModel = "opencv";
      if (f.contains("baseline_model")) {
        if (!f.at("baseline_model").is_string() ||
            f.at("baseline_model").get<std::string>().empty())
          throw DataError(where + ": features.baseline_model: expected a model's name");
        m.baselineModel = f.at("baseline_model").get<std::string>();
      }
      if (f.contains("baseline_model_fingerprint")) {
        const auto& fp = f.at("baseline_model_fingerprint");
        const bool hex16 =
            fp.is_string() && fp.get<std::string>().size() == 16 &&
            fp.get<std::string>().find_first_not_of("0123456789abcdef") == std::string::npos;
        if (!hex16)
          throw DataError(where +
                          ": features.baseline_model_fingerprint: expected 16 hex digits, got " +
                          fp.dump());
        m.baselineModelFingerprint = fp.get<std::string>();
      }
    }
    auto& d = m.features.detection;
    d.sigmaPx = field(f, "sigma_px", "features.").get<double>();
    d.deltaM = field(f, "delta_m", "features.").get<double>();
    d.tau = field(f, "tau", "features.").get<double>();
    d.omegaTau = field(f, "omega_tau", "features.").get<double>();
    d.alpha = field(f, "alpha", "features.").get<double>();
    d.threshold = field(f, "threshold", "features.").get<double>();
    d.suppressionRadiusPx = field(f, "suppression_radius_px", "features.").get<int>();
    m.features.support.sigma0 = field(f, "sigma0", "features.").get<double>();
    m.features.support.tau0 = field(f, "tau0", "features.").get<double>();
    m.features.support.fixedSupportDepthM =
        field(f, "fixed_support_depth_m", "features.").get<double>();
    // Absent in files written before it could be chosen: Dollar's 6.
    // Sizes and scales a representation other than the model's ignores: still
    // positive in a sound file.
    auto positive = [&](const json& parent, const char* key, const std::string& path) {
      const double v = field(parent, key, path).get<double>();
      if (!(v > 0.0) || !std::isfinite(v))
        throw DataError(where + ": " + path + key + " must be positive, got " + std::to_string(v));
      return v;
    };
    if (f.contains("cuboid_side_sigmas"))
      m.features.cuboidSideSigmas = positive(f, "cuboid_side_sigmas", "features.");
    // Absent in files written before it was recorded: the values every
    // Harris3D model was trained with until then (this build's defaults).
    if (f.contains("harris3d")) {
      const json& h = field(f, "harris3d", "features.");
      const std::string at = "features.harris3d.";
      auto& p = m.features.harris3d;
      p.sigmaSq = positive(h, "sigma_sq", at);
      p.tauSq = positive(h, "tau_sq", at);
      p.s = positive(h, "s", at);
      p.k = field(h, "k", at).get<double>();  // >= 0: the stage's check below
      p.threshold = field(h, "threshold", at).get<double>();
      m.features.harris3dSideSigmas = positive(h, "side_sigmas", at);
      m.features.harris3dFramesTaus = positive(h, "frames_taus", at);
    }
    // The feature stage's own checks (a support wider than HOG3D describes,
    // a negative threshold, ...), here rather than at the first frame, so
    // that a damaged file is named.
    try {
      features::PersonFeatures(m.representation, m.features);
    } catch (const InvalidArgument& e) {
      throw DataError(where + ": features: " + e.what());
    }
    const json& cb = field(doc, "codebook", "");
    const int words = field(cb, "words", "codebook.").get<int>();
    const int dims = field(cb, "dims", "codebook.").get<int>();
    m.codebookParameters.words = words;
    m.codebookParameters.samples = field(cb, "samples", "codebook.").get<int>();
    m.codebookParameters.maxIterations = field(cb, "max_iterations", "codebook.").get<int>();
    m.codebookParameters.seed = field(cb, "seed", "codebook.").get<std::uint64_t>();
    m.codebook.iterations = field(cb, "iterations", "codebook.").get<int>();
    if (words < 1 || words > 1'000'000 || dims != description::kDescriptorLength)
      throw DataError(where + ": codebook: " + std::to_string(words) + " words of " +
                      std::to_string(dims) + " values (this engine's descriptors have " +
                      std::to_string(description::kDescriptorLength) + ")");
    const auto raw =
        array(cb, "codebook.", "values_u16", std::size_t(words) * std::size_t(dims) * 2);
    m.codebook.words = DescriptorMatrix(dims);
    std::vector<std::uint16_t> row(static_cast<std::size_t>(dims));
    for (int w = 0; w < words; ++w) {
      std::memcpy(row.data(), raw.data() + std::size_t(w) * std::size_t(dims) * 2,
                  std::size_t(dims) * 2);
      m.codebook.words.addQuantized(row);
    }
    // Absent in files written before the temporal pyramid: the paper's one bag.
    if (doc.contains("histogram")) {
      const json& h = field(doc, "histogram", "");
      const json& levels = field(h, "temporal_levels", "histogram.");
      if (!levels.is_number_integer() || levels.get<std::int64_t>() < 1 ||
          levels.get<std::int64_t>() > kMaxTemporalLevels)
        throw DataError(where + ": histogram.temporal_levels: expected 1 to " +
                        std::to_string(kMaxTemporalLevels) + ", got " + levels.dump());
      m.temporalLevels = levels.get<int>();
    }
    const json& s = field(doc, "svm", "");
    m.gamma = inRange(field(s, "gamma", "svm.").get<double>(), 1e-12, kLargestSvmValue, where,
                      "svm.gamma");
    m.c = inRange(field(s, "c", "svm.").get<double>(), 1e-12, kLargestSvmValue, where, "svm.c");
    m.crossValidationAccuracy = inRange(field(s, "cross_validation_accuracy", "svm.").get<double>(),
                                        0.0, 1.0, where, "svm.cross_validation_accuracy");
    const int n = field(s, "training_instances", "svm.").get<int>();
    if (n < 1 || n > 10'000'000)
      throw DataError(where + ": svm.training_instances " + std::to_string(n) +
                      " is not a count of instances");
    // words x channels bins (DLMC-STIP's depth layers in each temporal cell).
    const int bins = m.histogramBins();
    const auto hist =
        array(s, "svm.", "training_histograms_f32", std::size_t(n) * std::size_t(bins) * 4);
    m.trainingHistograms = Image<float>(bins, n);
    std::memcpy(m.trainingHistograms.data(), hist.data(), hist.size());
    checkHistograms(m.trainingHistograms, m.histogramChannels(), where);
    const json& ova = field(s, "one_vs_all", "svm.");
    if (!ova.is_array() || ova.size() != m.activities.size())
      throw DataError(where + ": svm.one_vs_all needs one model per activity (" +
                      std::to_string(m.activities.size()) + ")");
    for (const auto& a : ova) {
      BinarySvm b;
      const std::string at = "svm.one_vs_all[" + std::to_string(m.svms.size()) + "].";
      b.rho = inRange(field(a, "rho", at).get<double>(), -kLargestSvmValue, kLargestSvmValue, where,
                      at + "rho");
      b.supportVectors = field(a, "support_vectors", at).get<std::vector<int>>();
      b.coefficients = field(a, "coefficients", at).get<std::vector<double>>();
      for (const double v : b.coefficients)
        inRange(v, -kLargestSvmValue, kLargestSvmValue, where, at + "coefficients[]");
      if (b.supportVectors.size() != b.coefficients.size())
        throw DataError(where +
                        ": svm.one_vs_all[]: support vectors and coefficients differ in number");
      for (const int v : b.supportVectors)
        if (v < 0 || v >= n)
          throw DataError(where + ": svm.one_vs_all[]: support vector index out of range");
      m.svms.push_back(std::move(b));
    }
    return m;
  } catch (const DataError&) {
    throw;
  } catch (const std::exception& e) {
    throw DataError(where + ": " + e.what());
  }
}

}  // namespace adhuc::recognition
