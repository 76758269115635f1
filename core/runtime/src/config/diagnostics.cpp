#include "cicada/runtime/diagnostics.hpp"

#include <algorithm>

namespace cicada::runtime {

std::string Diagnostic::ToString() const {
  std::string s;
  if (!file.empty()) {
    s += file;
    if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
    s += ": ";
  }
  return s + message;
}

static std::string Join(const std::vector<Diagnostic>& ds) {
  std::string s;
  for (size_t i = 0; i < ds.size(); ++i) s += (i ? "\n" : "") + ds[i].ToString();
  return s;
}

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(Join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

ConfigError::ConfigError(const std::string& message)
    : std::runtime_error(message), diagnostics_{Diagnostic{"", 0, 0, message}} {}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string NearestHint(const std::string& name, const std::vector<std::string>& candidates) {
  if (candidates.empty()) return "";
  const std::string* best = nullptr;
  size_t best_d = SIZE_MAX;
  for (auto& c : candidates) {
    size_t d = EditDistance(name, c);
    if (d < best_d) best_d = d, best = &c;
  }
  if (best && best_d <= std::max<size_t>(2, name.size() / 3)) return " (did you mean '" + *best + "'?)";
  if (candidates.size() <= 8) {
    std::string s = " (known: ";
    for (size_t i = 0; i < candidates.size(); ++i) s += (i ? ", " : "") + candidates[i];
    return s + ")";
  }
  return "";
}

}  // namespace cicada::runtime
