// The compare task: equal budgets, statistics that agree with the per-run results, and numbers
// that do not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/numerics/optimization/statistics.hpp"
#include "support.hpp"

using namespace test;

namespace {

Json RunCompareConfig(int threads, const std::string& dir) {
  RunOptions ro;
  ro.quiet = true;
  ro.threads = threads;
  ro.overrides = {"task.runs=4", "task.max_evaluations=120", "task.methods.0.optimizer.params.generations=6",
                  "task.methods.1.optimizer.params.max_evaluations=120", "task.methods.2.optimizer.params.max_evaluations=120"};
  Experiment e = LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json", ro, Registry());
  return RunExperiment(e, dir, ro);
}

}  // namespace

TEST_CASE("compare: equal budgets, consistent statistics, and thread-count independence") {
  std::string d1 = TempDir("cmp1"), d2 = TempDir("cmp2");
  Json a = RunCompareConfig(1, d1 + "/out");
  Json b = RunCompareConfig(2, d2 + "/out");
  REQUIRE(a["methods"].size() == 3);
  for (size_t k = 0; k < 3; ++k) {
    const Json& m = a["methods"][k];
    REQUIRE(m["runs"].size() == 4);
    std::vector<double> finals;
    for (auto& r : m["runs"]) {
      CHECK(r["evaluations"].get<long>() <= 120);
      finals.push_back(r["best_fitness"].get<double>());
    }
    cicada::numerics::Summary s = cicada::numerics::Summarise(finals);
    CHECK(m["mean"].get<double>() == doctest::Approx(s.mean));
    CHECK(m["std"].get<double>() == doctest::Approx(s.std));
    CHECK(m["best"].get<double>() == s.best);
    // Same seeds whatever the thread count: identical per-run results.
    for (size_t r = 0; r < 4; ++r) {
      CHECK(m["runs"][r]["seed"] == b["methods"][k]["runs"][r]["seed"]);
      CHECK(m["runs"][r]["best_fitness"].get<double>() == b["methods"][k]["runs"][r]["best_fitness"].get<double>());
    }
  }
  CHECK_FALSE(a["methods"][0].contains("student"));  // the reference
  REQUIRE(a["methods"][1].contains("welch"));
  // Runs of one method get distinct seeds.
  CHECK(a["methods"][0]["runs"][0]["seed"] != a["methods"][0]["runs"][1]["seed"]);
  std::ifstream md(d1 + "/out/comparison.md");
  std::stringstream ss;
  ss << md.rdbuf();
  CHECK(ss.str().find("| PSO |") != std::string::npos);
  CHECK(ss.str().find("(reference)") != std::string::npos);
  CHECK(Exists(d1 + "/out/comparison.csv"));
  CHECK(Exists(d1 + "/out/convergence.csv"));
}

TEST_CASE("compare: a budget is required, and the reference must be a method") {
  std::string dir = TempDir("cmpbad");
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = {"task.max_evaluations=0", "task.reference=PSOO"};
  try {
    LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json", ro, Registry());
    FAIL("no error");
  } catch (const ConfigError& e) {
    std::string m = e.what();
    CHECK(m.find("max_evaluations > 0") != std::string::npos);
    CHECK(m.find("unknown reference method 'PSOO'") != std::string::npos);
    CHECK(m.find("did you mean 'PSO'") != std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// Methods that change the graph, tracking metrics of each run's best, fixed-parameter baselines
// and re-evaluation on other graphs (thesis Tables 9/10 and 13-15), on a 2 s lag loop.

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The loop; the plant comes first, so a plant with more outputs moves every other signal.
std::string Loop(const std::string& plant, const std::string& ref, const std::string& ctrl, const std::string& task) {
  return R"({
  "name": "loop",
  "components": {
    "plant": )" + plant + R"(,
    "ref": )" + ref + R"(,
    "ctrl": )" + ctrl + R"(
  },
  "connections": ["ref.r -> ctrl.r", "plant.y -> ctrl.y", "ctrl.u -> plant.u"],
  "simulation": { "t_end": 2.0, "dt": 0.1 },
  "task": )" + task + "\n}\n";
}

const char* kLag = R"({ "type": "lag1", "params": { "tau": 0.5, "gain": 1.5 } })";
const char* kStep = R"({ "type": "step", "params": { "t_step": 0.0 } })";
const char* kPid = R"({ "type": "pid", "params": { "kp": 1.0, "ki": 0.0, "dt": 0.1 } })";

const char* kCompareTask = R"({
    "kind": "compare",
    "objective": { "metric": "sae", "reference": "ref.r", "output": "plant.y" },
    "tracking": [ { "reference": "ref.r", "output": "plant.y" } ],
    "methods": [
      { "name": "P", "optimizer": { "type": "pso", "params": { "swarm_size": 5, "generations": 6 } } },
      { "name": "PI oscillator", "optimizer": { "type": "pso", "params": { "swarm_size": 5, "generations": 6 } },
        "components": { "plant": { "type": "oscillator", "params": { "omega": 2.0, "zeta": 0.8 } },
                        "ctrl": { "params": { "n": 5.0 } } },
        "tunables": { "only": ["ctrl.kp", "ctrl.ki", "ctrl.kd"],
                      "bounds": { "ctrl.kp": [0, 5], "ctrl.ki": [0, 3], "ctrl.kd": [0, 1] } } }
    ],
    "tunables": { "only": ["ctrl.kp", "ctrl.ki"], "bounds": { "ctrl.kp": [0, 5], "ctrl.ki": [0, 3] } },
    "runs": 3,
    "max_evaluations": 30,
    "seed": 5,
    "baselines": [ { "name": "fixed PI", "config": "fixed.json" } ],
    "also_evaluate": [
      { "name": "Sine ref", "components": { "ref": { "type": "sine", "params": { "period": 4.0 } } },
        "baselines": [ { "config": "fixed_sine.json" } ] },
      { "name": "unstable", "components": { "plant": { "params": { "gain": -100.0 } } } }
    ]
  })";

