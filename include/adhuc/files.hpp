#pragma once
// Writing a file so that a crash, a full disk or a killed process leaves the
// old file (or none) in place, never half of a new one.
#include <filesystem>
#include <string_view>

namespace adhuc {
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);
}  // namespace adhuc
