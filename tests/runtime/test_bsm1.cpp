// BSM1 against the published open-loop steady state, its mass balances over a dynamic run, the
// plugin through the runtime, and the errors for bad plant or table input (docs/bsm1.md).
#include <cmath>
#include <fstream>
#include <sstream>
#include <map>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"
#include "cicada/runtime/integrator.hpp"
#include "support.hpp"

namespace num = cicada::numerics;

namespace {
const std::string kData = std::string(CICADA_SOURCE_DIR) + "/tests/data/bsm1/";
const std::string kInfluent = std::string(CICADA_SOURCE_DIR) + "/configs/data/bsm1/";

// The reference rows of steady_state_open_loop.csv by location: 13 components and TSS.
std::map<std::string, std::vector<double>> ReferenceRows() {
  // The file's last column (origin) is text: read the numbers by hand.
  std::ifstream in(kData + "steady_state_open_loop.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell, name;
    std::getline(ss, name, ',');
    std::vector<double> v;
    for (int i = 0; i < num::kBsm1CompositionSize && std::getline(ss, cell, ','); ++i) v.push_back(std::stod(cell));
    rows[name] = v;
  }
  return rows;
}

// A file in this test's temporary folder.
std::string TempCsv(const std::string& name, const std::string& text) {
  static const std::string dir = test::TempDir("bsm1");
  test::WriteFile(dir + "/" + name, text);
  return dir + "/" + name;
}

// Largest relative deviation |a - b| / |b|.
double RelativeError(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

// The plant under constant influent from a state far from the published one (every reactor at
// 80 % of reactor 1, a uniform settler), integrated by the runtime's CVODE for 400 days as the
// reference run integrated 200 (the slowest mode, the sludge age, is about 9 days).
int ConstantRhs(void* ctx, double, const double* x, double* xdot) {
  double u[num::kBsm1InfluentSize];
  num::Bsm1ConstantInfluent(u);
  return static_cast<const num::Bsm1Plant*>(ctx)->Derivatives(x, u, xdot) ? 0 : -1;
}

std::vector<double> SteadyState(const num::Bsm1Plant& plant) {
  std::vector<double> x(num::kBsm1States), f(num::kBsm1States);
  num::Bsm1ReferenceSteadyState(x.data());
  for (int k = 0; k < num::kBsm1Reactors; ++k)
    for (int c = 0; c < num::kAsm1Components; ++c) x[k * num::kAsm1Components + c] = 0.8 * x[c];
  for (int j = 0; j < num::kSettlerLayers; ++j) x[num::kBsm1TssOffset + j] = 1500.0;
  cicada::runtime::IntegratorOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-6;
  o.max_internal_steps = 1000000;
  auto integ = cicada::runtime::MakeIntegrator("cvode", num::kBsm1States, &ConstantRhs,
                                               const_cast<num::Bsm1Plant*>(&plant), o, 10.0);
  integ->Start(0.0, x.data());
  for (int k = 1; k <= 40; ++k) REQUIRE(integ->Advance(10.0 * k, x.data()) == 0);
  double u[num::kBsm1InfluentSize];
  num::Bsm1ConstantInfluent(u);
  REQUIRE(plant.Derivatives(x.data(), u, f.data()));
  double rate = 0;  // largest relative rate of change left [1/d]
  for (int i = 0; i < num::kBsm1States; ++i) rate = std::max(rate, std::fabs(f[i]) / std::max(std::fabs(x[i]), 1e-3));
  MESSAGE("largest relative rate of change after 400 d: " << rate << " per day");
  CHECK(rate < 1e-6);
  return x;
}

// Compares a state's seven locations and ten layers with the reference files; returns the
// largest relative deviation.
double CompareWithReference(const num::Bsm1Plant& plant, const double* x) {
  const auto ref = ReferenceRows();
  double worst = 0;
  for (int l = 0; l < num::kBsm1Locations; ++l) {
    const std::string name = l < 5 ? num::Bsm1LocationName(l)
                                   : (l == 5 ? std::string("settler_effluent") : std::string("settler_underflow"));
    REQUIRE(ref.count(name) == 1);
    double z[num::kBsm1CompositionSize];
    plant.Composition(static_cast<num::Bsm1Location>(l), x, z);
    for (int c = 0; c < num::kBsm1CompositionSize; ++c) {
      INFO(name << " component " << c << ": " << z[c] << " vs " << ref.at(name)[c]);
      CHECK(RelativeError(z[c], ref.at(name)[c]) <= 1e-3);
      worst = std::max(worst, RelativeError(z[c], ref.at(name)[c]));
    }
  }
  // layer_from_top,layer_from_bottom,height_above_bottom_m,TSS,is_feed_layer (text in columns 3, 5)
  std::ifstream in(kData + "settler_layers_steady_state.csv");
  std::string line;
  std::getline(in, line);
  int j = 0;
  for (; std::getline(in, line) && j < num::kSettlerLayers; ++j) {
    std::stringstream ss(line);
    std::string top, bottom, height, tss;
    std::getline(ss, top, ','), std::getline(ss, bottom, ','), std::getline(ss, height, ','), std::getline(ss, tss, ',');
    REQUIRE(std::stoi(top) == j + 1);
    INFO("layer " << j + 1 << ": " << x[num::kBsm1TssOffset + j] << " vs " << tss);
    CHECK(RelativeError(x[num::kBsm1TssOffset + j], std::stod(tss)) <= 1e-3);
    worst = std::max(worst, RelativeError(x[num::kBsm1TssOffset + j], std::stod(tss)));
  }
  CHECK(j == num::kSettlerLayers);
  return worst;
}
}  // namespace

TEST_CASE("bsm1: the open-loop steady state under constant influent matches the published one to 1e-3") {
  const num::Bsm1Plant plant(num::Asm1Parameters{}, num::Bsm1Layout{});
  const std::vector<double> x = SteadyState(plant);
  const double worst = CompareWithReference(plant, x.data());
  MESSAGE("largest relative deviation from the published steady state: " << worst);
}

namespace {
// The plant plus 11 running integrals of its mass flows, integrated together by CVODE.
struct Augmented {
  static constexpr int kQuad = 11;
  const num::Bsm1Plant* plant;
  static void Influent(double t, double* u) {
    num::Bsm1ConstantInfluent(u);
    const double s = 1.0 + 0.3 * std::sin(2 * M_PI * t), q = 1.0 + 0.4 * std::sin(2 * M_PI * t + 1.0);
    for (int c = 0; c < num::kAsm1Components; ++c) u[c] *= (c == num::kSNH ? 2.0 - s : s);
    u[num::kBsm1InfluentSize - 1] *= q;
  }
  static int Rhs(void* ctx, double t, const double* x, double* xdot) {
    auto* a = static_cast<Augmented*>(ctx);
    double u[num::kBsm1InfluentSize];
    Influent(t, u);
    if (!a->plant->Derivatives(x, u, xdot)) return -1;
    const num::Bsm1MassRates r = a->plant->MassRates(x, u);
    double* q = xdot + num::kBsm1States;
    const double v[kQuad] = {r.cod_in, r.cod_out, r.cod_o2, r.cod_n2, r.nbio_in, r.nbio_out,
                             r.n_gas,  r.nsol_in, r.nsol_out, r.tss_in, r.tss_out};
    for (int i = 0; i < kQuad; ++i) q[i] = v[i];
    return 0;
  }
};
}  // namespace

TEST_CASE("bsm1: COD and nitrogen balances close to the integrator tolerance over a dynamic run") {
  const num::Bsm1Plant plant(num::Asm1Parameters{}, num::Bsm1Layout{});
  Augmented a{&plant};
  const int n = num::kBsm1States + Augmented::kQuad;
  std::vector<double> x(n, 0.0);
  num::Bsm1ReferenceSteadyState(x.data());
  const num::Bsm1Inventory before = plant.Inventory(x.data());
  cicada::runtime::IntegratorOptions o;
  o.rtol = 1e-6;
  o.atol = 1e-6;
  o.max_internal_steps = 1000000;
  auto integ = cicada::runtime::MakeIntegrator("cvode", n, &Augmented::Rhs, &a, o, 0.25);
  integ->Start(0.0, x.data());
  for (int k = 1; k <= 12; ++k) REQUIRE(integ->Advance(0.25 * k, x.data()) == 0);  // 3 days
  const num::Bsm1Inventory after = plant.Inventory(x.data());
  const double* q = x.data() + num::kBsm1States;
  // Each balance: change of the inventory against the integrated flows, relative to the gross
  // flow through the control volume over the run.
  const double cod = (after.cod - before.cod) - (q[0] - q[1] - q[2] + q[3]);
  const double nbio = (after.n_bio - before.n_bio) - (q[4] - q[5] - q[6]);
  const double nsol = (after.n_settler_soluble - before.n_settler_soluble) - (q[7] - q[8]);
  const double tss = (after.tss_settler - before.tss_settler) - (q[9] - q[10]);
  MESSAGE("relative closure: COD " << cod / q[0] << ", N (reactors) " << nbio / q[4] << ", soluble N (settler) "
                                   << nsol / q[7] << ", TSS (settler) " << tss / q[9]);
  // The run is far from steady: the inventories move by more than the closure error.
  CHECK(std::fabs(after.cod - before.cod) > 1e3 * std::fabs(cod));
  CHECK(std::fabs(cod) <= 1e-7 * q[0]);
  CHECK(std::fabs(nbio) <= 1e-7 * q[4]);
  CHECK(std::fabs(nsol) <= 1e-7 * q[7]);
  CHECK(std::fabs(tss) <= 1e-7 * q[9]);
}

namespace {
std::string PlantConfig(const std::string& plant_params, double t_end, double dt, const std::string& file,
                        const std::string& extra_sim = "") {
  return R"({"components": {
    "influent": {"type": "table_source", "params": {"file": ")" + file + R"(",
       "columns": "S_I,S_S,X_I,X_S,X_BH,X_BA,X_P,S_O,S_NO,S_NH,S_ND,X_ND,S_ALK,TSS,Q", "n_columns": 15}},
    "plant": {"type": "bsm1", "params": {)" + plant_params + R"(}}},
  "connections": ["influent.y -> plant.influent"],
  "simulation": {"t_end": )" + std::to_string(t_end) + R"(, "dt": )" + std::to_string(dt) + extra_sim + R"(}})";
}
}  // namespace

