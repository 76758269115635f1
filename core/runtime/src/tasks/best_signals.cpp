#include "tasks/best_signals.hpp"

#include <cstdio>

#include "cicada/runtime/signal_columns.hpp"

namespace cicada::runtime {

BestSignals::BestSignals(const Plan& plan) {
  for (SignalColumn& c : SignalColumns(plan, plan.logged)) {
    offsets_.push_back(c.offset);
    columns_.push_back(std::move(c.label));
  }
}

void BestSignals::Take(const GraphInstance& g, std::vector<double>& out) const {
  const std::vector<double>& s = g.signals();
  out.resize(offsets_.size());
  for (size_t c = 0; c < offsets_.size(); ++c) out[c] = s[offsets_[c]];
}

std::string BestSignals::ToCsv(const std::vector<Improvement>& rows) const {
  std::string csv = "evaluations,best_fitness";
  for (const std::string& c : columns_) csv += "," + c;
  csv += "\n";
  char buf[40];
  for (const Improvement& row : rows) {
    std::snprintf(buf, sizeof buf, "%ld,%.17g", row.evaluations, row.best_fitness);
    csv += buf;
    for (double v : row.values) {
      std::snprintf(buf, sizeof buf, ",%.17g", v);
      csv += buf;
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace cicada::runtime