// One simulation of the loop with given components: the SAE of ref.r - plant.y.
double SimulatedSae(const std::string& plant, const std::string& ref, const std::string& ctrl) {
  Compiled c = Compile(Loop(plant, ref, ctrl, "{}"));
  TrackingMetrics m(ResolveTracking(c.plan, *c.doc, "", Json{{"reference", "ref.r"}, {"output", "plant.y"}}));
  GraphInstance g(c.plan);
  REQUIRE(g.Run(&m).reason == Outcome::Completed);
  return m.sae()[0];
}

std::string Gains(double kp, double ki, double kd = 0.0, double n = 20.0) {
  return R"({ "type": "pid", "params": { "kp": )" + Json(kp).dump() + R"(, "ki": )" + Json(ki).dump() +
         R"(, "kd": )" + Json(kd).dump() + R"(, "n": )" + Json(n).dump() + R"(, "dt": 0.1 } })";
}
// Method "PI oscillator"'s plant: the type changed, lag1's gain kept, its tau dropped.
const char* kOscillator = R"({ "type": "oscillator", "params": { "gain": 1.5, "omega": 2.0, "zeta": 0.8 } })";

Json RunFeatures(const std::string& dir, int threads) {
  WriteFile(dir + "/cmp.json", Loop(kLag, kStep, kPid, kCompareTask));
  // The baselines name their components in another order: their signals sit elsewhere.
  WriteFile(dir + "/fixed.json", R"({
  "components": {
    "ctrl": { "type": "pid", "params": { "kp": 2.0, "ki": 1.0, "dt": 0.1 } },
    "ref": { "type": "step", "params": { "t_step": 0.0 } },
    "plant": { "type": "lag1", "params": { "tau": 0.5, "gain": 1.5 } }
  },
  "connections": ["ref.r -> ctrl.r", "plant.y -> ctrl.y", "ctrl.u -> plant.u"],
  "simulation": { "t_end": 2.0, "dt": 0.1 }
})");
  WriteFile(dir + "/fixed_sine.json", Loop(kLag, R"({ "type": "sine", "params": { "period": 4.0 } })", Gains(2.0, 1.0), "{}"));
  RunOptions ro;
  ro.quiet = true;
  ro.threads = threads;
  Experiment e = LoadExperiment(dir + "/cmp.json", ro, Registry());
  return RunExperiment(e, dir + "/out", ro);
}

}  // namespace

