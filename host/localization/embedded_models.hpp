#pragma once
// Models the library ships, embedded at build time from models/ (cmake/EmbedKernels.cmake).
#include <string>

namespace adhuc {
// models/hog_rejector_sim.json: the default HOG rejector (models/README.md).
const std::string& embeddedSimRejectorModel();
}  // namespace adhuc
