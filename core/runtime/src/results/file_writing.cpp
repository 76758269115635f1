#include "cicada/runtime/file_writing.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

std::string FileErrorText(int errnum) {
  switch (errnum) {
    case ENOSPC: return "the disk is full (ENOSPC)";
    case EDQUOT: return "the disk quota is used up (EDQUOT)";
    case EROFS: return "the file system is read-only (EROFS)";
    case EACCES: return "permission denied (EACCES)";
    case EPERM: return "not permitted (EPERM)";
    case ENAMETOOLONG: return "the name is too long for the file system (ENAMETOOLONG)";
    case ENOENT: return "a folder on the way does not exist (ENOENT)";
    case EIO: return "an input/output error of the disk (EIO)";
    default: return std::string(std::strerror(errnum)) + " (errno " + std::to_string(errnum) + ")";
  }
}

void WriteNewFile(const std::string& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  int err = fd < 0 ? errno : 0;
  for (size_t at = 0; !err && at < content.size();) {
    const ssize_t n = ::write(fd, content.data() + at, content.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) err = n < 0 ? errno : EIO;
    else at += static_cast<size_t>(n);
  }
  if (fd >= 0 && ::close(fd) != 0 && !err) err = errno;  // NFS and quotas report late, at close
  if (!err) return;
  if (fd >= 0) ::unlink(path.c_str());
  throw RunError("cannot write " + path + ": " + FileErrorText(err));
}

}  // namespace cicada::runtime