TEST_CASE("compare: per-method graphs, tracking of each best, baselines with one-sample p, re-evaluation") {
  const std::string dir = TempDir("cmpfeat");
  const Json a = RunFeatures(dir, 1);
  REQUIRE(a["methods"].size() == 2);
  const Json& p = a["methods"][0];
  const Json& pi = a["methods"][1];
  // Each method tunes its own tunables on its own graph.
  CHECK(pi["tunables"] == Json::array({"ctrl.kp", "ctrl.ki", "ctrl.kd"}));
  CHECK(p["runs"][0]["best_parameters"].size() == 2);
  REQUIRE(pi["runs"][0]["best_parameters"].size() == 3);

  // The override really flies: the oscillator (lag1's tau dropped, gain kept) with the best gains,
  // simulated independently, gives the run's best fitness; so does the re-flight's tracking.
  for (int r = 0; r < 3; ++r) {
    const Json& run = pi["runs"][r];
    const Json& x = run["best_parameters"];
    const double sae = SimulatedSae(kOscillator, kStep, Gains(x["ctrl.kp"], x["ctrl.ki"], x["ctrl.kd"], 5.0));
    CHECK(run["best_fitness"].get<double>() == doctest::Approx(sae).epsilon(1e-12));
    CHECK(run["best_run"]["reason"] == "completed");
    CHECK(run["best_run"]["fitness"].get<double>() == run["best_fitness"].get<double>());
    REQUIRE(run["tracking"].size() == 1);
    CHECK(run["tracking"][0]["sae"][0].get<double>() == doctest::Approx(sae).epsilon(1e-12));
    CHECK(run["tracking"][0]["samples"] == 20);
  }
  // Tracking summary: mean and std over the runs of the re-flown bests.
  for (const Json* m : {&p, &pi}) {
    std::vector<double> sae, ste;
    for (auto& run : (*m)["runs"]) sae.push_back(run["tracking"][0]["sae"][0]), ste.push_back(run["tracking"][0]["ste"]);
    const auto s = cicada::numerics::Summarise(sae), t = cicada::numerics::Summarise(ste);
    const Json& ts = (*m)["tracking_summary"];
    CHECK(ts["completed"] == 3);
    CHECK(ts["sae_mean"][0].get<double>() == doctest::Approx(s.mean));
    CHECK(ts["sae_std"][0].get<double>() == doctest::Approx(s.std));
    CHECK(ts["ste_mean"].get<double>() == doctest::Approx(t.mean));
  }

  // The baseline: flown once with its own parameters, fitness by the compare objective, and a
  // one-sample test of the reference's (P's) runs against it.
  REQUIRE(a["baselines"].size() == 1);
  const Json& b = a["baselines"][0];
  CHECK(b["name"] == "fixed PI");
  const double fixed = SimulatedSae(kLag, kStep, Gains(2.0, 1.0));
  CHECK(b["fitness"].get<double>() == doctest::Approx(fixed).epsilon(1e-12));
  CHECK(b["tracking"][0]["sae"][0].get<double>() == doctest::Approx(fixed).epsilon(1e-12));
  std::vector<double> p_finals;
  for (auto& run : p["runs"]) p_finals.push_back(run["best_fitness"]);
  const auto one = cicada::numerics::OneSampleTTest(p_finals, fixed);
  REQUIRE(one.valid);
  CHECK(b["one_sample"]["p"].get<double>() == doctest::Approx(one.p).epsilon(1e-12));
  const std::string md = ReadFile(dir + "/out/comparison.md");
  CHECK(md.find("| fixed PI | - | - | " + Json(0).dump()) == std::string::npos);  // best is the fitness, not 0
  CHECK(md.find("| fixed PI | - | - |") != std::string::npos);
  CHECK(md.find("(one-sample)") != std::string::npos);
  CHECK(md.find("| SAE[0] | STE |") != std::string::npos);
  CHECK(md.find(" ± ") != std::string::npos);
  const std::string csv = ReadFile(dir + "/out/comparison.csv");
  CHECK(csv.find(",p_one_sample,diverged,sae0_mean,sae0_std,ste_mean,ste_std,evaluations_mean,evaluations_min,evaluations_max\n") != std::string::npos);
  CHECK(csv.find("\nfixed PI,baseline,1,") != std::string::npos);

  // Re-evaluation on the sine reference: each run's best flown there, independently checked.
  REQUIRE(a["also_evaluate"].size() == 2);
  const Json& sine = a["also_evaluate"][0];
  CHECK(sine["table"] == "comparison_sine_ref.md");
  CHECK(Exists(dir + "/out/comparison_sine_ref.md"));
  CHECK(Exists(dir + "/out/comparison_sine_ref.csv"));
  const std::string sine_ref = R"({ "type": "sine", "params": { "period": 4.0 } })";
  std::vector<double> p_sine;
  for (int r = 0; r < 3; ++r) {
    const Json& x = p["runs"][r]["best_parameters"];
    const double v = sine["methods"][0]["runs"][r]["fitness"];
    CHECK(v == doctest::Approx(SimulatedSae(kLag, sine_ref, Gains(x["ctrl.kp"], x["ctrl.ki"]))).epsilon(1e-12));
    p_sine.push_back(v);
  }
  {  // method overrides first, then the entry's: the oscillator on the sine
    const Json& x = pi["runs"][0]["best_parameters"];
    const double v = sine["methods"][1]["runs"][0]["fitness"];
    CHECK(v == doctest::Approx(SimulatedSae(kOscillator, sine_ref, Gains(x["ctrl.kp"], x["ctrl.ki"], x["ctrl.kd"], 5.0)))
                   .epsilon(1e-12));
  }
  const auto ps = cicada::numerics::Summarise(p_sine);
  CHECK(sine["methods"][0]["mean"].get<double>() == doctest::Approx(ps.mean));
  CHECK(sine["methods"][0]["std"].get<double>() == doctest::Approx(ps.std));
  std::vector<double> pi_sine;
  for (auto& run : sine["methods"][1]["runs"]) pi_sine.push_back(run["fitness"]);
  CHECK(sine["methods"][1]["welch"]["p"].get<double>() ==
        doctest::Approx(cicada::numerics::WelchTTest(pi_sine, p_sine).p).epsilon(1e-12));
  REQUIRE(sine["baselines"].size() == 1);
  CHECK(sine["baselines"][0]["name"] == "fixed_sine");
  const double fixed_sine = SimulatedSae(kLag, sine_ref, Gains(2.0, 1.0));
  CHECK(sine["baselines"][0]["fitness"].get<double>() == doctest::Approx(fixed_sine).epsilon(1e-12));
  CHECK(sine["baselines"][0]["one_sample"]["p"].get<double>() ==
        doctest::Approx(cicada::numerics::OneSampleTTest(p_sine, fixed_sine).p).epsilon(1e-12));
  CHECK(ReadFile(dir + "/out/comparison_sine_ref.md").find("| fixed_sine | - | - |") != std::string::npos);

  // An unstable plant: every flight diverges, is penalised and counted.
  const Json& un = a["also_evaluate"][1];
  for (auto& m : un["methods"]) {
    CHECK(m["diverged"] == 3);
    for (auto& run : m["runs"]) {
      CHECK(run["outcome"]["reason"] == "diverged");
      CHECK(run["fitness"].get<double>() >= 1e6);
      CHECK(run["fitness"].get<double>() <= 2e6);
    }
  }
  CHECK(ReadFile(dir + "/out/comparison_unstable.md").find("| 3/3 |") != std::string::npos);

  // The resolved config keeps each method's own tunables.
  const Json resolved = Json::parse(ReadFile(dir + "/out/config.resolved.json"));
  CHECK(resolved["task"]["methods"][1]["tunables_resolved"].size() == 3);
  CHECK(resolved["task"]["baselines"][0]["name"] == "fixed PI");

  // Same numbers on two threads.
  const Json c = RunFeatures(TempDir("cmpfeat2"), 2);
  for (size_t k = 0; k < 2; ++k)
    for (size_t r = 0; r < 3; ++r) {
      CHECK(c["methods"][k]["runs"][r]["best_fitness"] == a["methods"][k]["runs"][r]["best_fitness"]);
      CHECK(c["methods"][k]["runs"][r]["tracking"] == a["methods"][k]["runs"][r]["tracking"]);
      CHECK(c["also_evaluate"][0]["methods"][k]["runs"][r]["fitness"] == a["also_evaluate"][0]["methods"][k]["runs"][r]["fitness"]);
    }
}