TEST_CASE("bsm1 plugin: 100 days of constant influent through the runtime stay on the published steady state") {
  auto r = test::Simulate(PlantConfig(R"("n_sensors": 3, "sensors": "reactor_5.S_NH, reactor_5.S_O, effluent.TSS")",
                                      100, 1, kInfluent + "constant_influent.csv"));
  REQUIRE(r.outcome.reason == test::Outcome::Completed);
  CHECK(r.c.plan.integrator == "cvode");
  const auto ref = ReferenceRows();
  const char* ports[7] = {"reactor_1", "reactor_2", "reactor_3", "reactor_4", "reactor_5", "effluent", "underflow"};
  const char* rows[7] = {"reactor_1", "reactor_2", "reactor_3", "reactor_4", "reactor_5", "settler_effluent",
                         "settler_underflow"};
  for (int l = 0; l < 7; ++l)
    for (int c = 0; c < num::kBsm1CompositionSize; ++c) {
      const auto col = r.ts->Column("plant." + std::string(ports[l]) + "[" + std::to_string(c) + "]");
      INFO(ports[l] << "[" << c << "]");
      CHECK(RelativeError(col.back(), ref.at(rows[l])[c]) <= 1e-3);
    }
  CHECK(r.ts->Column("plant.sensors[0]").back() == r.ts->Column("plant.reactor_5[9]").back());
  CHECK(r.ts->Column("plant.sensors[1]").back() == r.ts->Column("plant.reactor_5[7]").back());
  CHECK(r.ts->Column("plant.sensors[2]").back() == r.ts->Column("plant.effluent[13]").back());
  CHECK(r.ts->Column("plant.settler_tss[9]").back() == r.ts->Column("plant.underflow[13]").back());
}

