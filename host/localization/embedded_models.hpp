#pragma once
// Models the library ships, embedded at build time from models/ (cmake/EmbedKernels.cmake).
#include <string>

namespace adhuc {
// models/hog_rejector_sim.json: the default HOG rejector (models/README.md).
const std::string& embeddedSimRejectorModel();
// models/baseline_windows_sim.json: the baseline localizer's default window model.
const std::string& embeddedSimWindowModel();
// models/hog_rejector_depth_sim.json: the default rejector of depth-only frames.
const std::string& embeddedSimDepthRejectorModel();
}  // namespace adhuc
