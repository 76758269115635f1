// Plays columns of a CSV file as signals: recorded data, an influent file, a measured input.
// The table is read once, at configure, so a bad file is an error before anything runs.
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/plugin.hpp>

#include "cicada/numerics/table.hpp"

namespace num = cicada::numerics;

class TableSource : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "table_source";

  static void Declare(cicada::Spec<TableSource>& s) {
    s.Summary("Columns of a CSV table against time: zero-order hold or linear interpolation, optionally repeated");
    s.Output("y", "n_columns").Doc("the chosen columns, in the order of 'columns'");
    s.String("file", &TableSource::file_, "")
        .Doc("CSV file: a header row of column names, then rows of numbers (relative to the working directory)");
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
    if (file_.empty()) throw std::invalid_argument("parameter 'file' is empty: name a CSV file");
    const num::NumericTable table = num::ReadNumericTable(file_);
    if (table.header.empty() || table.rows.empty())
      throw std::invalid_argument(file_ + ": no data rows");
    const std::string time = time_column_.empty() ? table.header.front() : time_column_;
    std::vector<std::string> cols = Names();
    if (cols.empty())
      for (auto& h : table.header)
        if (h != time) cols.push_back(h);
    if (static_cast<int>(cols.size()) != n_columns_)
      throw std::invalid_argument("parameters 'columns' and 'n_columns': " + std::to_string(cols.size()) +
                                  " column(s) chosen from " + file_ + ", but n_columns = " + std::to_string(n_columns_));
    player_ = std::make_unique<num::TablePlayer>(
        table, time, cols, interpolation_ == "zoh" ? num::Interpolation::kZeroOrderHold : num::Interpolation::kLinear,
        repeat_);
  }

  void DoOutput(double t, const double*, const double*, double* y) override { player_->Sample(t, y); }

 private:
  std::vector<std::string> Names() const {
    std::vector<std::string> out;
    std::stringstream in(columns_text_);
    std::string item;
    while (std::getline(in, item, ',')) {
      const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
      if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
    }
    return out;
  }

  std::string file_, time_column_, columns_text_, interpolation_;
  int n_columns_;
  bool repeat_;
  std::unique_ptr<num::TablePlayer> player_;
};

CICADA_PLUGIN("table_source", TableSource)
