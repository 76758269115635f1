// Private: a plan's tunables as the optimizer's search space, and a point of it as named values.
#pragma once

#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

// The search space of the plan's tunables: bounds, integrality and group per tunable.
SearchSpace MakeSearchSpace(const Plan& plan);

// Tunable name -> value (x[i] for tunables[i]), in tunable order; by group: group name -> such an
// object, groups in order of first appearance. Linear in the tunables (ordered_json's operator[]
// searches the keys, so inserting one by one is quadratic: 3.4 s of CPU at 40,000 tunables).
Json TunableValues(const Plan& plan, const std::vector<double>& x);
Json TunableValuesByGroup(const Plan& plan, const std::vector<double>& x);

}  // namespace cicada::runtime
