// simulate-plant: a block fed from a table gets this row's inputs in its output at this row (its
// declared feedthrough decides, not its connections).
#include <cmath>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/runtime/simulate_plant.hpp"
#include "support.hpp"

using namespace test;

namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The numeric rows of an output CSV (the header skipped).
std::vector<std::vector<double>> Rows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("simulate-plant: a PID fed from the table outputs e(k) at sample k, not e(k-1)") {
  const std::string dir = TempDir("simp-pid");
  // e(k) = r(k) - y(k) = k^2 - k; with kp = 1 alone the velocity form gives u(k) = e(k).
  WriteFile(dir + "/e.csv", "t,r,y\n0,0,0\n1,1,1\n2,4,2\n3,9,3\n4,16,4\n5,25,5\n");
  SimulatePlantOptions o;
  o.plant = "pid";
  o.input_csv = dir + "/e.csv";
  o.output_csv = dir + "/u.csv";
  o.params = Json{{"kp", 1}, {"ki", 0}, {"kd", 0}, {"dt", 1}};
  REQUIRE(SimulatePlant(Registry(), o) == "completed");
  const auto rows = Rows(Read(o.output_csv));
  REQUIRE(rows.size() == 6);
  for (size_t k = 0; k < rows.size(); ++k) {
    CAPTURE(k);
    CHECK(rows[k][0] == k);
    CHECK(rows[k][1] == doctest::Approx(double(k * k) - k));
  }
}
