// CVODE with a sparse LU (KLU) and a coloured difference-quotient Jacobian from the blocks'
// jacobian_pattern entries (ABI 1.3): the same trajectories as dense LU, the choice reported, a
// wrong pattern and a bad simulation.linear_solver refused (docs/bsm1.md, docs/experiments.md).
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"
#include "support.hpp"

namespace num = cicada::numerics;

namespace {

using namespace test;

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string Chain(const std::string& solver, const std::string& chain_params = "{}") {
  return "{\"components\": {\"u\": {\"type\": \"step\", \"params\": {\"final\": 2.0, \"t_step\": 0.1}},"
         " \"p\": {\"type\": \"test_chain\", \"params\": " + chain_params + "}},"
         " \"connections\": [\"u.r -> p.u\"],"
         " \"simulation\": {\"t_end\": 2, \"dt\": 0.05, \"integrator\": \"cvode\", \"rtol\": 1e-8, \"atol\": 1e-10,"
         " \"linear_solver\": \"" + solver + "\"}}";
}

// The largest relative difference between two runs' recorded signals.
double MaxRelativeDifference(const TimeSeries& a, const TimeSeries& b, const std::vector<std::string>& cols) {
  double worst = 0;
  for (const std::string& c : cols) {
    const std::vector<double>& x = a.Column(c);
    const std::vector<double>& y = b.Column(c);
    REQUIRE(x.size() == y.size());
    for (size_t k = 0; k < x.size(); ++k)
      worst = std::max(worst, std::fabs(x[k] - y[k]) / std::max(std::fabs(y[k]), 1e-3));
  }
  return worst;
}

struct Run {
  std::string solver;
  Outcome outcome;
  std::unique_ptr<TimeSeries> ts;
};

Run RunPlan(const Plan& plan, const std::vector<std::string>& log) {
  Run r;
  GraphInstance g(plan);
  r.solver = g.linear_solver();
  r.ts = std::make_unique<TimeSeries>(plan, log);
  r.outcome = g.Run(r.ts.get());
  return r;
}

Run RunCompiled(const Compiled& c, const std::vector<std::string>& log) { return RunPlan(c.plan, log); }

std::vector<std::string> ChainColumns() {
  std::vector<std::string> v;
  for (int i = 0; i < 6; ++i) v.push_back("p.y[" + std::to_string(i) + "]");
  return v;
}

}  // namespace

TEST_CASE("sparse jacobian: a small stiff chain gives the dense trajectory, and auto picks sparse") {
  const Compiled dc = Compile(Chain("dense")), sc = Compile(Chain("sparse")), ac = Compile(Chain("auto"));
  Run dense = RunCompiled(dc, {"p.y"});
  Run sparse = RunCompiled(sc, {"p.y"});
  Run autos = RunCompiled(ac, {"p.y"});
  REQUIRE(dense.outcome.reason == Outcome::Completed);
  REQUIRE(sparse.outcome.reason == Outcome::Completed);
  CHECK(dense.solver == "dense");
  CHECK(sparse.solver == "sparse");
  CHECK(autos.solver == "sparse");
  CHECK(dense.ts->Column("p.y[5]").back() > 1.0);  // the input reached the end of the chain
  CHECK(MaxRelativeDifference(*sparse.ts, *dense.ts, ChainColumns()) < 1e-5);
}

TEST_CASE("sparse jacobian: auto falls back to dense without a pattern, sparse then is refused naming the block") {
  const Compiled none = Compile(Chain("auto", "{\"pattern\": 0}"));
  CHECK(RunCompiled(none, {"p.y"}).solver == "dense");
  const Compiled asked = Compile(Chain("sparse", "{\"pattern\": 0}"));
  try {
    RunCompiled(asked, {"p.y"});
    FAIL("no error");
  } catch (const RunError& e) {
    CHECK_MESSAGE(Has(e.what(), "linear_solver = \"sparse\""), e.what());
    CHECK_MESSAGE(Has(e.what(), "component 'p' (test_chain) gives no Jacobian pattern"), e.what());
  }
}

TEST_CASE("sparse jacobian: a pattern with a row outside the block's states is refused, naming the component") {
  const Compiled bad = Compile(Chain("auto", "{\"bad_row\": 6}"));
  try {
    RunCompiled(bad, {"p.y"});
    FAIL("no error");
  } catch (const RunError& e) {
    CHECK_MESSAGE(Has(e.what(), "component 'p' (test_chain): jacobian_pattern: row 6 of column 0 is outside its 6 states"),
                  e.what());
  }
}

