#pragma once
// Writing a file so that a crash, a full disk or a killed process leaves the
// old file (or none) in place, never half of a new one.
#include <filesystem>
#include <string>
#include <string_view>

namespace adhuc {

// How an output path is written (docs/formats.md, "Where outputs go"):
// - Replace: a regular file, or a new name: written to a temporary beside it
//   and renamed over it at the end, so that it is whole or untouched. A
//   symlink is followed: its target is replaced and the link kept (a
//   dangling link's target is created).
// - WriteThrough: a character device, a FIFO, or a process's descriptor
//   (/dev/fd/N, /dev/stdout, /proc/self/fd/N, as process substitution
//   gives): opened and written as it is, never replaced; what was written
//   before an error stays written. A FIFO with no reader is an error, not a
//   wait.
// - StandardOutput: "-".
// A folder, a block device or a socket is refused (InvalidArgument naming it).
enum class OutputKind { Replace, WriteThrough, StandardOutput };
struct OutputTarget {
  OutputKind kind;
  std::filesystem::path path;  // Replace: the file that will be replaced (symlinks resolved)
};
OutputTarget resolveOutput(const std::filesystem::path& path);
// A WriteThrough or StandardOutput target opened for writing (a descriptor
// the caller closes; StandardOutput: a duplicate of 1); Error naming it.
int openWriteThrough(const OutputTarget& target);

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);
// A finished file written elsewhere (a video, a bag: formats their writers
// seek in) written to `to` as AtomicFileWriter writes it: for a target that
// cannot be renamed onto (a FIFO, a device, '-'). Errors name the file.
void copyFileThrough(const std::filesystem::path& from, const std::filesystem::path& to);

// Staging files and folders (an AtomicFileWriter's temporary, a dataset's
// hidden `.NAME.partial-PID` folder, a video's partial file) are removed when
// their writer is destroyed uncommitted. A process ended by a signal never
// destroys them: removeStagingOnInterrupt() installs handlers for SIGINT,
// SIGTERM and SIGHUP that remove every staging path still registered, then
// end the process by the same signal (the adhuc program calls it first thing;
// idempotent). A writer also removes stale staging siblings of its own output
// whose process is gone (a SIGKILL).
void removeStagingOnInterrupt();

// Registers `path` (file or folder) as staging for as long as it lives.
// (An empty path registers nothing.)
class StagingGuard {
 public:
  explicit StagingGuard(const std::filesystem::path& path);
  ~StagingGuard();
  StagingGuard(const StagingGuard&) = delete;
  StagingGuard& operator=(const StagingGuard&) = delete;

 private:
  int slot_ = -1;
};

// The same for a file written piece by piece (a long run's output): the
// pieces go to a temporary beside `path`, which replaces `path` only at
// commit(). Destroyed uncommitted (an error, a stop), it removes the
// temporary and leaves `path` as it was. Errors name `path` and the reason.
// A WriteThrough or StandardOutput target (resolveOutput) is written as the
// pieces come; commit() only checks that it all went.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void write(std::string_view bytes);
  void commit();  // fsync, then rename over `path`

 private:
  void fail(const std::string& why);
  std::filesystem::path path_;
  OutputTarget target_;
  std::filesystem::path tmp_;  // Replace: the temporary; else empty
  int fd_ = -1;
  StagingGuard staging_{tmp_};
};

}  // namespace adhuc
