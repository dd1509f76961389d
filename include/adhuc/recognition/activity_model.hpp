#pragma once
// Recognition, METHOD.md sec. 5: bag-of-words histograms classified by
// one-against-all SVMs with a chi-squared kernel. The SVMs are trained by
// LIBSVM on the precomputed kernel matrix (one binary model per activity),
// C and gamma chosen by cross-validation on the training split only. An
// ActivityModel holds everything needed to run: the feature parameters, the
// codebook, the training histograms the kernel is taken against, and each
// activity's support vectors; it is saved as one versioned file.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/representation.hpp"
#include "adhuc/image.hpp"
#include "adhuc/recognition/codebook.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::recognition {

struct SvmParameters {
  std::vector<double> cGrid{0.1, 1.0, 10.0, 100.0, 1000.0};
  // gamma = scale / (mean chi-squared distance between training histograms),
  // the usual normalization (Zhang, Marszalek, Lazebnik, Schmid 2007).
  std::vector<double> gammaScales{0.25, 0.5, 1.0, 2.0, 4.0};
  int folds = 5;
  std::uint64_t seed = 1;  // fold assignment
  // Folds over groups (a subject's, else a sequence's instances in one fold:
  // train passes Instance::group to trainSvms); false: over instances, as
  // models before this choice were trained.
  bool foldsByGroup = true;
};

// One activity against the rest: f(x) = sum_k coef_k K(x_k, x) - rho,
// x_k the training histograms at `supportVectors`.
struct BinarySvm {
  std::vector<int> supportVectors;
  std::vector<double> coefficients;
  double rho = 0.0;
};

struct ActivityModel {
  // Version 2 deflates (zlib) the codebook and the training histograms before
  // base64; version 1 files (raw base64) are still read.
  static constexpr const char* kFormat = "adhuc-activity-model/2";
  static constexpr const char* kFormatV1 = "adhuc-activity-model/1";
  std::string name;                     // free text: what it was trained on
  std::vector<std::string> activities;  // class index = position
  features::Representation representation = features::Representation::AdHuC;
  // Who found the people it was trained on; eval finds them the same way.
  localization::LocalizerKind localizer = localization::LocalizerKind::AdHuC;
  // With the baseline: the name of its window model (BaselineLocalizer's)
  // and its HogModel::fingerprint() (empty in files written before it was
  // recorded: those are checked by name alone).
  std::string baselineModel;
  std::string baselineModelFingerprint;
  features::HumanCenteredFeatures::Parameters features;
  CodebookParameters codebookParameters;
  Codebook codebook;
  Image<float> trainingHistograms;  // N x histogramBins()
  double gamma = 1.0, c = 1.0;
  double crossValidationAccuracy = 0.0;
  std::vector<BinarySvm> svms;  // one per activity

  // The temporal pyramid's levels (pyramidHistogram, codebook.hpp): 1 is the
  // paper's one bag of words (the default); more, an option chosen by
  // cross-validation on the training split (TrainingParameters).
  int temporalLevels = 1;
  // A histogram's blocks of words, each summing to at most 1: the
  // representation's channels (features::histogramChannels) in every
  // temporal cell; and its length, words x blocks.
  int histogramChannels() const {
    return features::histogramChannels(representation) * temporalCells(temporalLevels);
  }
  int histogramBins() const { return codebook.words.rows() * histogramChannels(); }
  // A person's histogram: their features' words, histogram channels
  // (Feature::channel) and frames (Feature::frame; the temporal cells).
  std::vector<float> histogram(std::span<const int> words, std::span<const int> channels,
                               std::span<const std::int64_t> frames) const;

  // Decision values, one row per histogram (M x activities).
  Image<double> decisions(Backend& backend, const Image<float>& histograms) const;
  // The activity of the largest decision value, per histogram.
  std::vector<int> predict(Backend& backend, const Image<float>& histograms) const;

  // Writes the file atomically (a sibling temporary renamed over it).
  void save(const std::filesystem::path& file) const;
  // Throws DataError naming the file and the field for a damaged file or
  // another format version.
  static ActivityModel load(const std::filesystem::path& file);
};

// Trains the one-vs-all SVMs on `histograms` (N x words) with `labels`
// (activity indices), choosing C and gamma by k-fold cross-validation.
// `groups` (empty, or one name per histogram: Instance::group) keeps each
// group's instances in one fold, so that the accuracy is that of groups not
// trained on (the subjects of a cross-subject split); the groups, or the
// instances where none are given, are shuffled by the seed, and there are at
// most as many folds as groups. `log` receives progress lines.
void trainSvms(Backend& backend, ActivityModel& model, const Image<float>& histograms,
               const std::vector<int>& labels, const SvmParameters& p,
               const std::function<void(const std::string&)>& log = {},
               const std::vector<std::string>& groups = {});

}  // namespace adhuc::recognition
