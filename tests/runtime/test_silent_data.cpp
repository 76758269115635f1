// Issue 22, class 8 (runtime half): data_fit tables that used to give a silently wrong objective
// are refused or warned about, naming the column, the line or the time units; a fit refuses an
// input column that holds one value (its model file would have an empty input box).
#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

const std::string kZeros = std::string(CICADA_SOURCE_DIR) + "/tests/data/data_fit/zeros.csv";

// A data_fit on column a of `csv` against zeros; sample_time and the simulation's dt are `dt`.
std::string Config(const std::string& data, const std::string& normalisation, double dt = 1, double t_end = 1) {
  return R"({"name": "silent", "components": {"sim": {"type": "table_source", "params": {"file": ")" + kZeros +
         R"(", "columns": "a", "interpolation": "zoh"}},
     "fit": {"type": "data_fit", "params": {"file": ")" + data + R"(", "columns": "a", "normalisation": ")" +
         normalisation + R"(", "sample_time": )" + std::to_string(dt) + R"(}}},
     "connections": ["sim.y -> fit.y"], "simulation": {"t_end": )" + std::to_string(t_end) + R"(, "dt": )" +
         std::to_string(dt) + "}}";
}

}  // namespace

TEST_CASE("data_fit: a column that cannot be normalised is refused by name, with its line") {
  const std::string dir = TempDir("silent-data");
  std::string tenths = "t,a\n";  // 0.1 ten times: its computed variance was 1e-34, its weight 1e33
  for (int k = 0; k < 10; ++k) tenths += std::to_string(k) + ",0.1\n";
  struct Case {
    const char* name;
    std::string csv;
    const char *normalisation, *says;
  };
  const Case cases[] = {
      {"tenths", tenths, "variance", "column 'a' of FILE is constant (0.1), so it cannot be normalised"},
      {"tenths_range", tenths, "range", "column 'a' of FILE is constant (0.1)"},
      {"offset", "t,a\n0,1000\n1,1000.0000000001\n2,1000\n", "variance",
       "less than 1e-9 of its magnitude 1000, so it cannot be normalised"},
      {"huge", "t,a\n0,1\n1,1e308\n2,3\n", "variance", "column 'a' of FILE holds 1e+308 (line 3): beyond 1e150"},
      {"huge_range", "t,a\n0,1\n1,2\n2,-1e200\n", "range", "holds -1e+200 (line 4)"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = dir + "/" + c.name + ".csv";
    WriteFile(path, c.csv);
    std::string m = CompileError(Config(path, c.normalisation));
    if (m.empty()) {
      try {
        Simulate(Config(path, c.normalisation));
      } catch (const std::exception& e) {
        m = e.what();
      }
    }
    for (size_t at; (at = m.find(path)) != std::string::npos;) m.replace(at, path.size(), "FILE");
    INFO(m);
    CHECK(m.find(c.says) != std::string::npos);
  }
  WriteFile(dir + "/fine.csv", "t,a\n0,1\n1,2\n2,4\n");
  CHECK_NOTHROW(Simulate(Config(dir + "/fine.csv", "variance")));
}

TEST_CASE("data_fit: when most rows lie off the block's sample grid, a warning names the time units") {
  const std::string dir = TempDir("silent-grid");
  struct Case {
    const char* name;
    const char* csv;
    bool warns;
  };
  const Case cases[] = {
      {"hours_against_days", "t,a\n0,1\n0.25,2\n0.5,3\n0.75,4\n", true},  // 1 of 4 on the grid of dt = 1
      {"minutes", "t,a\n0,1\n60,2\n120,3\n", false},                        // on the grid (beyond t_end is fine)
      {"half", "t,a\n0,1\n0.5,2\n1,3\n1.5,4\n", false},                     // 2 of 4: not fewer than half
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string data = dir + "/" + c.name + ".csv";
    WriteFile(data, c.csv);
    WriteFile(dir + "/" + c.name + ".json", Config(data, "none", 1, 2));
    const CommandResult r = Cli("run '" + dir + "/" + c.name + ".json' --quiet --out '" + dir + "/out_" + c.name + "'");
    INFO(r.output);
    CHECK(r.status == 0);
    const bool warned = r.output.find("have a time on this block's sample grid") != std::string::npos;
    CHECK(warned == c.warns);
    if (c.warns) {
      CHECK(r.output.find("only 1 of 4 rows of " + data) != std::string::npos);
      CHECK(r.output.find("sample_time = 1, both in the simulation's time unit") != std::string::npos);
      CHECK(r.output.find("Are the data's times in another unit") != std::string::npos);
    }
  }
}

TEST_CASE("fit: an input column that holds one value is refused by name") {
  const std::string dir = TempDir("silent-fit");
  std::string csv = "a,b,y\n";
  for (int i = 0; i < 40; ++i) csv += std::to_string(i) + ",3," + std::to_string(2 * i) + "\n";
  WriteFile(dir + "/d.csv", csv);
  WriteFile(dir + "/f.json", R"({"name": "f", "task": {"kind": "fit", "data": "d.csv", "inputs": ["a", "b"],
      "outputs": ["y"], "s_range": [4, 6]}})");
  const CommandResult r = Cli("validate '" + dir + "/f.json'");
  INFO(r.output);
  CHECK(r.status == 2);
  CHECK(r.output.find("f.json:1:") != std::string::npos);
  CHECK(r.output.find("input column 'b' holds one value in every row") != std::string::npos);
}
