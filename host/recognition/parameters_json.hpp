#pragma once
// The feature stage's parameters as JSON, written once: the model file's
// "features" section (ActivityModel::save, with the representation and
// localizer beside them) and a feature cache's key (feature_cache.cpp, with
// what only the cache needs) both take these keys.
#include <nlohmann/json.hpp>

#include "adhuc/features/feature_extractor.hpp"

namespace adhuc::recognition::detail {

nlohmann::json featureParametersJson(const features::HumanCenteredFeatures::Parameters& p);

}  // namespace adhuc::recognition::detail
