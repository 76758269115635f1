#include "cicada/runtime/target_lock.hpp"

#include <cerrno>
#include <cstdlib>
#include <string>

#include <signal.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/filesystem/path.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_writing.hpp"

namespace cicada::runtime {

namespace {

bool Alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

// The pid a holder wrote into its lock file. It writes it just after taking the lock, so a
// reader that comes in between sees an empty file (or a dead run's pid) and looks again, briefly.
long HolderPid(int fd) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    char text[32] = {0};
    const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
    const long pid = n > 0 ? std::strtol(text, nullptr, 10) : 0;
    if (Alive(pid)) return pid;
    ::usleep(5000);
  }
  return 0;
}

[[noreturn]] void Held(const std::string& target, const std::string& lock, long pid) {
  const std::string who = pid <= 0 ? std::string("another run")
                                   : pid == ::getpid() ? "another run in this process (pid " + std::to_string(pid) + ")"
                                                       : "another run (pid " + std::to_string(pid) + ")";
  throw ConfigError("refusing to write results to " + target + ": " + who + " is writing there now (it holds " + lock +
                    "); wait for it to end, or give --out another folder");
}

// Does fd still name the file at path? Not when its last holder removed it after we opened it.
bool StillThere(int fd, const std::string& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

}  // namespace

std::string TargetLock::PathFor(const std::string& target) {
  const boost::filesystem::path t(target);
  return (t.parent_path() / ("." + t.filename().string() + ".lock")).string();
}

TargetLock::TargetLock(const std::string& target) : path_(PathFor(target)) {
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw RunError("cannot make the lock file " + path_ + ": " + FileErrorText(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const long pid = err == EWOULDBLOCK ? HolderPid(fd_) : 0;
      ::close(fd_);
      fd_ = -1;
      if (err == EWOULDBLOCK) Held(target, path_, pid);
      if (err == ENOLCK || err == EOPNOTSUPP || err == EINVAL) {  // a file system without locks: unlocked, as before
        ::unlink(path_.c_str());
        return;
      }
      throw RunError("cannot lock " + path_ + ": " + FileErrorText(err));
    }
    if (StillThere(fd_, path_)) break;
    ::close(fd_);  // removed by the run that held it: take the new one
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    ::unlink(path_.c_str());
    ::close(fd_);
    throw RunError("cannot write the lock file " + path_ + ": " + FileErrorText(err));
  }
}

TargetLock::~TargetLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding it: a run that opened it meanwhile sees it gone
  ::close(fd_);
}

}  // namespace cicada::runtime
