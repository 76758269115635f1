#include "resource_path.hpp"

#include <cstdlib>

namespace cicada::fmi_export {

namespace {
std::string PercentDecoded(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      const std::string hex = s.substr(i + 1, 2);
      char* end = nullptr;
      const long v = std::strtol(hex.c_str(), &end, 16);
      if (end == hex.c_str() + 2) {
        out += static_cast<char>(v);
        i += 2;
        continue;
      }
    }
    out += s[i];
  }
  return out;
}
}  // namespace

std::string ResourcePath(const std::string& uri) {
  if (uri.rfind("file:", 0) != 0) return "";
  std::string rest = uri.substr(5);
  if (rest.rfind("//", 0) == 0) {  // an authority: empty or localhost
    rest = rest.substr(2);
    if (rest.rfind("localhost", 0) == 0) rest = rest.substr(9);
    if (rest.empty() || rest[0] != '/') return "";
  }
  if (rest.empty() || rest[0] != '/') return "";
  std::string path = PercentDecoded(rest);
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace cicada::fmi_export
