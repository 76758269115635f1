// The columns a logged signal becomes in timeseries.csv and best_signals.csv: a scalar one column,
// a vector one per element. Each column has a key, the name code looks it up by
// ("plant.effluent[9]", stable whatever the plugin declares), and a label, the name the header
// shows ("plant.effluent[S_NH]" where the port names its elements, else the key).
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/plan.hpp"

namespace cicada::runtime {

struct SignalColumn {
  int offset = 0;     // into the signal vector
  std::string key;    // "plant.y", "plant.effluent[9]"
  std::string label;  // "plant.y", "plant.effluent[S_NH]"
  std::string unit;   // the element's unit where the port declares them, else the port's
};

std::vector<SignalColumn> SignalColumns(const Plan& plan, const std::vector<std::string>& signals);

// A header cell "label [unit]" ("t [d]", "plant.effluent[S_NH] [g N/m3]"): the unit is the text in
// the last " [...]", empty when none is declared. RFC 4180-quoted when it holds a comma or a quote.
std::string HeaderCell(const std::string& label, const std::string& unit);

}  // namespace cicada::runtime