TEST_CASE("bsm1 plugin: a negative volume or flow, or a feed layer outside 1..10, is an error naming it") {
  const std::string file = kInfluent + "constant_influent.csv";
  CHECK(test::CompileError(PlantConfig(R"("volume_3": -1333)", 1, 1, file)).find("volume_3") != std::string::npos);
  CHECK(test::CompileError(PlantConfig(R"("q_a": -5)", 1, 1, file)).find("q_a") != std::string::npos);
  CHECK(test::CompileError(PlantConfig(R"("feed_layer": 11)", 1, 1, file)).find("feed_layer") != std::string::npos);
  CHECK(test::CompileError(PlantConfig(R"("feed_layer": 0)", 1, 1, file)).find("feed_layer") != std::string::npos);
  CHECK(test::CompileError(PlantConfig(R"("feed_layer": 10)", 1, 1, file)).empty());
  // Checks the plant makes itself (at configure) reach the user with the parameter's name.
  auto configure_error = [](const std::string& cfg) {
    try {
      test::Simulate(cfg);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string e1 = configure_error(PlantConfig(R"("n_sensors": 1, "sensors": "reactor_5.S_NH, effluent.TSS")", 1, 1, file));
  CHECK(e1.find("'sensors' lists 2 signal(s), but 'n_sensors' = 1") != std::string::npos);
  const std::string e2 = configure_error(PlantConfig(R"("n_sensors": 1, "sensors": "reactor_6.S_NH")", 1, 1, file));
  CHECK(e2.find("'reactor_6.S_NH' is not LOCATION.COMPONENT") != std::string::npos);
}

TEST_CASE("bsm1 plugin: an influent below the waste flow is clamped (no effluent), not a failed run") {
  const std::string path = TempCsv("low_flow.csv", "t,S_I,S_S,X_I,X_S,X_BH,X_BA,X_P,S_O,S_NO,S_NH,S_ND,X_ND,S_ALK,TSS,Q\n"
                   "0,30,69.5,51.2,202.32,28.17,0,0,0,0,31.56,6.95,10.59,7,211.27,18446\n"
                   "0.9,30,69.5,51.2,202.32,28.17,0,0,0,0,31.56,6.95,10.59,7,211.27,100\n");
  std::string cfg = PlantConfig("", 2, 0.25, path);
  cfg.replace(cfg.find(R"("n_columns": 15)"), 15, R"("n_columns": 15, "interpolation": "zoh")");
  auto r = test::Simulate(cfg);
  CHECK(r.outcome.reason == test::Outcome::Completed);
  // No effluent: the top layer only loses solids by settling, so it clears.
  const auto top = r.ts->Column("plant.settler_tss[0]");
  CHECK(top.back() < 0.8 * top.front());
}

TEST_CASE("table_source: a bad data file is an error naming file, row and column") {
  auto error = [](const std::string& text, const std::string& columns, int n) {
    const std::string path = TempCsv("bad.csv", text);
    const std::string cfg = R"({"components": {"src": {"type": "table_source", "params": {"file": ")" + path +
                            R"(", "columns": ")" + columns + R"(", "n_columns": )" + std::to_string(n) +
                            R"(}}}, "simulation": {"t_end": 1, "dt": 0.5}})";
    try {
      test::Simulate(cfg);
    } catch (const std::exception& e) {
      std::string m = e.what();
      const auto p = m.find(path);
      return p == std::string::npos ? m : m.replace(p, path.size(), "FILE");
    }
    return std::string();
  };
  CHECK(error("t,a,b\n0,1,2\n1,2,3\n", "a,c", 2).find("FILE: no column 'c' (the header has: t, a, b)") != std::string::npos);
  CHECK(error("t,a\n0,1\n0,2\n", "a", 1).find("FILE:3: column 1 ('t'): time 0.000000 does not increase") != std::string::npos);
  CHECK(error("t,a\n0,1\n1,2x\n", "a", 1).find("FILE:3: column 2 ('a'): not a finite number: '2x'") != std::string::npos);
  CHECK(error("t,a,b\n0,1,2\n1,2,3\n", "", 1).find("2 column(s) chosen") != std::string::npos);
  CHECK(error("t,a\n0,1\n1,2\n", "a", 1).empty());
}
