#include "sources/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "adhuc/files.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::files {

std::string readText(const std::filesystem::path& path, std::size_t maxBytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw DataError(path.string() + ": missing (or not a regular file)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw DataError(path.string() + ": cannot read its size: " + ec.message());
  if (size > maxBytes)
    throw DataError(path.string() + ": " + std::to_string(size) + " bytes, more than the " +
                    std::to_string(maxBytes) + " allowed");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path.string() + ": cannot open: " + std::strerror(errno));
  std::string text(size, '\0');
  in.read(text.data(), std::streamsize(size));
  if (in.gcount() != std::streamsize(size)) throw DataError(path.string() + ": short read");
  return text;
}

std::string writeAll(int fd, std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? std::strerror(errno) : "no progress";
    done += std::size_t(n);
  }
  return {};
}

void writeChecked(const std::filesystem::path& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path.string() + ": cannot create: " + std::strerror(errno));
  if (const std::string why = writeAll(fd, bytes); !why.empty()) {
    ::close(fd);
    throw Error(path.string() + ": write failed (" + why + ")");
  }
  if (::close(fd) != 0)
    throw Error(path.string() + ": write failed (" + std::strerror(errno) + ")");
}

void writeAtomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFileWriter w(path);
  w.write(bytes);
  w.commit();
}

nlohmann::json parseJsonText(const std::string& text, const std::string& name, int maxDepth) {
  // The callback sees every value with its depth; refusing deep nesting keeps
  // the recursive parser's stack bounded on hostile input.
  auto limit = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > maxDepth)
      throw DataError(name + ": nested deeper than " + std::to_string(maxDepth) + " levels");
    return true;
  };
  try {
    return nlohmann::json::parse(text, limit);
  } catch (const nlohmann::json::parse_error& e) {
    throw DataError(name + ": not valid JSON (byte " + std::to_string(e.byte) + "): " + e.what());
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range 406, a number too large for a double (found by fuzzing)
    throw DataError(name + ": not valid JSON: " + e.what());
  }
}

nlohmann::json parseJson(const std::filesystem::path& path, std::size_t maxBytes, int maxDepth) {
  return parseJsonText(readText(path, maxBytes), path.string(), maxDepth);
}

}  // namespace adhuc::files

namespace adhuc {
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  files::writeAtomically(path, bytes);
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path)
    : path_(std::move(path)), tmp_(path_.string() + ".tmp-" + std::to_string(::getpid())) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(tmp_.string() + ": cannot create: " + std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(tmp_.c_str());
}

void AtomicFileWriter::fail(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw Error(path_.string() + ": " + why);
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw Error(path_.string() + ": written after commit or failure");
  if (const std::string why = files::writeAll(fd_, bytes); !why.empty())
    fail("write failed (" + why + "); the previous file is untouched");
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw Error(path_.string() + ": committed twice or after failure");
  if (::fsync(fd_) != 0)
    fail(std::string("write failed (") + std::strerror(errno) +
         "); the previous file is untouched");
  if (::close(std::exchange(fd_, -1)) != 0)
    fail(std::string("write failed (") + std::strerror(errno) +
         "); the previous file is untouched");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    fail(std::string("cannot replace (") + std::strerror(errno) + ")");
}
}  // namespace adhuc
