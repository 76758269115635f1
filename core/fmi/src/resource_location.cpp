#include <cctype>
#include <cstdio>

#include "backend.hpp"

namespace cicada::fmi {

std::string ResourcesPath(const Fmu& fmu) {
  std::string p = (fmu.folder() / "resources").string();
  return p + "/";
}

// RFC 3986: keep unreserved characters and '/', percent-encode the rest.
std::string FileUri(const std::string& path) {
  std::string out = "file://";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace cicada::fmi
