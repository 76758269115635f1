// Eviction from the FMU cache with flock(2): readers hold LOCK_SH on <entry>/.in-use, the evictor
// takes LOCK_EX | LOCK_NB, renames the entry out of the way while it holds the lock (so a reader
// arriving later finds no entry and unpacks afresh), then deletes it.
#include "cicada/fmi/cache_eviction.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <string>
#include <system_error>

namespace fs = std::filesystem;

namespace cicada::fmi {
namespace {

constexpr const char* kInUse = ".in-use";

// An entry's folder name: 64 lower-case hex digits (a SHA-256). Anything else is not ours.
bool IsEntryName(const std::string& name) {
  if (name.size() != 64) return false;
  for (char c : name)
    if (!std::isxdigit(static_cast<unsigned char>(c)) || std::isupper(static_cast<unsigned char>(c))) return false;
  return true;
}

bool IsTemporaryName(const std::string& name) {
  return name.rfind(".tmp-", 0) == 0 || name.rfind(".evict-", 0) == 0;
}

bool OlderThan(const fs::path& p, std::chrono::seconds age) {
  std::error_code ec;
  const fs::file_time_type t = fs::last_write_time(p, ec);
  return !ec && fs::file_time_type::clock::now() - t > age;
}

// Locks an old entry exclusively if no process holds it, and moves it aside; true if moved.
bool TakeEntry(const fs::path& entry, const fs::path& aside) {
  const int fd = ::open((entry / kInUse).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  bool moved = false;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
    std::error_code ec;
    fs::rename(entry, aside, ec);
    moved = !ec;
  }
  ::close(fd);
  return moved;
}

}  // namespace

CacheLease& CacheLease::operator=(CacheLease&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

CacheLease::~CacheLease() {
  if (fd_ >= 0) ::close(fd_);
}

CacheLease LeaseEntry(const fs::path& entry) {
  const int fd = ::open((entry / kInUse).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return CacheLease();
  CacheLease lease(fd);
  if (::flock(fd, LOCK_SH) != 0) return CacheLease();
  // Under the lock: an evictor that moved the entry before we locked leaves no description here.
  std::error_code ec;
  if (!fs::exists(entry / "modelDescription.xml", ec)) return CacheLease();
  fs::last_write_time(entry, fs::file_time_type::clock::now(), ec);  // the entry's last use
  return lease;
}

std::vector<fs::path> EvictStale(const fs::path& root, const CachePolicy& policy) {
  std::vector<fs::path> removed;
  std::error_code ec;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    const std::string name = p.filename().string();
    if (!it->is_directory(ec) || it->is_symlink(ec)) continue;
    if (IsTemporaryName(name) && OlderThan(p, policy.stale_temporary)) {
      std::error_code rm;
      if (fs::remove_all(p, rm) != static_cast<std::uintmax_t>(-1) && !rm) removed.push_back(p);
      continue;
    }
    if (!IsEntryName(name) || !OlderThan(p, policy.unused_entry)) continue;
    const fs::path aside = root / (".evict-" + name.substr(0, 16) + "-" + std::to_string(::getpid()));
    if (!TakeEntry(p, aside)) continue;
    std::error_code rm;
    fs::remove_all(aside, rm);  // a failure leaves an .evict- folder, removed on a later pass
    removed.push_back(p);
  }
  return removed;
}

}  // namespace cicada::fmi
