// The numeric CSV table and its player: values by hold, interpolation and repetition, and the
// errors for bad files, which name the file, the row (file line) and the column.
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include <doctest/doctest.h>

#include "cicada/numerics/io/table.hpp"

using namespace cicada::numerics;

namespace {
// A CSV file in /tmp that disappears with the test.
struct TempCsv {
  explicit TempCsv(const std::string& text) {
    path = "/tmp/cicada_table_" + std::to_string(getpid()) + "_" + std::to_string(counter++) + ".csv";
    std::ofstream(path) << text;
  }
  ~TempCsv() { std::remove(path.c_str()); }
  std::string path;
  static inline int counter = 0;
};

std::string ReadError(const std::string& text) {
  TempCsv f(text);
  try {
    ReadNumericTable(f.path);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).replace(0, f.path.size(), "FILE");
  }
  return "";
}

std::string PlayerError(const std::string& text, const std::vector<std::string>& cols) {
  TempCsv f(text);
  try {
    TablePlayer(ReadNumericTable(f.path), "t", cols, Interpolation::kLinear, false);
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).replace(0, f.path.size(), "FILE");
  }
  return "";
}
}  // namespace

TEST_CASE("table: linear, zero-order hold, holding at the ends") {
  TempCsv f("# comment\nt,a,b\n0,0,10\n1,2,20\n3,6,0\n");
  const NumericTable t = ReadNumericTable(f.path);
  REQUIRE(t.rows.size() == 3);
  CHECK(t.lines[0] == 3);
  TablePlayer lin(t, "t", {"b", "a"}, Interpolation::kLinear, false);
  TablePlayer zoh(t, "t", {"a"}, Interpolation::kZeroOrderHold, false);
  double y[2];
  lin.Sample(0.5, y);
  CHECK(y[0] == doctest::Approx(15));
  CHECK(y[1] == doctest::Approx(1));
  lin.Sample(2.0, y);
  CHECK(y[1] == doctest::Approx(4));
  lin.Sample(-1.0, y);
  CHECK(y[1] == 0);
  lin.Sample(9.0, y);
  CHECK(y[1] == 6);
  zoh.Sample(0.999, y);
  CHECK(y[0] == 0);
  zoh.Sample(1.0, y);
  CHECK(y[0] == 2);
  zoh.Sample(2.9, y);
  CHECK(y[0] == 2);
}

TEST_CASE("table: repetition has period span + last interval and wraps linearly to the first row") {
  TempCsv f("t,a\n0,0\n1,4\n2,8\n");
  const NumericTable t = ReadNumericTable(f.path);
  TablePlayer rep(t, "t", {"a"}, Interpolation::kLinear, true);
  CHECK(rep.period() == 3.0);
  double y;
  rep.Sample(2.5, &y);
  CHECK(y == doctest::Approx(4));  // halfway from 8 back to 0
  rep.Sample(4.0, &y);
  CHECK(y == doctest::Approx(4));  // one period later: t = 1
  rep.Sample(-0.5, &y);
  CHECK(y == doctest::Approx(4));  // before t0, the previous period
  TablePlayer hold(t, "t", {"a"}, Interpolation::kZeroOrderHold, true);
  hold.Sample(2.99, &y);
  CHECK(y == 8);
  hold.Sample(3.01, &y);
  CHECK(y == 0);
}

TEST_CASE("table: bad files are refused naming file, row and column") {
  CHECK(ReadError("t,a\n0,1\n1,x2\n") == "FILE:3: column 2 ('a'): not a finite number: 'x2'");
  CHECK(ReadError("t,a\n0,1\n1,\n") == "FILE:3: column 2 ('a'): not a finite number: ''");
  CHECK(ReadError("t,a\n0,1,2\n") == "FILE:2: expected 2 columns (as the header), found 3");
  CHECK(ReadError("") == "FILE: empty file, expected a header row");
  CHECK(ReadError("t,a\n0,nan\n").find("column 2 ('a'): not a finite number") != std::string::npos);
  CHECK_THROWS_WITH_AS(ReadNumericTable("/nonexistent/x.csv"), "/nonexistent/x.csv: no such file",
                       std::invalid_argument);
  CHECK(PlayerError("t,a\n0,1\n1,2\n1,3\n", {"a"}) ==
        "FILE:4: column 1 ('t'): time 1.000000 does not increase (previous row has 1.000000)");
  CHECK(PlayerError("t,a\n0,1\n2,2\n1,3\n", {"a"}).find("FILE:4: column 1 ('t')") == 0);
  CHECK(PlayerError("t,a\n0,1\n", {"a", "S_NH"}) == "FILE: no column 'S_NH' (the header has: t, a)");
  CHECK(PlayerError("t,a\n", {"a"}) == "FILE: 0 data row(s), need at least 1");
}

TEST_CASE("table: the columns a data component chooses, and the count it is told") {
  CHECK(SplitNameList(" a, b ,,c\t") == std::vector<std::string>{"a", "b", "c"});
  CHECK(SplitNameList(" , ").empty());

  TempCsv f("t,a,b\n0,1,2\n1,3,4\n");
  const TableColumns all = ReadTableColumns(f.path, "", "", 2, "n_columns");
  CHECK(all.time == "t");
  CHECK(all.columns == std::vector<std::string>{"a", "b"});  // empty list: all but the time
  CHECK(all.table.rows.size() == 2);
  const TableColumns chosen = ReadTableColumns(f.path, "a", "b, t", 2, "n_signals");
  CHECK(chosen.time == "a");
  CHECK(chosen.columns == std::vector<std::string>{"b", "t"});

  auto error = [&](const std::string& file, const std::string& cols, int n) {
    try {
      ReadTableColumns(file, "", cols, n, "n_signals");
    } catch (const std::invalid_argument& e) {
      std::string m = e.what();
      if (!file.empty() && m.rfind(file, std::string::npos) != std::string::npos) m.replace(m.find(file), file.size(), "FILE");
      return m;
    }
    return std::string();
  };
  CHECK(error(f.path, "a", 2) == "parameters 'columns' and 'n_signals': 1 column(s) chosen from FILE, but n_signals = 2");
  CHECK(error("", "", 1) == "parameter 'file' is empty: name a CSV file");
  TempCsv header_only("t,a\n");
  CHECK(error(header_only.path, "", 1) == "FILE: no data rows");
}
