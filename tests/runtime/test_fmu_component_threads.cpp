// A CPSO tune of an FMU's parameter on several threads: each worker's runtime instance holds its
// own FMI instance (configured with every parameter, reset between evaluations), and the files
// equal those of one thread.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file of a run folder but those that name the thread count or the time taken.
std::map<std::string, std::string> RunFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "metrics.json" && name != "config.resolved.json" && name != "report.html" && e.is_regular_file()) out[name] = Slurp(e.path().string());
  }
  return out;
}

// x' = -k x + u with u = 1 settles at 1/k: the target 0.5 wants k = 2.
const char* kFmuTune = R"({"name": "fmu-tune",
  "components": {
    "source": {"type": "step", "params": {"initial": 1, "final": 1, "t_step": 0}},
    "target": {"type": "step", "params": {"initial": 0.5, "final": 0.5, "t_step": 0}},
    "plant": {"type": "fmu", "params": {"file": "first_order.fmu", "interface": "co_simulation", "step": 0.1,
                                        "group": "fmu"}}},
  "connections": ["source.r -> plant.u"],
  "simulation": {"t_end": 4, "dt": 0.1},
  "task": {"kind": "tune", "seed": 3, "max_evaluations": 60,
    "objective": {"metric": "sae", "reference": "target.r", "output": "plant.y"},
    "optimizer": {"type": "cpso", "params": {"swarm_size": 6, "generations": 10}},
    "tunables": {"only": ["plant.k"], "bounds": {"plant.k": [0.5, 5]}}}})";

}  // namespace

TEST_CASE("fmu component threads: a CPSO tune of an FMU's k gives the same files on 1 and 2 threads") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  const std::string dir = TempDir("fmu-threads");
  setenv("XDG_CACHE_HOME", (dir + "/cache").c_str(), 1);
  std::filesystem::copy_file(std::string(CICADA_TEST_PLUGIN_DIR) + "/../fmus/first_order.fmu", dir + "/first_order.fmu");
  WriteFile(dir + "/config.json", kFmuTune);
  RunOptions ro;
  ro.quiet = true;
  Json metrics[2];
  for (int threads : {1, 2}) {
    ro.threads = threads;
    Experiment e = LoadExperiment(dir + "/config.json", ro, Registry());
    metrics[threads - 1] = RunExperiment(e, dir + "/out" + std::to_string(threads), ro);
  }
  CHECK(metrics[1]["threads"] == 2);
  CHECK(metrics[0]["evaluations"] == 60);
  CHECK(metrics[0]["best_fitness"].get<double>() == metrics[1]["best_fitness"].get<double>());  // bit-identical
  CHECK(metrics[0]["best_parameters_flat"] == metrics[1]["best_parameters_flat"]);
  CHECK(metrics[0]["best_parameters_flat"]["plant.k"].get<double>() == doctest::Approx(2.0).epsilon(0.1));
  CHECK(metrics[0]["best_parameters"]["fmu"].contains("plant.k"));  // the group the config named
  const auto one = RunFiles(dir + "/out1"), two = RunFiles(dir + "/out2");
  CHECK(one.size() >= 2);
  for (const auto& [name, text] : one) {
    CAPTURE(name);
    REQUIRE(two.count(name));
    CHECK(text == two.at(name));
  }
}
