// best_signals.csv: at each batch that improved the best, the final-step value of every
// simulation.log signal of that best candidate, taken from the worker's signal buffer right after
// the candidate was scored (no second flight).
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

class BestSignals {
 public:
  // The columns: plan.logged, a vector signal one column per element, labelled as timeseries.csv
  // labels them ("name[i]" or "name[ELEMENT]") but without units.
  explicit BestSignals(const Plan& plan);
  // The values of those columns as g's last Run left them.
  void Take(const GraphInstance& g, std::vector<double>& out) const;
  // "evaluations,best_fitness,<columns>", one row per improvement, every double exact (%.17g).
  std::string ToCsv(const std::vector<Improvement>& rows) const;

 private:
  std::vector<int> offsets_;
  std::vector<std::string> columns_;
};

}  // namespace cicada::runtime
