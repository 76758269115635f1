// A numeric CSV table (a header row of column names, then rows of numbers) and a player that
// reads chosen columns at any time by zero-order hold or linear interpolation, optionally repeated.
// It lives here rather than in the runtime so that plugins (which may link only the SDK and this
// library) can read data files; errors name the file, the row (the file's line number) and the
// column.
#pragma once

#include <string>
#include <vector>

namespace cicada::numerics {

struct NumericTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<int> lines;                  // file line of each row (1-based)
  std::vector<std::vector<double>> rows;   // rows[i][c]

  // Index of a column by name, or -1.
  int Find(const std::string& name) const;
};

// Splits one CSV line into its cells; a quoted cell (RFC 4180, quotes doubled inside) may hold
// commas, and '\r' is dropped. The runtime's reader (core/runtime csv.cpp) uses it too.
std::vector<std::string> SplitCsvLine(const std::string& line);

// Reads a comma-separated file: blank lines and lines starting with '#' are skipped, a quoted
// cell may hold commas. Throws std::invalid_argument "PATH:LINE: column C ('name'): ..." for a
// row of the wrong length or a cell that is not a number, "PATH: ..." for an unreadable or
// empty file.
NumericTable ReadNumericTable(const std::string& path);

// A comma-separated list of names ("a, b,c"): blanks around each trimmed, empty items dropped.
std::vector<std::string> SplitNameList(const std::string& text);

// What a component that plays or compares a data file's columns reads from it: the table, the
// name of its time column and the chosen columns, in order.
struct TableColumns {
  NumericTable table;
  std::string time;
  std::vector<std::string> columns;
};

// Reads `file` and chooses its columns, the checks table_source and data_fit share: time_column
// empty = the first column; columns_text (a SplitNameList) empty = every column but the time. Throws
// std::invalid_argument for an empty file name, a file without data rows, or a number of chosen
// columns other than `expected` (the message names the parameters 'columns' and `count_parameter`).
// Whether the names exist and the time increases is the TablePlayer's check.
TableColumns ReadTableColumns(const std::string& file, const std::string& time_column, const std::string& columns_text,
                              int expected, const std::string& count_parameter);

enum class Interpolation { kZeroOrderHold, kLinear };

// Plays columns of a table against time. Before the first time stamp the first row holds; after
// the last one the last row holds, or with repetition the table starts again: the period is the
// span of the time column plus its last interval (so a 15-min table of 14 days, t = 0 ... 13.99,
// repeats every 14 days, and linear interpolation runs from the last row back to the first).
class TablePlayer {
 public:
  // time_column and columns name header entries. Throws std::invalid_argument naming the file,
  // row and column for a missing column, fewer than one row (two with repetition) or a time that
  // does not increase.
  TablePlayer(const NumericTable& table, const std::string& time_column, const std::vector<std::string>& columns,
              Interpolation mode, bool repeat);

  int size() const { return static_cast<int>(columns_); }
  double period() const { return period_; }
  // The chosen columns at time t, into y (size() values).
  void Sample(double t, double* y) const;

 private:
  size_t Locate(double t) const;  // last row with time <= t (t inside the table's span)

  std::vector<double> time_;
  std::vector<double> values_;  // row-major, columns_ per row
  size_t columns_ = 0;
  Interpolation mode_;
  bool repeat_;
  double period_ = 0;
  mutable size_t hint_ = 0;  // the last row found: consecutive samples are close in time
};

}  // namespace cicada::numerics
