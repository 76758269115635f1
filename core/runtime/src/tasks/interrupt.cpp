#include "cicada/runtime/interrupt.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace cicada::runtime {

namespace {

// Touched from the signal handler: lock-free atomics only.
std::atomic<int> g_signal{0};
std::atomic<int> g_child{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

// Staging folders to remove on a second signal: fixed buffers, since the handler may not allocate.
constexpr int kStopFolders = 8;
constexpr size_t kStopPathMax = 4096;
char g_folder[kStopFolders][kStopPathMax];
std::atomic<int> g_folder_state[kStopFolders];  // 0 free, 1 being written, 2 set
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots' states");

struct DirEntry64 {  // linux_dirent64, as getdents64 fills it
  uint64_t d_ino;
  int64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];
};

bool Dots(const char* n) { return n[0] == '.' && (n[1] == 0 || (n[1] == '.' && n[2] == 0)); }

// rm -rf with async-signal-safe system calls only (openat, getdents64, unlinkat); never follows a
// symlink (unlinkat removes the link). Passes repeat until a pass finds nothing, since removing
// entries while reading a directory may make the reading skip some.
void RemoveTree(int parent, const char* name, int depth) {
  if (::unlinkat(parent, name, 0) == 0 || depth > 32) return;
  const int fd = ::openat(parent, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  char buf[2048];
  for (bool found = true; found;) {
    found = false;
    ::lseek(fd, 0, SEEK_SET);
    for (long n; (n = ::syscall(SYS_getdents64, fd, buf, sizeof buf)) > 0;)
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const DirEntry64*>(buf + off);
        off += d->d_reclen;
        if (Dots(d->d_name)) continue;
        RemoveTree(fd, d->d_name, depth + 1);
        found = true;
      }
  }
  ::close(fd);
  ::unlinkat(parent, name, AT_REMOVEDIR);
}

void OnSignal(int sig) {
  // A second signal: the user (or a supervisor) insists, and a hook that never returns must not
  // keep the process alive. The registered staging folders go, then the process.
  if (g_signal.load() != 0) {
    for (int i = 0; i < kStopFolders; ++i)
      if (g_folder_state[i].load() == 2) RemoveTree(AT_FDCWD, g_folder[i], 0);
    _exit(128 + sig);
  }
  RequestStop(sig);
}

std::string SignalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(sig);
  }
}

}  // namespace

Interrupted::Interrupted(int signal) : std::runtime_error("interrupted by " + SignalName(signal)), signal_(signal) {}

bool StopRequested() { return g_signal.load(std::memory_order_relaxed) != 0; }

int StopSignal() { return g_signal.load(); }

void ThrowIfStopRequested() {
  if (const int sig = g_signal.load(std::memory_order_relaxed)) throw Interrupted(sig);
}

void RequestStop(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);  // the first signal decides the exit code
  if (const int child = g_child.load()) ::kill(-child, SIGTERM);  // its process group: a shell's children too
}

void ClearStopRequest() { g_signal.store(0); }

void SetStopChild(int pid) { g_child.store(pid); }

int RegisterStopFolder(const std::string& path) {
  if (path.empty() || path.size() >= kStopPathMax) return -1;
  for (int i = 0; i < kStopFolders; ++i) {
    int free = 0;
    if (!g_folder_state[i].compare_exchange_strong(free, 1)) continue;
    std::memcpy(g_folder[i], path.c_str(), path.size() + 1);
    g_folder_state[i].store(2);
    return i;
  }
  return -1;
}

void ReleaseStopFolder(int slot) {
  if (slot >= 0 && slot < kStopFolders) g_folder_state[slot].store(0);
}

void StopPoll::Check() {
  ThrowIfStopRequested();
  const auto now = std::chrono::steady_clock::now();
  const auto took = now - last_;
  last_ = now;
  if (took < std::chrono::milliseconds(1)) {
    if (chunk_ < (1L << 20)) chunk_ *= 2;
  } else if (took > std::chrono::milliseconds(4)) {  // at once down to ~2 ms: a slow step polls every step
    const double ratio = std::chrono::duration<double>(std::chrono::milliseconds(2)) / took;
    chunk_ = std::max(1L, static_cast<long>(chunk_ * ratio));
  }
}

void InstallStopHandlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = &OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // blocking calls go on; the polls notice the flag
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

}  // namespace cicada::runtime
