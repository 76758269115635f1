// The sweep against the reference profiles of the shared IEEE 123 data set (cases A, B, C of
// voltage_profile_reference.csv, computed by an independent solver), and the refusals of bad
// feeder files: each names the file and the row.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <doctest/doctest.h>
#include <unistd.h>

#include "cicada/numerics/systems/grid/feeder_data.hpp"
#include "cicada/numerics/systems/grid/radial_power_flow.hpp"

using namespace cicada::numerics;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(CICADA_SOURCE_DIR) + "/plugins/objectives/ieee123_orpf/data";

// Reference magnitudes by bus name for one column of voltage_profile_reference.csv.
std::map<std::string, double> Reference(const std::string& column) {
  std::ifstream in(kData + "/voltage_profile_reference.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  const size_t col = std::find(head.begin(), head.end(), column) - head.begin();
  REQUIRE(col < head.size());
  std::map<std::string, double> ref;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ref[f[0]] = col < f.size() && !f[col].empty() ? std::stod(f[col]) : NAN;
  }
  return ref;
}

struct Case {
  double v_slack = 1.0;
  bool capacitors = false;
  bool case_c_taps = false;
};

// Largest |V| error against a reference column over all 130 buses.
double MaxError(const Case& c, const std::string& column, PowerFlowResult* out = nullptr) {
  const auto d = feeder::LoadFeeder(kData);
  RadialNetwork net = BuildRadialNetwork(d);
  if (c.case_c_taps)
    for (const auto& g : d.regulators) SetRegulatorTap(d, net, g.name, g.tap_case_c);
  std::vector<Complex> s(d.buses.size()), y(d.buses.size());
  for (size_t i = 0; i < d.buses.size(); ++i) s[i] = d.buses[i].load;
  if (c.capacitors)
    for (const auto& cap : d.capacitors) y[cap.bus] += Complex(0, cap.q_rated);
  RadialPowerFlow pf(net, {1e-12, 100, 0.2});
  const auto& r = pf.Solve(c.v_slack, s, y);
  REQUIRE(r.status == FlowStatus::Converged);
  const auto ref = Reference(column);
  REQUIRE(ref.size() == d.buses.size());
  double worst = 0;
  for (size_t i = 0; i < d.buses.size(); ++i) worst = std::max(worst, std::fabs(std::abs(r.v[i]) - ref.at(d.buses[i].name)));
  if (out) *out = r;
  return worst;
}

// A copy of the data folder with one file replaced, for the refusals.
struct BadCopy {
  fs::path dir;
  BadCopy(const std::string& file, const std::string& from, const std::string& to) {
    dir = fs::temp_directory_path() / ("cicada_feeder_" + std::to_string(::getpid()) + "_" + file);
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (auto& e : fs::directory_iterator(kData)) fs::copy_file(e.path(), dir / e.path().filename());
    std::ifstream in(dir / file);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    std::ofstream(dir / file, std::ios::trunc) << text;
  }
  ~BadCopy() { fs::remove_all(dir); }
};

