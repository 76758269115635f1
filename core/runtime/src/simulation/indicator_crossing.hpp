// Private: when an event indicator has changed sign (block.h: from > 0 to <= 0, or from < 0 to
// >= 0), the rule every integrator with events applies, between the ends of a step and across a
// restart at new inputs.
#pragma once
#include <vector>

namespace cicada::runtime {

inline bool Crossed(double before, double after) { return (before > 0 && after <= 0) || (before < 0 && after >= 0); }

// roots[i] = +1 where indicator i rose through 0, -1 where it fell, 0 elsewhere; true if any.
inline bool Crossings(const std::vector<double>& before, const std::vector<double>& after, std::vector<int>& roots) {
  bool any = false;
  for (size_t i = 0; i < before.size(); ++i) {
    roots[i] = Crossed(before[i], after[i]) ? (after[i] > before[i] ? 1 : -1) : 0;
    any = any || roots[i] != 0;
  }
  return any;
}

}  // namespace cicada::runtime