namespace {

// The line (1-based) of the first occurrence of `marker` in `text`.
int LineOf(const std::string& text, const std::string& marker) {
  const size_t at = text.find(marker);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// The diagnostic (as "file:line:col: message") whose message contains `what`.
std::string DiagnosticWith(const ConfigError& e, const std::string& what) {
  for (auto& d : e.diagnostics())
    if (d.message.find(what) != std::string::npos) return d.ToString();
  return "";
}

}  // namespace

TEST_CASE("compare: method overrides, baselines and also_evaluate are checked, and located, before anything runs") {
  const std::string dir = TempDir("cmpcheck");
  const std::string pso = R"({ "type": "pso", "params": { "swarm_size": 5, "generations": 2 } })";
  const std::string task = R"({
    "kind": "compare",
    "objective": { "metric": "sae", "reference": "ref.r", "output": "plant.y" },
    "tracking": [ { "reference": "ref.r", "output": "plant.y" } ],
    "methods": [
      { "name": "P", "optimizer": )" + pso + R"( },
      { "name": "typo", "optimizer": )" + pso + R"(, "components": { "plantt": { "params": { "tau": 1.0 } } } },
      { "name": "osc", "optimizer": )" + pso + R"(, "components": { "plant": { "type": "oscillator", "params": { "tau": 0.5 } } } },
      { "name": "tun", "optimizer": )" + pso + R"(,
        "tunables": { "only": ["ctrl.kpp"] } },
      { "name": "type", "optimizer": )" + pso + R"(, "components": { "ref": { "type": "sinee" } } },
      { "name": "gain", "optimizer": )" + pso + R"(, "components": { "ctrl": { "type": "test_gain" } } },
      { "name": "key", "optimizer": )" + pso + R"(, "component": {} }
    ],
    "tunables": { "only": ["ctrl.kp"], "bounds": { "ctrl.kp": [0, 5] } },
    "runs": 2,
    "max_evaluations": 10,
    "baselines": [ { "config": "missing.json" }, { "name": "renamed", "config": "renamed.json" },
                   { "config": "short.json" } ],
    "also_evaluate": [ { "name": "E", "components": { "reff": { "type": "sine" } } } ]
  })";
  const std::string text = Loop(kLag, kStep, kPid, task);
  WriteFile(dir + "/cmp.json", text);
  WriteFile(dir + "/renamed.json", R"({
  "components": { "r": { "type": "step" }, "c": { "type": "pid", "params": { "dt": 0.1 } }, "p": { "type": "lag1" } },
  "connections": ["r.r -> c.r", "p.y -> c.y", "c.u -> p.u"],
  "simulation": { "t_end": 2.0, "dt": 0.1 }
})");
  WriteFile(dir + "/short.json", R"({
  "components": { "ref": { "type": "step" }, "ctrl": { "type": "pid", "params": { "dt": 0.1 } }, "plant": { "type": "lag1" } },
  "connections": ["ref.r -> ctrl.r", "plant.y -> ctrl.y", "ctrl.u -> plant.u"],
  "simulation": { "t_end": 1.0, "dt": 0.1 }
})");
  const std::string file = dir + "/cmp.json";
  auto at = [&](const std::string& marker) { return file + ":" + std::to_string(LineOf(text, marker)) + ":"; };
  RunOptions ro;
  ro.quiet = true;
  try {
    LoadExperiment(file, ro, Registry());
    FAIL("no error");
  } catch (const ConfigError& e) {
    std::string d = DiagnosticWith(e, "method 'typo': unknown component 'plantt'");
    CHECK(d.find("did you mean 'plant'") != std::string::npos);
    CHECK(d.rfind(at("\"plantt\""), 0) == 0);
    d = DiagnosticWith(e, "method 'osc': unknown parameter 'tau' of component type 'oscillator'");
    CHECK(d.rfind(at("\"name\": \"osc\""), 0) == 0);
    d = DiagnosticWith(e, "method 'tun': unknown tunable 'ctrl.kpp'");
    CHECK(d.rfind(at("\"tunables\": { \"only\": [\"ctrl.kpp\"]"), 0) == 0);
    CHECK(DiagnosticWith(e, "method 'type': unknown component type 'sinee'").find("did you mean 'sine'") != std::string::npos);
    d = DiagnosticWith(e, "method 'gain': component 'ctrl' (test_gain) has no input 'r'");
    CHECK(d.rfind(at("\"ref.r -> ctrl.r\""), 0) == 0);  // the base graph's connection
    CHECK(DiagnosticWith(e, "unknown key 'component' in a method").find("did you mean 'components'") != std::string::npos);
    d = DiagnosticWith(e, "baseline 'missing' (missing.json): cannot read");
    CHECK(d.rfind(at("\"missing.json\""), 0) == 0);
    d = DiagnosticWith(e, "baseline 'renamed' (renamed.json) needs the signals");
    CHECK(d.find("unknown signal 'ref.r'") != std::string::npos);
    CHECK(d.rfind(at("\"renamed.json\""), 0) == 0);
    CHECK(DiagnosticWith(e, "baseline 'short' (short.json): simulates [0, 1] s").find("would not compare") != std::string::npos);
    d = DiagnosticWith(e, "also_evaluate 'E', method 'P': unknown component 'reff'");
    CHECK(d.rfind(at("\"reff\""), 0) == 0);
  }
  // `cicada validate` reports them too, and fails.
  CommandResult v = Cli("validate '" + file + "'");
  CHECK(v.status != 0);
  CHECK(v.output.find("method 'typo': unknown component 'plantt'") != std::string::npos);

  // Compare-only keys on another task kind.
  WriteFile(dir + "/tune.json", Loop(kLag, kStep, kPid, R"({ "kind": "tune", "optimizer": )" + pso + R"(,
    "objective": { "metric": "sae", "reference": "ref.r", "output": "plant.y" }, "max_evaluations": 10,
    "tunables": { "only": ["ctrl.kp"] }, "baselines": [] })"));
  try {
    LoadExperiment(dir + "/tune.json", ro, Registry());
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("task.baselines belongs to a compare task") != std::string::npos);
  }
}