TEST_CASE("sparse jacobian: an unknown simulation.linear_solver is refused with the key and the choices") {
  const std::string m = CompileError(Chain("klu"));
  CHECK_MESSAGE(Has(m, "test.json:1:"), m);
  CHECK_MESSAGE(Has(m, "unknown linear_solver 'klu' (known: auto, dense, sparse)"), m);
}

// Both ways: every entry a perturbation changes is listed (else the Jacobian is wrong), and every
// listed entry changes at some state (else LU work and colours are wasted: the first pattern listed
// 3058 entries, five times the true 6xx, and cost half the run time). For every feed layer.
TEST_CASE("sparse jacobian: the BSM1 pattern is exactly what a perturbation changes, for every feed layer") {
  for (int feed = 1; feed <= num::kSettlerLayers; ++feed) {
    CAPTURE(feed);
    num::Bsm1Layout layout;
    layout.settler.feed_layer = feed;
    num::Bsm1Plant plant{num::Asm1Parameters{}, layout};
    std::vector<int32_t> cp, rows;
    num::Bsm1JacobianPattern(feed, cp, rows);
    REQUIRE(cp.size() == num::kBsm1States + 1);
    std::vector<char> found(rows.size(), 0);
    std::vector<double> x(num::kBsm1States), f0(num::kBsm1States), f1(num::kBsm1States);
    double u[num::kBsm1InfluentSize];
    num::Bsm1ConstantInfluent(u);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> scale(0.5, 1.5), layer_tss(5.0, 8000.0);
    // Around the steady state, then with random layer TSS too: which of two layers' fluxes is
    // the smaller, and whether a layer exceeds X_t, decide which neighbour a layer reads.
    for (int trial = 0; trial < 12; ++trial) {
      num::Bsm1ReferenceSteadyState(x.data());
      if (trial > 0)
        for (double& v : x) v *= scale(rng);
      if (trial >= 4)
        for (int j = 0; j < num::kSettlerLayers; ++j) x[num::kBsm1TssOffset + j] = layer_tss(rng);
      REQUIRE(plant.Derivatives(x.data(), u, f0.data()));
      for (int j = 0; j < num::kBsm1States; ++j) {
        const double keep = x[j];
        x[j] += 1e-6 * std::max(std::fabs(keep), 1.0);
        REQUIRE(plant.Derivatives(x.data(), u, f1.data()));
        x[j] = keep;
        for (int i = 0; i < num::kBsm1States; ++i) {
          const auto at = std::lower_bound(rows.begin() + cp[j], rows.begin() + cp[j + 1], i);
          const bool listed = at != rows.begin() + cp[j + 1] && *at == i;
          if (listed && (f1[i] != f0[i] || i == j)) found[at - rows.begin()] = 1;
          if (f1[i] == f0[i]) continue;
          CHECK_MESSAGE(listed, "d xdot[" << i << "] / d x[" << j << "] changes but is not in the pattern");
        }
      }
    }
    for (int j = 0; j < num::kBsm1States; ++j)
      for (int k = cp[j]; k < cp[j + 1]; ++k)
        CHECK_MESSAGE(found[k], "x[" << j << "] is listed for xdot[" << rows[k] << "] but never changes it");
  }
}

TEST_CASE("sparse jacobian: BSM1 through the runtime, one day of dry weather, sparse as dense") {
  const std::string root = CICADA_SOURCE_DIR;
  auto load = [&](const std::string& solver) {
    RunOptions ro;
    ro.quiet = true;
    ro.overrides = {"simulation.t_end=1", "simulation.linear_solver=\"" + solver + "\"",
                    "components.influent.params.file=\"" + root + "/configs/data/bsm1/dryinfluent.csv\""};
    return std::make_unique<Experiment>(LoadExperiment(root + "/configs/bsm1_open_loop_dry.json", ro, Registry()));
  };
  const std::vector<std::string> cols = {"plant.sensors[0]", "plant.sensors[1]", "plant.sensors[2]", "plant.sensors[3]"};
  const auto de = load("dense"), se = load("auto");
  Run dense = RunPlan(de->plan, {"plant.sensors"});
  Run sparse = RunPlan(se->plan, {"plant.sensors"});
  REQUIRE(dense.outcome.reason == Outcome::Completed);
  REQUIRE(sparse.outcome.reason == Outcome::Completed);
  CHECK(dense.solver == "dense");
  CHECK(sparse.solver == "sparse");
  CHECK(MaxRelativeDifference(*sparse.ts, *dense.ts, cols) < 1e-3);
}
