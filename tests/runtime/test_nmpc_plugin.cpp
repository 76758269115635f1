// The nmpc controller plugin over model services (docs/nmpc.md, "The plugin"): the true-model CSTR
// NMPC config holds the unstable set point cA = 0.4; swapping the models is a JSON edit (the three
// configs differ only there, and --set swaps them); validation names the component and the key.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/runtime/optimizer_driver.hpp"
#include "support.hpp"

using namespace test;

namespace {

std::string Repo() { return CICADA_SOURCE_DIR; }
std::string ConfigPath(const std::string& name) { return Repo() + "/configs/" + name; }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Json Load(const std::string& name) { return JsonDocument::Load(ConfigPath(name)).root(); }

// A config without what may differ between its model variants.
Json WithoutModels(Json j) {
  j.erase("name");
  j.erase("description");
  j["components"]["ctrl"].erase("models");
  return j;
}

double Mae(const std::vector<double>& r, const std::vector<double>& y, size_t from = 1) {
  double s = 0;
  for (size_t k = from; k < r.size(); ++k) s += std::fabs(r[k] - y[k]);
  return s / static_cast<double>(r.size() - from);
}

}  // namespace

TEST_CASE("nmpc plugin: the true-model CSTR NMPC drives cA from 0.1 to the unstable 0.4 and holds it") {
  const Ran r = Simulate(JsonDocument::Load(ConfigPath("nmpc_cstr_true.json")).root().dump());
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto ca = r.ts->Column("plant.cA"), ref = r.ts->Column("setpoint.r"), tj = r.ts->Column("ctrl.u");
  REQUIRE(ca.size() == 201);
  CHECK(ca[0] == doctest::Approx(0.1));
  // Measured 0.0368 (docs/results/tables_18_22_nmpc.md); the bound leaves a 36 % margin.
  CHECK(Mae(ref, ca) < 0.05);
  for (size_t k = 160; k < ca.size(); ++k) CHECK(std::fabs(ca[k] - 0.4) < 1e-6);  // last 20 s, unstable state
  CHECK(tj.back() == doctest::Approx(182.685).epsilon(1e-4));
  CHECK(r.ts->Column("ctrl.failures").back() == 0);
  CHECK(r.ts->Column("ctrl.solves").back() == 201);
  // yhat(k+1|k), the true model's one-step prediction along the applied Tj(k), is the next sample
  // (cstr_model's step against the plant's CVODE at rtol 1e-10).
  const auto ph = r.ts->Column("ctrl.yhat[0]"), th = r.ts->Column("ctrl.yhat[1]"), temp = r.ts->Column("plant.T");
  for (size_t k = 0; k + 1 < ca.size(); ++k) {
    CHECK(ph[k] == doctest::Approx(ca[k + 1]).epsilon(1e-7));
    CHECK(th[k] == doctest::Approx(temp[k + 1]).epsilon(1e-7));
  }
}

TEST_CASE("nmpc plugin: the true-model NARX NMPC tracks the sine with the reference previewed over Hp") {
  const Ran r = Simulate(JsonDocument::Load(ConfigPath("nmpc_narx_true.json")).root().dump());
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto y = r.ts->Column("plant.y"), ref = r.ts->Column("reference.r");
  REQUIRE(y.size() == 401);
  // Measured 0.00226 with sine's 'ahead' (r(k+1..k+10)); 0.0746 with r(k+1) held over Hp.
  CHECK(Mae(ref, y) < 0.003);
  CHECK(r.ts->Column("ctrl.failures").back() == 0);
  CHECK(r.ts->Column("ctrl.m0.rmse").back() < 1e-12);  // the true model predicts exactly
}

TEST_CASE("nmpc plugin: the true, ASFM and offline configs differ only in the models") {
  for (const char* plant : {"cstr", "narx"}) {
    const std::string p = plant;
    const Json t = WithoutModels(Load("nmpc_" + p + "_true.json"));
    CHECK(WithoutModels(Load("nmpc_" + p + "_asfm.json")) == t);
    CHECK(WithoutModels(Load("nmpc_" + p + "_offline.json")) == t);
  }
}

