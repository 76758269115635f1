// Records chosen signals at every major step and writes them as CSV with a header row that
// carries units: "t [s],plant.y [m],...", t in the graph's time unit (Plan::time_unit). Vector
// signals get one column per element: name[i], or name[ELEMENT] where the port names its elements
// (signal_columns.hpp).
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/graph_instance.hpp"

namespace cicada::runtime {

class TimeSeries : public StepObserver {
 public:
  TimeSeries(const Plan& plan, const std::vector<std::string>& signals);
  void OnStep(long k, double t, const double* s) override;
  std::string ToCsv() const;
  // Column keys ("plant.y", "plant.effluent[9]"), the labels the header shows, their units.
  const std::vector<std::string>& columns() const { return columns_; }
  const std::vector<std::string>& labels() const { return labels_; }
  const std::vector<std::string>& units() const { return units_; }
  const std::string& time_unit() const { return time_unit_; }
  size_t rows() const { return t_.size(); }
  // Column values by key or label (header name without unit, e.g. "plant.y"), for tests and plots.
  std::vector<double> Column(const std::string& name) const;

 private:
  std::string time_unit_;
  std::vector<int> offsets_;
  std::vector<std::string> columns_, labels_, units_;
  std::vector<double> t_, data_;
};

}  // namespace cicada::runtime
