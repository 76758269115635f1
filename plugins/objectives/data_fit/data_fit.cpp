// Fit to recorded data, thesis eq. (23), as an objective block: input y (a plant's measured
// signals), data read from a CSV at configure. At every major step whose time equals a data row's
// time stamp (within time_tolerance) it adds sum_i w_i (d_i - y_i)^2; output J is that sum over
// the matched rows divided by the number of values compared (rows x signals). A tune minimises
// it with objective {"signal": "<block>.J"}. docs/data-fit.md.
#include <algorithm>
#include <cmath>
#include <memory>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/plugin.hpp>

#include "cicada/numerics/io/table.hpp"
#include "shared_fit_data.hpp"

namespace num = cicada::numerics;

class DataFit : public cicada::Objective {
 public:
  static constexpr const char* kName = "data_fit";

  static void Declare(cicada::Spec<DataFit>& s) {
    s.Summary("Mean squared error between an input and columns of a CSV, at the data's time stamps (eq. 23)");
    s.Input("y", "n_signals").Doc("the simulated signals, in the order of 'columns'");
    s.Output("J").DependsOn({"y"}).Doc("sum_k sum_i w_i (d_ki - y_ki)^2 / (matched rows x n_signals); 0 before any match");
    s.Output("matched").DependsOn({"y"}).Doc("number of data rows matched so far");
    s.String("file", &DataFit::file_, "").File()
        .Doc("CSV: a header row of column names, then rows of numbers (relative to the config's folder)");
    s.String("time_column", &DataFit::time_column_, "").Doc("name of the time column; empty = the first column");
    s.String("columns", &DataFit::columns_text_, "")
        .Doc("comma-separated data column names compared with y[0], y[1], ...; empty = every column except the time");
    s.Integer("n_signals", &DataFit::n_signals_, 1).Bounds(1, 100000).Structural()
        .Doc("size of y: the number of columns compared");
    s.String("normalisation", &DataFit::normalisation_, "none").Choices({"none", "weights", "range", "variance"})
        .Doc("w_i: none = 1; weights = the 'weights' vector; range = 1/(max-min)^2 and variance = 1/var "
             "of data column i over all its rows");
    s.RealVector("weights", &DataFit::weights_, "n_signals", 1.0).Bounds(0, 1e300)
        .Doc("per-signal weights, used with normalisation = weights");
    s.Real("time_tolerance", &DataFit::tolerance_, 1e-9).Bounds(0, 1e300)
        .Doc("a major step at t matches a data row when |t - t_row| <= this (time unit of the simulation)");
    s.Real("sample_time", &DataFit::sample_time_, 1.0).Bounds(1e-300, 1e300)
        .Doc("period at which the block looks for a matching row: the simulation's dt (or a multiple of it)");
    s.SampleTime("sample_time");
  }

  void DoConfigure() override {
    shared_ = SharedFitData(FitDataKey(file_, time_column_, columns_text_, n_signals_), [&] {
      const num::TableColumns t = num::ReadTableColumns(file_, time_column_, columns_text_, n_signals_, "n_signals");
      // The player checks what we need too: the columns exist, the time increases (file, row, column).
      num::TablePlayer(t.table, t.time, t.columns, num::Interpolation::kZeroOrderHold, false);
      FitData d;
      const int tc = t.table.Find(t.time);
      std::vector<int> ci;
      for (auto& c : t.columns) ci.push_back(t.table.Find(c));
      for (auto& row : t.table.rows) {
        d.time.push_back(row[tc]);
        for (int c : ci) d.data.push_back(row[c]);
      }
      d.lines = t.table.lines;
      d.columns = t.columns;
      return d;
    });
    w_ = Weights(shared_->columns);
    grid_checked_ = false;
  }

  void DoInit(double t0, double*) override {
    if (!grid_checked_) WarnOffGrid(t0);
    grid_checked_ = true;
    DoReset();
  }
  void DoReset() override {
    next_ = 0;
    sum_ = 0;
    rows_ = 0;
  }

  void DoOutput(double t, const double*, const double* u, double* y) override {
    size_t next = next_;
    double sum = sum_;
    long rows = rows_;
    Match(t, u, &next, &sum, &rows);
    y[0] = rows ? sum / (static_cast<double>(rows) * n_signals_) : 0.0;
    y[1] = static_cast<double>(rows);
  }
  void DoUpdate(double t, const double* u) override { Match(t, u, &next_, &sum_, &rows_); }