TEST_CASE("nmpc plugin: --set swaps the true CSTR model for the offline networks, with another result") {
  const std::string dir = TempDir("nmpc_swap");
  const Json off = Load("nmpc_cstr_offline.json")["components"]["ctrl"]["models"];
  CommandResult r = Cli("run configs/nmpc_cstr_true.json --out '" + dir + "/off' --quiet --set simulation.t_end=5"
                        " --set 'components.ctrl.models=" + off.dump() + "'", Repo());
  INFO(r.output);
  REQUIRE(r.status == 0);
  const Json resolved = JsonDocument::Load(dir + "/off/config.resolved.json").root();
  CHECK(resolved["components"]["ctrl"]["models"]["m0"]["type"] == "rbf_model");
  // Resolved against the config's folder, recorded absolute (docs/experiments.md, "Relative paths").
  CHECK(resolved["components"]["ctrl"]["models"]["m1"]["params"]["file"] == Repo() + "/configs/models/nmpc/cstr_t.json");
  CommandResult t = Cli("run configs/nmpc_cstr_true.json --out '" + dir + "/true' --quiet --set simulation.t_end=5", Repo());
  REQUIRE(t.status == 0);
  CHECK(ReadFile(dir + "/off/timeseries.csv") != ReadFile(dir + "/true/timeseries.csv"));
}

TEST_CASE("nmpc plugin: validation names the component and the key") {
  auto error = [](const std::string& set) {
    CommandResult r = Cli("validate configs/nmpc_cstr_true.json " + set, Repo());
    CHECK(r.status == 2);
    return r.output;
  };
  std::string e = error("--set components.ctrl.params.hu=15");
  CHECK(e.find("component 'ctrl' (nmpc2)") != std::string::npos);
  CHECK(e.find("the control horizon Hu = 15 exceeds the prediction horizon Hp = 14") != std::string::npos);
  e = error("--set 'components.ctrl.params.mu_sequence=\"1 1 1 1 1 1 1 1 1 1 1 1 2 1\"'");
  CHECK(e.find("mu must be non-decreasing") != std::string::npos);
  // A model whose input count does not fit the layout: the slot's width comes from m0_inputs.
  e = error("--set components.ctrl.params.m0_inputs=2");
  CHECK(e.find("parameter 'm0_inputs'") != std::string::npos);
  CHECK(e.find("has 2 inputs; its regressor in the layout has 3 entries") != std::string::npos);
  // A model of another size than the slot (and so the layout) says: the NARX map in the cA slot.
  e = error("--set components.ctrl.models.m0.type=narx_model --set 'components.ctrl.models.m0.params={}'");
  CHECK(e.find("model slot 'm0' takes 3 input(s) and 1 output(s), but its model (narx_model) has 5 and 1") !=
        std::string::npos);
  // The layout itself, named by model and token.
  e = error("--set 'components.ctrl.params.layout=\"y0 <- u0@1 y0@1 y1@1; y1 <- u0@1 x0@1 y1@1\"'");
  CHECK(e.find("parameter 'layout': model 1") != std::string::npos);
  CHECK(e.find("'x0@1' is not an entry") != std::string::npos);
  // A layout with one model for a controller with two slots.
  e = error("--set 'components.ctrl.params.layout=\"y0 y1 <- u0@1 y0@1 y1@1\"'");
  CHECK(e.find("has 1 model(s); nmpc2 predicts with 2") != std::string::npos);
}

