#pragma once
// Writing a file so that a crash, a full disk or a killed process leaves the
// old file (or none) in place, never half of a new one.
#include <filesystem>
#include <string>
#include <string_view>

namespace adhuc {
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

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
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  StagingGuard staging_{tmp_};
};

}  // namespace adhuc
