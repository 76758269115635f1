// Plays columns of a CSV file as signals: recorded data, an influent file, a measured input.
// The table is read once, at configure, so a bad file is an error before anything runs.
#include <memory>
#include <string>

#include <cicada/plugin.hpp>

#include "cicada/numerics/io/table.hpp"

namespace num = cicada::numerics;

class TableSource : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "table_source";

  static void Declare(cicada::Spec<TableSource>& s) {
    s.Summary("Columns of a CSV table against time: zero-order hold or linear interpolation, optionally repeated");
    s.Output("y", "n_columns").Doc("the chosen columns, in the order of 'columns'");
    s.String("file", &TableSource::file_, "")
        .File()
        .Doc("CSV file: a header row of column names, then rows of numbers (relative to the config's folder)");
    s.String("time_column", &TableSource::time_column_, "")
        .Doc("name of the time column, in the simulation's time unit; empty = the first column");
    s.String("columns", &TableSource::columns_text_, "")
        .Doc("comma-separated column names played on y; empty = every column except the time");
    s.Integer("n_columns", &TableSource::n_columns_, 1).Bounds(1, 100000).Structural()
        .Doc("size of y: the number of columns played");
    s.String("interpolation", &TableSource::interpolation_, "linear").Choices({"linear", "zoh"})
        .Doc("linear: between rows; zoh: a row holds until the next one");
    s.Boolean("repeat", &TableSource::repeat_, false)
        .Doc("start again after the table: period = time span + the last interval; false holds the last row");
    s.SampleTime(0.0);
  }

  void DoConfigure() override {
    const num::TableColumns t = num::ReadTableColumns(file_, time_column_, columns_text_, n_columns_, "n_columns");
    player_ = std::make_unique<num::TablePlayer>(
        t.table, t.time, t.columns,
        interpolation_ == "zoh" ? num::Interpolation::kZeroOrderHold : num::Interpolation::kLinear, repeat_);
  }

  void DoOutput(double t, const double*, const double*, double* y) override { player_->Sample(t, y); }

 private:
  std::string file_, time_column_, columns_text_, interpolation_;
  int n_columns_;
  bool repeat_;
  std::unique_ptr<num::TablePlayer> player_;
};

CICADA_PLUGIN("table_source", TableSource)
