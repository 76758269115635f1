#include "cicada/runtime/signal_columns.hpp"

namespace cicada::runtime {

std::vector<SignalColumn> SignalColumns(const Plan& plan, const std::vector<std::string>& signals) {
  std::vector<SignalColumn> cols;
  for (const std::string& n : signals) {
    const SignalRef& r = plan.signals.at(n);
    for (int i = 0; i < r.size; ++i) {
      SignalColumn c;
      c.offset = r.offset + i;
      c.key = r.size == 1 ? n : n + "[" + std::to_string(i) + "]";
      const bool named = !r.elements.empty() && r.size > 1;  // a scalar keeps its port name
      c.label = named ? n + "[" + r.elements[i] + "]" : c.key;
      c.unit = !r.element_units.empty() ? r.element_units[i] : r.unit;
      cols.push_back(std::move(c));
    }
  }
  return cols;
}

std::string HeaderCell(const std::string& label, const std::string& unit) {
  const std::string s = label + " [" + unit + "]";
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace cicada::runtime