 private:
  // Skips rows before t, and adds row k's weighted squared error when t matches its time stamp.
  void Match(double t, const double* u, size_t* next, double* sum, long* rows) const {
    while (*next < shared_->time.size() && shared_->time[*next] < t - tolerance_) ++*next;
    if (*next >= shared_->time.size() || std::fabs(shared_->time[*next] - t) > tolerance_) return;
    const double* d = shared_->data.data() + *next * n_signals_;
    for (int i = 0; i < n_signals_; ++i) *sum += w_[i] * (d[i] - u[i]) * (d[i] - u[i]);
    ++*rows;
    ++*next;
  }

  // Rows no sample hit t0 + k * sample_time reaches are never compared: when that is most of them,
  // the data's time unit is likely not the simulation's (minutes against days, say). Said once per
  // instance, at its first init, when t0 is known.
  void WarnOffGrid(double t0) const {
    size_t on_grid = 0;
    for (double tk : shared_->time) {
      const double k = std::round((tk - t0) / sample_time_);
      on_grid += k >= 0 && std::fabs(t0 + k * sample_time_ - tk) <= tolerance_;
    }
    if (shared_->time.empty() || 2 * on_grid >= shared_->time.size()) return;
    Log(CICADA_LOG_WARNING,
        "only " + std::to_string(on_grid) + " of " + std::to_string(shared_->time.size()) + " rows of " + file_ +
            " have a time on this block's sample grid (t0 + k * sample_time, t0 = " + Number(t0) +
            ", sample_time = " + Number(sample_time_) + ", both in the simulation's time unit; data times " +
            Number(shared_->time.front()) + " to " + Number(shared_->time.back()) +
            " in the file's): the others are never compared. "
            "Are the data's times in another unit than the simulation's?");
  }

  static std::string Number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", v);
    return text;
  }

  // A column that (nearly) holds one value, or whose spread does not fit a double, cannot be
  // normalised: its weight would be ~1e27 or exactly 0, silently. Refused by name.
  void CheckScalable(const std::string& col, size_t i, double lo, double hi) const {
    const size_t n = shared_->time.size();
    size_t biggest = 0;
    for (size_t k = 0; k < n; ++k)
      if (std::fabs(shared_->data[k * n_signals_ + i]) > std::fabs(shared_->data[biggest * n_signals_ + i])) biggest = k;
    const double big = std::fabs(shared_->data[biggest * n_signals_ + i]);
    const std::string what = "normalisation = " + normalisation_ + ": column '" + col + "' of " + file_;
    if (big > kLargestScalable)
      throw std::invalid_argument(what + " holds " + Number(shared_->data[biggest * n_signals_ + i]) + " (line " +
                                  std::to_string(shared_->lines[biggest]) + "): beyond 1e150 its square leaves the double "
                                  "range and the column's weight becomes 0; rescale the column (a physical "
                                  "quantity in sensible units never reaches that), or use weights");
    if (!(hi - lo > kRelativeSpread * big))
      throw std::invalid_argument(what + (hi == lo ? " is constant (" + Number(lo) + ")"
                                                   : " varies by " + Number(hi - lo) + ", less than 1e-9 of its "
                                                     "magnitude " + Number(big)) +
                                  ", so it cannot be normalised (use weights)");
  }

  std::vector<double> Weights(const std::vector<std::string>& cols) const {
    std::vector<double> w(n_signals_, 1.0);
    if (normalisation_ == "weights") return weights_;
    if (normalisation_ == "none") return w;
    const size_t n = shared_->time.size();
    for (int i = 0; i < n_signals_; ++i) {
      double lo = shared_->data[i], hi = shared_->data[i], mean = 0, var = 0;
      for (size_t k = 0; k < n; ++k) {
        const double v = shared_->data[k * n_signals_ + i];
        lo = std::min(lo, v), hi = std::max(hi, v), mean += v / n;
      }
      for (size_t k = 0; k < n; ++k) {
        const double e = shared_->data[k * n_signals_ + i] - mean;
        var += e * e / n;
      }
      CheckScalable(cols[i], static_cast<size_t>(i), lo, hi);
      const double scale = normalisation_ == "range" ? (hi - lo) * (hi - lo) : var;
      w[i] = 1.0 / scale;
    }
    return w;
  }

  static constexpr double kLargestScalable = 1e150;  // its square, 1e300, still a double
  static constexpr double kRelativeSpread = 1e-9;    // the digits a data file holds, about

  bool grid_checked_ = false;
  std::string file_, time_column_, columns_text_, normalisation_;
  int n_signals_ = 1;
  std::vector<double> weights_, w_;
  double tolerance_ = 1e-9, sample_time_ = 1.0;
  std::shared_ptr<const FitData> shared_;  // the file's rows, shared with the other workers
  size_t next_ = 0;                  // first row not yet passed
  double sum_ = 0;
  long rows_ = 0;
};

CICADA_PLUGIN("data_fit", DataFit)
