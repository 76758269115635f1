#pragma once
// Keeping the FMU cache from growing without end. An entry (<root>/<sha256>/) in use holds a
// shared lock on its `.in-use` file for as long as the FMU is open (a CacheLease); eviction
// removes only what it can lock exclusively, so an FMU in use is never pulled from under a run,
// whatever its age. Removed: temporary folders of extractions that died (older than an hour) and
// entries no process has opened for 30 days. Nothing that is not cicada's is touched.
#include <chrono>
#include <filesystem>
#include <vector>

namespace cicada::fmi {

// A shared lock on one cache entry, released when the lease is destroyed (move-only).
class CacheLease {
 public:
  CacheLease() = default;
  explicit CacheLease(int fd) : fd_(fd) {}
  CacheLease(CacheLease&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  CacheLease& operator=(CacheLease&& o) noexcept;
  CacheLease(const CacheLease&) = delete;
  CacheLease& operator=(const CacheLease&) = delete;
  ~CacheLease();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// Takes the shared lock on `entry` and marks it used now (its folder's time is its last use).
// Returns a lease that is not held if the entry vanished (evicted meanwhile): unpack it again.
CacheLease LeaseEntry(const std::filesystem::path& entry);

struct CachePolicy {
  std::chrono::seconds stale_temporary{3600};             // an extraction takes seconds, not an hour
  std::chrono::seconds unused_entry{30 * 24 * 3600};      // not opened for 30 days
};

// Removes from `root` what the policy says is stale and no process holds; returns what it removed.
// Errors are skipped (it is a cache: what cannot be removed now is tried the next time).
std::vector<std::filesystem::path> EvictStale(const std::filesystem::path& root, const CachePolicy& policy = {});

}  // namespace cicada::fmi
