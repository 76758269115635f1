// simulate-plant: a block fed from a table gets this row's inputs in its output at this row (its
// declared feedthrough decides, not its connections), the tolerances reach the integrator, rows off
// the grid are reported, and the options are checked.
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

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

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

TEST_CASE("simulate-plant: --rtol and --atol reach the integrator") {
  const std::string dir = TempDir("simp-tol");
  WriteFile(dir + "/u.csv", "t,u\n0,0\n");
  // The free response of x'' + 2 zeta omega x' + omega^2 x = 0 from x(0) = 1, against the exact one.
  auto max_error = [&](const std::string& tolerances) {
    const std::string out = dir + "/y" + std::to_string(std::hash<std::string>()(tolerances)) + ".csv";
    CommandResult r = Cli("simulate-plant oscillator --input '" + dir + "/u.csv' --out '" + out +
                          "' --dt 0.1 --t-end 10 --integrator cvode --params '{\"omega\": 2, \"zeta\": 0.1, \"x0\": 1}' " + tolerances);
    REQUIRE_MESSAGE(r.status == 0, r.output);
    const double w = 2, z = 0.1, wd = w * std::sqrt(1 - z * z);
    double e = 0;
    for (const auto& row : Rows(Read(out))) {
      const double t = row[0];
      e = std::max(e, std::fabs(row[1] - std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t))));
    }
    return e;
  };
  const double tight = max_error("--rtol 1e-10 --atol 1e-12");
  const double loose = max_error("--rtol 1e-2 --atol 1e-4");
  CHECK(tight < 1e-7);
  CHECK(loose > 1e-4);
  CHECK(max_error("--rtol 1e-10 --atol 1e-2") > 100 * tight);  // atol alone matters too

  for (const char* bad : {"--rtol 0", "--atol -1e-9"}) {
    CAPTURE(bad);
    CommandResult r = Cli("simulate-plant oscillator --input '" + dir + "/u.csv' --out '" + dir + "/bad.csv' --dt 0.1 --t-end 1 " + bad);
    CHECK(r.status == 2);
    CHECK_MESSAGE(Has(r.output, std::string(bad).substr(0, 6) + " must be > 0"), r.output);
    CHECK_FALSE(Exists(dir + "/bad.csv"));
  }
}

TEST_CASE("simulate-plant: rows off the dt grid are reported once, with the first and the count") {
  const std::string dir = TempDir("simp-grid");
  WriteFile(dir + "/off.csv", "t,u\n0,0\n0.25,1\n0.5,1\n0.75,0\n1,0\n");
  CommandResult r = Cli("simulate-plant lag1 --input '" + dir + "/off.csv' --out '" + dir + "/y.csv' --dt 0.5");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK_MESSAGE(Has(r.output, "warning: " + dir + "/off.csv: 2 row(s) off the dt = 0.5 s grid, the first is row 2 after the header (t = 0.25)"),
                r.output);
  WriteFile(dir + "/on.csv", "t,u\n0,0\n0.5,1\n1.5,0\n2,0\n");
  r = Cli("simulate-plant lag1 --input '" + dir + "/on.csv' --out '" + dir + "/y.csv' --dt 0.5");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK_FALSE(Has(r.output, "warning"));
}

TEST_CASE("simulate-plant: --dt must be > 0, the one-row message is for one-row tables") {
  const std::string dir = TempDir("simp-dt");
  WriteFile(dir + "/two.csv", "t,u\n0,0\n1,1\n");
  CommandResult r = Cli("simulate-plant lag1 --input '" + dir + "/two.csv' --out '" + dir + "/y.csv' --dt 0");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "--dt must be > 0, got 0"), r.output);
  CHECK_FALSE(Has(r.output, "single row"));
  CHECK_FALSE(Exists(dir + "/y.csv"));
  WriteFile(dir + "/one.csv", "t,u\n0,1\n");
  r = Cli("simulate-plant lag1 --input '" + dir + "/one.csv' --out '" + dir + "/y.csv' --t-end 2");
  CHECK(r.status == 2);
  CHECK(Has(r.output, "give --dt: the plant is continuous and the table has a single row"));
}

TEST_CASE("simulate-plant: the output CSV ends with one final newline") {
  const std::string dir = TempDir("simp-nl");
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n");
  CommandResult r = Cli("simulate-plant lag1 --input '" + dir + "/u.csv' --out '" + dir + "/y.csv'");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string y = Read(dir + "/y.csv");
  REQUIRE(y.size() > 2);
  CHECK(y.back() == '\n');
  CHECK(y[y.size() - 2] != '\n');
  CHECK(Rows(y).size() == 3);
}
