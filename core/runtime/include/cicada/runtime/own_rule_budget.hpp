// An optimizer that ends by its own rule (PSO's or GA's generations, a stall rule) before
// task.max_evaluations: the one check behind a tune's note and a compare's equal budgets.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

// `ran` evaluations of a `budget` (0: none set): what the optimizer's report gives as its
// stop_reason ("generations", "stall", ...; "" when it gives none).
struct OwnRuleStop {
  long ran = 0, budget = 0;
  std::string reason;
  bool stall() const { return reason == "stall"; }
  std::string reason_in_brackets() const { return reason.empty() ? "" : " (" + reason + ")"; }
};

// The stop, when the optimizer ended before the budget; nothing when it used all of it.
std::optional<OwnRuleStop> StoppedByOwnRule(long ran, long budget, const Json& report);

// The same, found before running: the optimizer asked and told on a made-up fitness that improves
// at every evaluation (so no stall rule fires and nothing is simulated), up to the budget. Budgets
// above kOwnRuleDryRunLimit are not looked at (nothing is returned): the dry run would cost seconds.
inline constexpr long kOwnRuleDryRunLimit = 2000000;
std::optional<OwnRuleStop> OwnRuleStopBeforeRunning(const OptimizerFactory& optimizer, const Json& params,
                                                    const SearchSpace& space, long budget);

}  // namespace cicada::runtime
