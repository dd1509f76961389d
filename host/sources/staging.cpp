// Staging paths removed when the process is interrupted (include/adhuc/files.hpp).
// The handler runs in a signal context: only async-signal-safe calls (openat,
// getdents64, unlinkat, close, signal, raise) over a fixed table of paths.
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <mutex>

#include "adhuc/files.hpp"

namespace adhuc {
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
// A slot's path is written while its flag is 0 (under the mutex), then the
// flag set to 1; the handler reads only slots whose flag is 1.
std::array<std::atomic<int>, kSlots> used{};
char paths[kSlots][kPathBytes];
std::mutex registering;

struct Dirent64 {
  ino64_t ino;
  off64_t off;
  unsigned short reclen;
  unsigned char type;
  char name[1];
};

bool dotOrDotDot(const char* n) { return n[0] == '.' && (!n[1] || (n[1] == '.' && !n[2])); }

// Removes `name` under the folder `at` (a file, or a folder and all it holds).
void removeAt(int at, const char* name, int depth) {
  if (::unlinkat(at, name, 0) == 0 || depth > 32) return;
  const int fd = ::openat(at, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[8192];
  // Entries removed while listing can shift the listing: list again until
  // a pass finds nothing (bounded).
  for (int pass = 0; pass < 64; ++pass) {
    bool found = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const Dirent64*>(buf + off);
        off += d->reclen;
        if (dotOrDotDot(d->name)) continue;
        found = true;
        if (d->type == DT_DIR)
          removeAt(fd, d->name, depth + 1);
        else
          ::unlinkat(fd, d->name, 0);
      }
    }
    if (!found) break;
  }
  ::close(fd);
  ::unlinkat(at, name, AT_REMOVEDIR);
}

extern "C" void onInterrupt(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (used[std::size_t(i)].load(std::memory_order_acquire) == 1) removeAt(AT_FDCWD, paths[i], 0);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

void removeStagingOnInterrupt() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = onInterrupt;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      // A signal the process was started ignoring (nohup) stays ignored.
      if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

StagingGuard::StagingGuard(const std::filesystem::path& path) {
  if (path.empty()) return;
  const std::string p = std::filesystem::absolute(path).string();
  if (p.size() >= kPathBytes) return;  // not registered: removed by its writer only
  std::lock_guard lock(registering);
  for (int i = 0; i < kSlots; ++i)
    if (used[std::size_t(i)].load() == 0) {
      std::memcpy(paths[i], p.c_str(), p.size() + 1);
      used[std::size_t(i)].store(1, std::memory_order_release);
      slot_ = i;
      return;
    }
}

StagingGuard::~StagingGuard() {
  if (slot_ < 0) return;
  std::lock_guard lock(registering);
  used[std::size_t(slot_)].store(0, std::memory_order_release);
}

}  // namespace adhuc