TEST_CASE("nmpc plugin: the excitation adds a seeded test signal to u for its samples, within the u bounds") {
  Json cfg = Load("nmpc_cstr_true.json");
  cfg["simulation"]["t_end"] = 10.0;
  const Ran base = Simulate(cfg.dump());
  Json& p = cfg["components"]["ctrl"]["params"];
  p["excitation_amplitude"] = Json::array({60.0});
  p["excitation_samples"] = 6;
  p["excitation_hold"] = 2;
  const Ran a = Simulate(cfg.dump());
  p["excitation_seed"] = 7;
  const Ran b = Simulate(cfg.dump());
  p["excitation_samples"] = 0;
  const Ran off = Simulate(cfg.dump());
  REQUIRE(a.outcome.reason == Outcome::Completed);
  const auto u0 = base.ts->Column("ctrl.u"), ua = a.ts->Column("ctrl.u"), ub = b.ts->Column("ctrl.u");
  CHECK(off.ts->Column("ctrl.u") == u0);  // no excitation: the plain controller, bit for bit
  CHECK(ua[0] != u0[0]);                  // the first sample is excited
  CHECK(ua != ub);                        // another seed, another signal
  for (double u : ua) CHECK((u >= 164.0 && u <= 350.0));
  // The NMPC moves at most 10 K a sample (Table 21) and the test signal on top at most 60 K, so an
  // excited step can exceed the move bound; after the excitation the move bound holds again.
  bool beyond = false;
  for (size_t k = 1; k < 6; ++k) beyond |= std::fabs(ua[k] - ua[k - 1]) > 10.0 + 1e-9;
  CHECK(beyond);
  for (size_t k = 7; k < ua.size(); ++k) CHECK(std::fabs(ua[k] - ua[k - 1]) <= 10.0 + 1e-9);
  CHECK(a.ts->Column("ctrl.solves").back() == 21);
}

TEST_CASE("nmpc plugin: PSO tunes the NMPC's horizons and weights (group nmpc), the best re-evaluates to its fitness") {
  RunOptions ro;
  ro.quiet = true;
  Experiment e = LoadExperiment(ConfigPath("nmpc_narx_tune_reduced.json"), ro, Registry());
  std::vector<std::string> names;
  for (const auto& t : e.plan.tunables) {
    names.push_back(t.name);
    CHECK(t.group_name == "nmpc");
  }
  CHECK(names == std::vector<std::string>{"ctrl.hp", "ctrl.hu", "ctrl.mu", "ctrl.rho"});
  const Json m = RunExperiment(e, TempDir("nmpc_tune"), ro);
  CHECK(m["evaluations"] == 12);
  CHECK(m["best_run"]["reason"] == "completed");
  const double best = m["best_fitness"].get<double>();
  REQUIRE(std::isfinite(best));
  // Re-run the best candidate as a simulation: the same MAE (a deterministic run).
  Json cfg = Load("nmpc_narx_tune_reduced.json");
  cfg["task"] = Json{{"kind", "simulate"}};
  Json& p = cfg["components"]["ctrl"]["params"];
  const Ran hand = Simulate(cfg.dump());  // Table 17's hp = 10, hu = 8, mu = 1.65, rho = 0.7
  for (const char* k : {"hp", "hu"}) p[k] = static_cast<int>(m["best_parameters_flat"][std::string("ctrl.") + k].get<double>());
  for (const char* k : {"mu", "rho"}) p[k] = m["best_parameters_flat"][std::string("ctrl.") + k].get<double>();
  const Ran r = Simulate(cfg.dump());
  REQUIRE(r.outcome.reason == Outcome::Completed);
  CHECK(Mae(r.ts->Column("reference.r"), r.ts->Column("plant.y")) == doctest::Approx(best).epsilon(1e-12));
  // As it came out with seed 1: 0.00366 tuned against 0.00461 by hand (docs/nmpc.md, "Tuning the NMPC").
  CHECK(best < Mae(hand.ts->Column("reference.r"), hand.ts->Column("plant.y")));
}

namespace {

// A CSTR NMPC config for t_end seconds, its model files' paths made absolute (the configs name
// them from their own folder, configs/).
Json CstrRun(const std::string& name, double t_end) {
  Json j = Load(name);
  j["simulation"]["t_end"] = t_end;
  for (const char* m : {"m0", "m1"}) {
    Json& p = j["components"]["ctrl"]["models"][m]["params"];
    for (const char* key : {"initial_model", "initial_data", "file"})
      if (p.contains(key)) p[key] = Repo() + "/configs/" + p[key].get<std::string>();
  }
  return j;
}

}  // namespace

