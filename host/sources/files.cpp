#include "sources/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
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

namespace {
namespace fs = std::filesystem;

// A process's own descriptors: opening them is writing to what they are.
bool isDescriptorPath(const std::string& p) {
  return p == "/dev/stdout" || p == "/dev/stderr" || p.starts_with("/dev/fd/") ||
         p.starts_with("/proc/");
}

std::string kindOf(mode_t m) {
  return S_ISDIR(m)    ? "a folder"
         : S_ISBLK(m)  ? "a block device (the engine writes files, not disks)"
         : S_ISSOCK(m) ? "a socket"
                       : "not a file";
}

// Where a chain of symlinks ends (its last link dangling), at most 40 links.
fs::path followLinks(fs::path p) {
  std::error_code ec;
  for (int i = 0; i < 40 && fs::is_symlink(p, ec); ++i) {
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) break;
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p;
}

// NAME.tmp-HOST-PID-N: unique to this writer even when two processes on two
// machines with one shared folder (a cluster's job array), or two threads of
// one process, write the same file at once; the file is created with O_EXCL.
fs::path tmpFor(const OutputTarget& t) {
  if (t.kind != OutputKind::Replace) return {};
  static std::atomic<unsigned long> written{0};
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  for (char* c = host; *c; ++c)
    if (*c == '/') *c = '_';
  return t.path.string() + ".tmp-" + host + "-" + std::to_string(::getpid()) + "-" +
         std::to_string(written.fetch_add(1));
}
}  // namespace

OutputTarget resolveOutput(const fs::path& path) {
  const std::string p = path.string();
  if (p.empty()) throw InvalidArgument("an output needs a file name, got an empty one");
  if (p == "-") return {OutputKind::StandardOutput, path};
  if (isDescriptorPath(fs::absolute(path).lexically_normal().string()))
    return {OutputKind::WriteThrough, path};
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) {
    if (errno != ENOENT) throw Error(p + ": cannot look at it: " + std::strerror(errno));
    // New, or a dangling symlink: the name its links lead to.
    std::error_code ec;
    const fs::path target = fs::weakly_canonical(fs::absolute(followLinks(path)), ec);
    return {OutputKind::Replace, ec ? path : target};
  }
  if (S_ISREG(st.st_mode)) {
    std::error_code ec;
    const fs::path target = fs::canonical(path, ec);
    return {OutputKind::Replace, ec ? path : target};
  }
  if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return {OutputKind::WriteThrough, path};
  throw InvalidArgument(p + ": is " + kindOf(st.st_mode) + "; name a file to write");
}

void copyFileThrough(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::ifstream in(from, std::ios::binary);
  if (!in) throw Error(from.string() + ": cannot read the finished file back");
  AtomicFileWriter w(to);
  std::string chunk(1 << 20, '\0');
  while (in.read(chunk.data(), std::streamsize(chunk.size())) || in.gcount() > 0)
    w.write(std::string_view(chunk.data(), std::size_t(in.gcount())));
  if (in.bad()) throw Error(from.string() + ": cannot read the finished file back");
  w.commit();
}

int openWriteThrough(const OutputTarget& t) {
  const std::string p = t.path.string();
  if (t.kind == OutputKind::StandardOutput) {
    const int fd = ::fcntl(1, F_DUPFD_CLOEXEC, 3);
    if (fd < 0) throw Error("standard output: cannot use it: " + std::string(std::strerror(errno)));
    return fd;
  }
  // O_NONBLOCK: a FIFO nobody reads fails (ENXIO) instead of waiting forever.
  const int fd = ::open(p.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENXIO)
      throw Error(p + ": a FIFO that no process is reading (start its reader first)");
    throw Error(p + ": cannot open: " + std::strerror(errno));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    ::close(fd);
    throw Error(p + ": cannot open: " + std::strerror(errno));
  }
  return fd;
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path)
    : path_(std::move(path)), target_(resolveOutput(path_)), tmp_(tmpFor(target_)) {
  if (target_.kind != OutputKind::Replace) {
    fd_ = openWriteThrough(target_);
    return;
  }
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(tmp_.string() + ": cannot create: " + std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFileWriter::fail(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  throw Error(path_.string() + ": " + why);
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw Error(path_.string() + ": written after commit or failure");
  if (const std::string why = files::writeAll(fd_, bytes); !why.empty())
    fail("write failed (" + why + ")" + (tmp_.empty() ? "" : "; the previous file is untouched"));
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw Error(path_.string() + ": committed twice or after failure");
  if (tmp_.empty()) {  // written through: nothing to replace, nothing to sync (a pipe cannot)
    if (::close(std::exchange(fd_, -1)) != 0)
      fail(std::string("write failed (") + std::strerror(errno) + ")");
    return;
  }
  if (::fsync(fd_) != 0)
    fail(std::string("write failed (") + std::strerror(errno) +
         "); the previous file is untouched");
  if (::close(std::exchange(fd_, -1)) != 0)
    fail(std::string("write failed (") + std::strerror(errno) +
         "); the previous file is untouched");
  if (::rename(tmp_.c_str(), target_.path.c_str()) != 0)
    fail(std::string("cannot replace (") + std::strerror(errno) + ")");
}
}  // namespace adhuc
