#include "cicada/runtime/method_files.hpp"

#include <cctype>

namespace cicada::runtime {

std::string MethodSlug(const std::string& name) {
  std::string slug;
  for (char c : name) slug += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  return slug;
}

std::string MethodTimeSeriesFile(const std::string& name) { return "timeseries_" + MethodSlug(name) + ".csv"; }

}  // namespace cicada::runtime