// Issue 28: the adaptive NMPC with its own universe and the affine tail (and offset-free
// prediction) moves cA past 0.3 within 20 s (measured 0.345 at 18 s), where the printed Table 22
// setting stalls near 0.22 (the hot-branch state at its box's Tj floor).
TEST_CASE("nmpc plugin: the adaptive ASFM-NMPC with the issue 28 options leaves the printed setting's stall") {
  const Ran printed = Simulate(CstrRun("nmpc_cstr_asfm.json", 20).dump());
  const Ran adaptive = Simulate(CstrRun("nmpc_cstr_asfm_adaptive.json", 20).dump());
  REQUIRE(printed.outcome.reason == Outcome::Completed);
  REQUIRE(adaptive.outcome.reason == Outcome::Completed);
  const auto ca_printed = printed.ts->Column("plant.cA"), ca = adaptive.ts->Column("plant.cA");
  CHECK(*std::max_element(ca_printed.begin(), ca_printed.end()) < 0.26);
  CHECK(*std::max_element(ca.begin(), ca.end()) > 0.3);
  // offset_free reaches the solver: without it the same run plans other inputs.
  Json plain = CstrRun("nmpc_cstr_asfm_adaptive.json", 20);
  plain["components"]["ctrl"]["params"]["offset_free"] = false;
  const Ran without = Simulate(plain.dump());
  REQUIRE(without.outcome.reason == Outcome::Completed);
  CHECK(without.ts->Column("ctrl.u") != adaptive.ts->Column("ctrl.u"));
  // The asfm_model service evaluates the tail: its one-step prediction yhat(k+1|k) (no d without
  // offset_free) meets the next sample on the pre-trained lower branch (measured 0.0028 mol/l at most).
  const auto yhat = without.ts->Column("ctrl.yhat[0]"), ca_without = without.ts->Column("plant.cA");
  for (size_t k = 0; k < 8; ++k) CHECK(std::fabs(yhat[k] - ca_without[k + 1]) < 0.005);
}

// Issue 28, reference shaping: the adaptive config with a rate-limited set point (0.003 mol/l per
// sample; nmpc_cstr_asfm_gradual.json, pre-training seed 1) follows the ramp to cA = 0.4 without
// passing it and is within 0.01 of it from 60 s (measured: from 48.5 s); without the limit the
// same NMPC passes the set point and the reaction extinguishes (cA 0.84 at 30 s). The reference
// trajectory alpha = 0.97 instead also stays below 0.405 (measured 0.400).
TEST_CASE("nmpc plugin: a rate-limited set point leads the adaptive ASFM-NMPC to the unstable 0.4 without extinction") {
  const Ran gradual = Simulate(CstrRun("nmpc_cstr_asfm_gradual.json", 80).dump());
  Json plain = CstrRun("nmpc_cstr_asfm_gradual.json", 40);
  plain["components"]["ctrl"]["params"]["reference_rate"] = Json::array({0.0, 0.0});
  const Ran direct = Simulate(plain.dump());
  plain["components"]["ctrl"]["params"]["reference_filter"] = 0.97;
  const Ran filtered = Simulate(plain.dump());
  REQUIRE(gradual.outcome.reason == Outcome::Completed);
  REQUIRE(direct.outcome.reason == Outcome::Completed);
  REQUIRE(filtered.outcome.reason == Outcome::Completed);
  const auto t = gradual.ts->Column("t"), ca = gradual.ts->Column("plant.cA");
  const auto ca_direct = direct.ts->Column("plant.cA"), ca_filtered = filtered.ts->Column("plant.cA");
  CHECK(*std::max_element(ca_direct.begin(), ca_direct.end()) > 0.6);
  CHECK(*std::max_element(ca_filtered.begin(), ca_filtered.end()) < 0.405);
  CHECK(*std::max_element(ca.begin(), ca.end()) < 0.405);
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= 60.0) CHECK(std::fabs(ca[k] - 0.4) <= 0.01);
}
