#pragma once
// Small file helpers with errors that name the file.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace adhuc::files {

// The whole file; DataError if missing, unreadable or larger than maxBytes.
std::string readText(const std::filesystem::path& path, std::size_t maxBytes);

// Writes to a temporary file beside `path`, flushes it, then renames it over
// `path`: a crash or a full disk leaves the old file (or none) intact.
void writeAtomically(const std::filesystem::path& path, std::string_view bytes);
// Writes `bytes` to `path` (created or truncated), checking every write and
// the close, without fsync: for files inside a staging folder that is made
// durable and renamed into place as a whole. Error naming the path on failure.
void writeChecked(const std::filesystem::path& path, std::string_view bytes);

// Writes all of `bytes` to `fd`, again after short writes and EINTR; the
// reason on failure, "" on success.
std::string writeAll(int fd, std::string_view bytes);

// Parses JSON with a nesting limit; DataError naming the file and the byte.
nlohmann::json parseJsonText(const std::string& text, const std::string& name, int maxDepth = 32);
nlohmann::json parseJson(const std::filesystem::path& path, std::size_t maxBytes = 256u << 20,
                         int maxDepth = 32);

}  // namespace adhuc::files
