#include "cicada/runtime/time_series.hpp"

#include <cstdio>

#include "cicada/runtime/signal_columns.hpp"

namespace cicada::runtime {

TimeSeries::TimeSeries(const Plan& plan, const std::vector<std::string>& signals) : time_unit_(plan.time_unit) {
  for (SignalColumn& c : SignalColumns(plan, signals)) {
    offsets_.push_back(c.offset);
    columns_.push_back(std::move(c.key));
    labels_.push_back(std::move(c.label));
    units_.push_back(std::move(c.unit));
  }
  t_.reserve(plan.steps + 1);
  data_.reserve((plan.steps + 1) * offsets_.size());
}

void TimeSeries::OnStep(long, double t, const double* s) {
  t_.push_back(t);
  for (int o : offsets_) data_.push_back(s[o]);
}

std::string TimeSeries::ToCsv() const {
  std::string out = HeaderCell("t", time_unit_);
  for (size_t c = 0; c < columns_.size(); ++c) out += "," + HeaderCell(labels_[c], units_[c]);
  out += "\n";
  char buf[32];
  const size_t nc = offsets_.size();
  for (size_t r = 0; r < t_.size(); ++r) {
    std::snprintf(buf, sizeof buf, "%.10g", t_[r]);
    out += buf;
    for (size_t c = 0; c < nc; ++c) {
      std::snprintf(buf, sizeof buf, ",%.12g", data_[r * nc + c]);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

std::vector<double> TimeSeries::Column(const std::string& name) const {
  std::vector<double> v;
  for (size_t c = 0; c < columns_.size(); ++c)
    if (columns_[c] == name || labels_[c] == name) {
      for (size_t r = 0; r < t_.size(); ++r) v.push_back(data_[r * offsets_.size() + c]);
      return v;
    }
  if (name == "t") return t_;
  return v;
}

}  // namespace cicada::runtime