std::string LoadError(const BadCopy& b, bool build = false) {
  try {
    const auto d = feeder::LoadFeeder(b.dir.string());
    if (build) BuildRadialNetwork(d);
  } catch (const feeder::FeederDataError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("ieee123 sweep: case A (no capacitors, taps 0) within 1e-6 pu of the reference") {
  PowerFlowResult r;
  const double e = MaxError({1.0, false, false}, "caseA_v_pu", &r);
  MESSAGE("case A max |dV| = " << e << " pu, " << r.iterations << " sweeps");
  CHECK(e <= 1e-6);
  // Substation power and losses of reference_cases.json (3-phase kW = pu * 1000).
  CHECK(r.s_slack.real() * 1000 == doctest::Approx(3604.6656).epsilon(1e-6));
  CHECK(r.s_slack.imag() * 1000 == doctest::Approx(2150.8624).epsilon(1e-6));
  CHECK(r.loss_p * 1000 == doctest::Approx(114.6656).epsilon(1e-5));
}

TEST_CASE("ieee123 sweep: case B (capacitors as constant-impedance shunts) within 1e-6 pu") {
  PowerFlowResult r;
  const double e = MaxError({1.0, true, false}, "caseB_v_pu", &r);
  MESSAGE("case B max |dV| = " << e << " pu");
  CHECK(e <= 1e-6);
  CHECK(r.loss_p * 1000 == doctest::Approx(96.6383).epsilon(1e-5));
}

TEST_CASE("ieee123 sweep: case C (regulator taps, slack 0.99926) against ours and OpenDSS") {
  PowerFlowResult r;
  const double e = MaxError({2.4 / (4.16 / std::sqrt(3.0)), false, true}, "caseC_v_pu", &r);
  MESSAGE("case C max |dV| = " << e << " pu against the reference solver");
  CHECK(e <= 1e-6);
  // Against the external OpenDSS run: the README states 2.1e-5 pu (line charging and regulator
  // impedances it models and we leave out); bus 61s is not in that model.
  const auto d = feeder::LoadFeeder(kData);
  const auto ext = Reference("caseC_v_pu_opendss_external");
  double worst = 0;
  for (size_t i = 0; i < d.buses.size(); ++i) {
    const double x = ext.at(d.buses[i].name);
    if (std::isfinite(x)) worst = std::max(worst, std::fabs(std::abs(r.v[i]) - x));
  }
  MESSAGE("case C max |dV| = " << worst << " pu against OpenDSS");
  CHECK(worst <= 5e-5);
}

TEST_CASE("power flow: an overloaded feeder is an outcome, not an exception") {
  const auto d = feeder::LoadFeeder(kData);
  RadialPowerFlow pf(BuildRadialNetwork(d));
  std::vector<Complex> s(d.buses.size()), y(d.buses.size());
  for (size_t i = 0; i < d.buses.size(); ++i) s[i] = 40.0 * d.buses[i].load;  // 140 MW on a 4.16 kV feeder
  FlowStatus st = FlowStatus::Converged;
  CHECK_NOTHROW(st = pf.Solve(1.0, s, y).status);
  CHECK(st != FlowStatus::Converged);
  // And the same solver still solves a normal case afterwards.
  for (size_t i = 0; i < d.buses.size(); ++i) s[i] = d.buses[i].load;
  CHECK(pf.Solve(1.0, s, y).status == FlowStatus::Converged);
}

TEST_CASE("feeder data: a branch naming an unknown bus is refused with file and row") {
  BadCopy b("branches.csv", "L3,line,1,7,", "L3,line,1,7x,");
  const std::string e = LoadError(b);
  CHECK(e.find("branches.csv:6:") != std::string::npos);
  CHECK(e.find("'7x'") != std::string::npos);
}

TEST_CASE("feeder data: a meshed network is refused naming the branch that closes the loop") {
  BadCopy b("branches.csv", "Sw7,switch,151,300,open", "Sw7,switch,151,300,closed");
  const std::string e = LoadError(b, true);
  CHECK(e.find("branches.csv:127:") != std::string::npos);
  CHECK(e.find("Sw7") != std::string::npos);
  CHECK(e.find("radial") != std::string::npos);
}

TEST_CASE("feeder data: a PV on a missing bus is refused with file and row") {
  BadCopy b("pvs.csv", "3,152,117,", "3,117,117,");
  const std::string e = LoadError(b);
  CHECK(e.find("pvs.csv:4:") != std::string::npos);
  CHECK(e.find("'117'") != std::string::npos);
}

TEST_CASE("feeder data: irradiance outside [0, 1] is refused with file and row") {
  BadCopy b("scenarios.csv", "2,1.02,1.00,", "2,1.02,1.30,");
  const std::string e = LoadError(b);
  CHECK(e.find("scenarios.csv:3:") != std::string::npos);
  CHECK(e.find("irradiance_C1") != std::string::npos);
}
