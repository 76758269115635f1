#include "cicada/runtime/time_series.hpp"

#include <cstdio>

namespace cicada::runtime {

TimeSeries::TimeSeries(const Plan& plan, const std::vector<std::string>& signals) {
  for (auto& n : signals) {
    const SignalRef& r = plan.signals.at(n);
    for (int i = 0; i < r.size; ++i) {
      offsets_.push_back(r.offset + i);
      columns_.push_back(r.size == 1 ? n : n + "[" + std::to_string(i) + "]");
      units_.push_back(r.unit);
    }
  }
  t_.reserve(plan.steps + 1);
  data_.reserve((plan.steps + 1) * offsets_.size());
}

void TimeSeries::OnStep(long, double t, const double* s) {
  t_.push_back(t);
  for (int o : offsets_) data_.push_back(s[o]);
}

namespace {
// RFC 4180: a header cell with a comma or a quote is quoted, quotes doubled.
std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

std::string TimeSeries::ToCsv() const {
  std::string out = "t [s]";
  for (size_t c = 0; c < columns_.size(); ++c) out += "," + CsvCell(columns_[c] + " [" + units_[c] + "]");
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
    if (columns_[c] == name) {
      for (size_t r = 0; r < t_.size(); ++r) v.push_back(data_[r * offsets_.size() + c]);
      return v;
    }
  if (name == "t") return t_;
  return v;
}

}  // namespace cicada::runtime
