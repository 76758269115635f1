// A run's claim on its --out target while it owns it (docs/experiments.md, "Results"): an
// exclusive flock on `.<name>.lock` beside the target, holding the owner's pid. A second run into
// the same target, in another process or another thread of this one (a flock belongs to an open
// file description, and each TargetLock opens its own), is refused naming that pid. The kernel
// drops the lock of a process that dies, so a killed run never blocks the next one. On a file
// system without locks (flock fails with ENOLCK or EOPNOTSUPP) the run goes on unlocked.
#pragma once

#include <string>

namespace cicada::runtime {

class TargetLock {
 public:
  // target: resolved (ResolveTarget). Throws ConfigError when another run holds the target,
  // RunError when the lock file cannot be made.
  explicit TargetLock(const std::string& target);
  ~TargetLock();  // removes the lock file, then lets go
  TargetLock(const TargetLock&) = delete;
  TargetLock& operator=(const TargetLock&) = delete;

  static std::string PathFor(const std::string& target);  // P/.N.lock for target P/N

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace cicada::runtime
