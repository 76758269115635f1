#include <algorithm>
#include <cmath>

#include "cicada/runtime/report.hpp"

namespace cicada::runtime {

std::vector<size_t> ThinnedRows(const std::vector<std::vector<double>>& columns, size_t rows, size_t intervals) {
  std::vector<size_t> kept;
  if (intervals == 0 || rows <= 2 * intervals * std::max<size_t>(1, columns.size()) + 2) {
    for (size_t r = 0; r < rows; ++r) kept.push_back(r);
    return kept;
  }
  kept.push_back(0);
  for (size_t i = 0; i < intervals; ++i) {
    const size_t begin = rows * i / intervals, end = rows * (i + 1) / intervals;
    for (const auto& c : columns) {
      size_t lo = begin, hi = begin;
      for (size_t r = begin; r < end; ++r) {  // NaN never wins a comparison: a gap stays a gap
        if (c[r] < c[lo] || std::isnan(c[lo])) lo = r;
        if (c[r] > c[hi] || std::isnan(c[hi])) hi = r;
      }
      kept.push_back(lo), kept.push_back(hi);
    }
  }
  kept.push_back(rows - 1);
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  return kept;
}

}  // namespace cicada::runtime
