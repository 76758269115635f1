// Model services (ABI 1.4, docs/model-services.md): a controller predicts through a model slot
// the config fills; the model type is a JSON edit; each graph instance has its own models; the
// host records each slot's centres and a-priori RMSE; validation names component, slot and key.
#include <algorithm>
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "cicada/runtime/optimizer_driver.hpp"
#include "support.hpp"

using namespace test;

namespace {

// y = 2 r, r a sine in [-1, 1]; test_predictor predicts y from r through slot m, and learns.
std::string Config(const std::string& model, const std::string& extra_top = "") {
  return "{" + extra_top +
         "\"components\": {\"src\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
         " \"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 2}},"
         " \"ctrl\": {\"type\": \"test_predictor\", \"params\": {\"learn\": true}, \"models\": {\"m\": " + model + "}}},"
         " \"connections\": [\"src.r -> g.u\", \"src.r -> ctrl.x\", \"g.y -> ctrl.target\"],"
         " \"simulation\": {\"t_end\": 200, \"dt\": 1}}";
}

const char* kAsfm = "{\"type\": \"asfm_model\", \"params\": {\"fuzzy_sets\": 12, \"n_s\": 50, \"n_d\": 500}}";

// One centre at the middle of [-1, 1], weight 1: y = phi(|r| / 2) = (r/2)^2 log(1 + |r|/2).
std::string OneCentreModel(const std::string& dir, int inputs = 1) {
  std::string mins, maxs, centre;
  for (int i = 0; i < inputs; ++i) {
    mins += std::string(i ? "," : "") + "-1";
    maxs += std::string(i ? "," : "") + "1";
    centre += std::string(i ? "," : "") + "0.5";
  }
  const std::string path = dir + "/one_centre.json";
  WriteFile(path, "{\"format\":\"cicada.rbf\",\"version\":1,\"activation\":\"thin_plate_log1p\",\"fuzzy_sets\":0,\"outputs\":1,"
                  "\"input_min\":[" + mins + "],\"input_max\":[" + maxs + "],\"centres\":[[" + centre +
                      "]],\"weights\":[[1]]}");
  return path;
}

// The ConfigError of loading a config (written to a file, so configure checks run too), or "".
std::string LoadError(const std::string& cfg, const std::string& name) {
  const std::string dir = TempDir(name);
  WriteFile(dir + "/c.json", cfg);
  try {
    LoadExperiment(dir + "/c.json", RunOptions{}, Registry());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("model services: a controller learns through its slot, the host logs centres and a-priori RMSE") {
  Ran r = Simulate(Config(kAsfm));
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto yhat = r.ts->Column("ctrl.yhat"), y = r.ts->Column("g.y");
  const auto centres = r.ts->Column("ctrl.m.centres"), rmse = r.ts->Column("ctrl.m.rmse");
  CHECK(centres.front() == 0);
  CHECK(centres.back() >= 2);
  CHECK(std::fabs(yhat.back() - y.back()) < 0.05);
  CHECK(r.ts->Column("ctrl.has_jacobian").back() == 1);
  // The host's RMSE after the learn at step k (logged at k + 1) is that of the controller's own
  // a-priori predictions yhat(0..k): it predicted before learning, with the same model.
  double sse = 0;
  for (size_t k = 0; k + 1 < yhat.size(); ++k) {
    sse += (y[k] - yhat[k]) * (y[k] - yhat[k]);
    CHECK(rmse[k + 1] == doctest::Approx(std::sqrt(sse / (k + 1))).epsilon(1e-12));
  }
  CHECK(rmse.front() == 0);  // no sample yet
}

TEST_CASE("model services: swapping the model type is a JSON edit, with different results") {
  const std::string dir = TempDir("swap");
  const std::string rbf = "{\"type\": \"rbf_model\", \"params\": {\"file\": \"" + OneCentreModel(dir) + "\"}}";
  Ran a = Simulate(Config(kAsfm)), b = Simulate(Config(rbf)),
      c = Simulate(Config("{\"type\": \"test_square_model\"}"));
  REQUIRE(b.outcome.reason == Outcome::Completed);
  REQUIRE(c.outcome.reason == Outcome::Completed);
  const auto r = b.ts->Column("src.r"), yb = b.ts->Column("ctrl.yhat"), db = b.ts->Column("ctrl.dydx");
  const auto yc = c.ts->Column("ctrl.yhat"), dc = c.ts->Column("ctrl.dydx");
  for (size_t k = 0; k < r.size(); ++k) {
    const double mu = std::fabs(r[k]) / 2;
    CHECK(yb[k] == doctest::Approx(mu * mu * std::log1p(mu)).epsilon(1e-13));  // offline: never learns
    // d/dr of phi(|r|/2): (r/4) (2 log(1 + mu) + mu / (1 + mu)), analytic.
    CHECK(db[k] == doctest::Approx(r[k] / 4 * (2 * std::log1p(mu) + mu / (1 + mu))).epsilon(1e-12));
    CHECK(yc[k] == doctest::Approx(r[k] * r[k]).epsilon(1e-15));
    CHECK(dc[k] == doctest::Approx(2 * r[k]).epsilon(1e-8).scale(1));  // the SDK's central differences
  }
  CHECK(b.ts->Column("ctrl.m.centres").back() == 1);
  CHECK(b.ts->Column("ctrl.m.rmse").back() > 0.5);  // recorded for an offline model too
  CHECK(c.ts->Column("ctrl.m.centres").back() == -1);  // a model without a size
  CHECK(c.ts->Column("ctrl.has_jacobian").back() == 0);
  CHECK(a.ts->Column("ctrl.yhat").back() != yb.back());
}

TEST_CASE("model services: --set swaps the model on the command line, config.resolved.json shows it") {
  const std::string dir = TempDir("swapcli");
  WriteFile(dir + "/c.json", Config(kAsfm));
  CommandResult r = Cli("run '" + dir + "/c.json' --out '" + dir + "/out' --quiet"
                        " --set components.ctrl.models.m.type=test_square_model"
                        " --set 'components.ctrl.models.m.params={\"inputs\": 1}'");
  INFO(r.output);
  REQUIRE(r.status == 0);
  const Json resolved = JsonDocument::Load(dir + "/out/config.resolved.json").root();
  CHECK(resolved["components"]["ctrl"]["models"]["m"]["type"] == "test_square_model");
  CHECK(resolved["components"]["ctrl"]["models"]["m"]["params"]["inputs"] == 1);
  // The asfm run resolves every default of the model's parameters.
  CommandResult a = Cli("run '" + dir + "/c.json' --out '" + dir + "/out2' --quiet");
  REQUIRE(a.status == 0);
  const Json ra = JsonDocument::Load(dir + "/out2/config.resolved.json").root();
  CHECK(ra["components"]["ctrl"]["models"]["m"]["params"]["lambda"] == 1.0);
  CHECK(ra["components"]["ctrl"]["models"]["m"]["params"]["fuzzy_sets"] == 12);
}

TEST_CASE("model services: each worker has its own online model, 1 and 2 threads agree bit for bit") {
  // Tune the plant gain k against the learned prediction: every candidate runs an ASFM model that
  // learns online. A model shared between workers would learn from both at once.
  const std::string dir = TempDir("threads");
  std::string cfg = Config(kAsfm);
  cfg.insert(cfg.rfind('}'), ", \"task\": {\"kind\": \"tune\", \"objective\": {\"metric\": \"sae\", \"reference\": \"g.y\", "
                             "\"output\": \"ctrl.yhat\"}, \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 8, "
                             "\"generations\": 4}}, \"tunables\": {\"only\": [\"g.k\"], \"bounds\": {\"g.k\": [0.5, 3]}}, "
                             "\"max_evaluations\": 32, \"seed\": 3}");
  WriteFile(dir + "/c.json", cfg);
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 1;
  Json a = RunExperiment(LoadExperiment(dir + "/c.json", ro, Registry()), dir + "/t1", ro);
  ro.threads = 2;
  Json b = RunExperiment(LoadExperiment(dir + "/c.json", ro, Registry()), dir + "/t2", ro);
  CHECK(b["threads"] == 2);
  CHECK(a["evaluations"] == 32);
  CHECK(a["best_fitness"].get<double>() == b["best_fitness"].get<double>());
  CHECK(a["best_parameters_flat"] == b["best_parameters_flat"]);
}

TEST_CASE("model services: validation names the component, the slot and the key") {
  const std::string dir = TempDir("valid");
  // An unknown slot, with a hint; a missing slot.
  std::string cfg = Config(kAsfm);
  cfg.replace(cfg.find("{\"m\": "), 6, "{\"mm\": ");
  std::string e = CompileError(cfg);
  CHECK(e.find("test.json:1:" + std::to_string(cfg.find("\"mm\": ") + 7)) != std::string::npos);  // at the entry
  CHECK(e.find("unknown model slot 'mm' of component 'ctrl' (test_predictor) (did you mean 'm'?)") != std::string::npos);
  CHECK(e.find("needs a model for its slot 'm'") != std::string::npos);
  // A component that is not a model; a model without the service (a 1.3 table); an unknown type.
  e = CompileError(Config("{\"type\": \"pid\"}"));
  CHECK(e.find("'pid' is a controller, not a model: slot 'm' of component 'ctrl'") != std::string::npos);
  cfg = Config("{\"type\": \"test_square_model_v13\"}");
  e = CompileError(cfg);
  CHECK(e.find("test.json:1:" + std::to_string(cfg.find("\"test_square_model_v13\"") + 1)) != std::string::npos);
  CHECK(e.find("model type 'test_square_model_v13'") != std::string::npos);
  CHECK(e.find("offers no model service") != std::string::npos);
  e = CompileError(Config("{\"type\": \"asfm_modle\"}"));
  CHECK(e.find("unknown model type 'asfm_modle' for slot 'm'") != std::string::npos);
  CHECK(e.find("did you mean 'asfm_model'") != std::string::npos);
  // A wrong model parameter, and an unknown key in the slot entry.
  cfg = Config("{\"type\": \"asfm_model\", \"params\": {\"fuzzy_sets\": 1}, \"param\": {}}");
  e = CompileError(cfg);
  CHECK(e.find("test.json:1:" + std::to_string(cfg.find("1}, \"param\"") + 1)) != std::string::npos);  // at the value
  CHECK(e.find("parameter 'fuzzy_sets' = 1 is outside its bounds") != std::string::npos);
  CHECK(e.find("unknown key 'param' in model slot 'm'") != std::string::npos);
  // A block without slots given models.
  cfg = Config(kAsfm);
  cfg.replace(cfg.find("{\"k\": 2}"), 8, std::string("{\"k\": 2}, \"models\": {\"m\": ") + kAsfm + "}");
  e = CompileError(cfg);
  CHECK(e.find("component 'g' (test_gain) declares no model slots") != std::string::npos);
  // Sizes that do not fit the slot (the model's own sizes, known once it is configured).
  e = LoadError(Config("{\"type\": \"asfm_model\", \"params\": {\"inputs\": 2}}"), "valid_size");
  CHECK(e.find("component 'ctrl' (test_predictor): model slot 'm' takes 1 input(s) and 1 output(s), but its model "
               "(asfm_model) has 2 and 1") != std::string::npos);
  // A model file for another network size: the model's own refusal, named by slot.
  const std::string two = OneCentreModel(dir, 2);
  e = LoadError(Config("{\"type\": \"rbf_model\", \"params\": {\"file\": \"" + two + "\"}}"), "valid_file");
  CHECK(e.find("component 'ctrl' (test_predictor), slot 'm': model 'ctrl.m' (rbf_model) refuses its parameters") !=
        std::string::npos);
  CHECK(e.find("the network has 2 inputs") != std::string::npos);
  // The controller's own refusal of what the model offers (bind_models).
  std::string offline = Config("{\"type\": \"rbf_model\", \"params\": {\"file\": \"" + OneCentreModel(dir) + "\"}}");
  offline.replace(offline.find("{\"learn\": true}"), 15, "{\"need_learning\": true}");
  e = LoadError(offline, "valid_bind");
  CHECK(e.find("component 'ctrl' (test_predictor) refuses its models: slot 'm' needs a model that learns") !=
        std::string::npos);
}

TEST_CASE("model services: a plugin built for ABI 1.3 still loads and runs as a block") {
  const BlockFactory* f = Registry().FindBlock("test_square_model_v13");
  REQUIRE(f);
  CHECK(CICADA_ABI_MINOR_OF(f->api->abi_version) == 3);
  CHECK_FALSE(CICADA_HAS_FIELD(f->api, cicada_block_api, model_sizes));
  Ran r = Simulate(
      "{\"components\": {\"src\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
      " \"sq\": {\"type\": \"test_square_model_v13\"}},"
      " \"connections\": [\"src.r -> sq.x\"], \"simulation\": {\"t_end\": 20, \"dt\": 1}}");
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto x = r.ts->Column("src.r"), y = r.ts->Column("sq.y");
  CHECK(y.back() == doctest::Approx(x.back() * x.back()));
}

TEST_CASE("model services: asfm_model starts from initial data, learned in order at init") {
  const std::string dir = TempDir("initial");
  std::string csv = "r,y\n";
  for (int k = 0; k < 50; ++k) csv += std::to_string(std::sin(0.37 * k)) + "," + std::to_string(2 * std::sin(0.37 * k)) + "\n";
  WriteFile(dir + "/data.csv", csv);
  const std::string with = "{\"type\": \"asfm_model\", \"params\": {\"fuzzy_sets\": 12, \"n_s\": 50, \"initial_data\": \"" +
                           dir + "/data.csv\"}}";
  Ran a = Simulate(Config(with)), b = Simulate(Config(kAsfm));
  REQUIRE(a.outcome.reason == Outcome::Completed);
  CHECK(a.ts->Column("ctrl.m.centres").front() >= 2);  // at t = 0, before any learn in the loop
  CHECK(b.ts->Column("ctrl.m.centres").front() == 0);
  const auto ya = a.ts->Column("ctrl.yhat"), y = a.ts->Column("g.y");
  CHECK(std::fabs(ya[10] - y[10]) < 0.05);  // already a good model
  WriteFile(dir + "/bad.csv", "r\n0.5\n");
  const std::string e = LoadError(Config("{\"type\": \"asfm_model\", \"params\": {\"initial_data\": \"" + dir + "/bad.csv\"}}"),
                                  "initial_bad");
  CHECK(e.find("slot 'm': model 'ctrl.m' (asfm_model) refuses its parameters: parameter 'initial_data'") != std::string::npos);
  CHECK(e.find("has 1 columns; inputs + outputs = 2 expected") != std::string::npos);
}

TEST_CASE("model services: clip_inputs evaluates rbf_model and asfm_model at the regressor clipped to the box") {
  // The sine runs over [-2, 2], the networks' box is [-1, 1]: outside it the clipped model is flat.
  const std::string dir = TempDir("clip");
  auto wide = [](std::string cfg) {
    const std::string from = "\"params\": {\"period\": 40}";
    return cfg.replace(cfg.find(from), from.size(), "\"params\": {\"period\": 40, \"amplitude\": 2}");
  };
  const std::string rbf = "{\"type\": \"rbf_model\", \"params\": {\"file\": \"" + OneCentreModel(dir) + "\"";
  Ran c = Simulate(wide(Config(rbf + ", \"clip_inputs\": true}}"))), p = Simulate(wide(Config(rbf + "}}")));
  REQUIRE(c.outcome.reason == Outcome::Completed);
  REQUIRE(p.outcome.reason == Outcome::Completed);
  const auto r = c.ts->Column("src.r"), y = c.ts->Column("ctrl.yhat"), d = c.ts->Column("ctrl.dydx");
  const auto yp = p.ts->Column("ctrl.yhat");
  int outside = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    const double mu = std::fabs(std::clamp(r[k], -1.0, 1.0)) / 2;
    CHECK(y[k] == doctest::Approx(mu * mu * std::log1p(mu)).epsilon(1e-13));
    if (std::fabs(r[k]) > 1) {
      ++outside;
      CHECK(d[k] == 0.0);
      CHECK(yp[k] > y[k]);  // unclipped, the thin plate keeps growing
    }
  }
  CHECK(outside > 50);
  // An asfm_model over [-1, 1] that learns y = 2 r: its Jacobian is 0 outside the box when clipped.
  const std::string asfm = "{\"type\": \"asfm_model\", \"params\": {\"fuzzy_sets\": 12, \"n_s\": 50, \"clip_inputs\": true}}";
  Ran a = Simulate(wide(Config(asfm)));
  REQUIRE(a.outcome.reason == Outcome::Completed);
  const auto ra = a.ts->Column("src.r"), da = a.ts->Column("ctrl.dydx");
  int beyond = 0, flat = 0, inside = 0, sloped = 0;
  for (size_t k = 20; k < ra.size(); ++k) {
    if (std::fabs(ra[k]) > 1) ++beyond, flat += da[k] == 0.0;
    if (std::fabs(ra[k]) < 0.9) ++inside, sloped += da[k] != 0.0;
  }
  CHECK(beyond > 50);
  CHECK(flat == beyond);
  CHECK(inside > 30);
  CHECK(sloped == inside);
}
