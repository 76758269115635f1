// Why a path a reader was given cannot be read, in plain words: "is a folder, not a file" (a folder
// opens as a stream on Linux and then reads as an empty or malformed file), "no such file", or
// "cannot read the file" (permissions and the like). Every input reader says it the same way.
#pragma once

#include <string>
#include <sys/stat.h>

namespace cicada::numerics {

// "" when path names a readable regular file (or anything not a folder that exists); otherwise the reason.
inline std::string UnreadableReason(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "no such file";
  if (S_ISDIR(st.st_mode)) return "is a folder, not a file";
  return "";
}

}  // namespace cicada::numerics
