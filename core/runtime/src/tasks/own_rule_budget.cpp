#include "cicada/runtime/own_rule_budget.hpp"

#include <algorithm>
#include <cmath>

namespace cicada::runtime {

namespace {

// Scores the i-th evaluation -exp(700 i / n): strictly improving by a factor exp(700 / n) per
// evaluation, so that any stall rule relative to max(1, |best|) sees progress, and finite up to n.
class ImprovingScorer : public BatchScorer {
 public:
  explicit ImprovingScorer(long n) : rate_(700.0 / static_cast<double>(std::max<long>(n, 1))) {}
  void Score(CandidateBatch& b, int begin, int end) override {
    for (int i = begin; i < end; ++i) {
      b.f[i] = -std::exp(rate_ * static_cast<double>(++scored_));
      b.st[i] = CICADA_EVAL_COMPLETE;
    }
  }

 private:
  double rate_;
  long scored_ = 0;
};

}  // namespace

std::optional<OwnRuleStop> StoppedByOwnRule(long ran, long budget, const Json& report) {
  if (budget <= 0 || ran >= budget) return std::nullopt;
  OwnRuleStop s{ran, budget, ""};
  if (report.is_object() && report.contains("stop_reason") && report["stop_reason"].is_string())
    s.reason = report["stop_reason"].get<std::string>();
  return s;
}

std::optional<OwnRuleStop> OwnRuleStopBeforeRunning(const OptimizerFactory& optimizer, const Json& params,
                                                    const SearchSpace& space, long budget) {
  if (budget <= 0 || budget > kOwnRuleDryRunLimit) return std::nullopt;
  ImprovingScorer scorer(budget);
  DriverOptions d;
  d.max_evaluations = budget;
  d.progress = false;
  const DriverResult r = RunOptimizer(optimizer, params, space, scorer, d);
  return StoppedByOwnRule(r.evaluations, budget, r.report);
}

}  // namespace cicada::runtime
