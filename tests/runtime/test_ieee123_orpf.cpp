// The IEEE 123 ORPF objective through the runtime: its Girvan-Newman groups reach the plan (and
// config.resolved.json) with no grouping in the config, a committed tune config runs, a power
// flow that fails is a diverged candidate, and bad data or parameters are refused by name.
#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {
std::string Grid(const std::string& params) {
  return "{\"components\": {\"grid\": {\"type\": \"ieee123_orpf\", \"params\": {" + params +
         "}}}, \"simulation\": {\"t_end\": 1, \"dt\": 1}}";
}
}  // namespace

TEST_CASE("ieee123_orpf: 40 tunables in the plugin's Girvan-Newman groups") {
  Compiled c = Compile(Grid(""));
  REQUIRE(c.plan.tunables.size() == 40);
  CHECK(c.plan.group_names.size() == 12);  // highest modularity
  // q[i] and apc[i] of a PV share a group; PVs 1 and 2 (buses 6, 10) share one, PV 4 (bus 27) not.
  auto group = [&](const std::string& name) {
    for (auto& t : c.plan.tunables)
      if (t.name == name) return t.group_name;
    return std::string("?");
  };
  CHECK(group("grid.q[0]") == group("grid.apc[0]"));
  CHECK(group("grid.q[0]") == group("grid.q[1]"));
  CHECK(group("grid.q[0]") != group("grid.q[3]"));
  Compiled four = Compile(Grid("\"max_groups\": 4"));
  CHECK(four.plan.group_names.size() == 4);
  Compiled one = Compile(Grid("\"grouping\": \"single\""));
  CHECK(one.plan.group_names.size() == 1);
}

TEST_CASE("ieee123_orpf: the CPSO tune config runs and writes the groups into config.resolved.json") {
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = {"task.max_evaluations=720"};
  Experiment e = LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/ieee123_vdm_tune_cpso.json", ro, Registry());
  std::string dir = TempDir("ieee123");
  Json m = RunExperiment(e, dir + "/out", ro);
  CHECK(m["evaluations"] == 720);
  CHECK(m["diverged"] == 0);
  CHECK(m["best_fitness"].get<double>() < 2.14);  // better than every PV at unity power factor
  std::ifstream in(dir + "/out/config.resolved.json");
  const Json r = Json::parse(in);
  std::set<std::string> groups;
  for (auto& t : r["tunables_resolved"]) groups.insert(t["group"].get<std::string>());
  CHECK(groups.size() == 12);
  CHECK(groups.count("zone1") == 1);
}

TEST_CASE("ieee123_orpf: the voltage profile and the per-zone VDM and losses are outputs") {
  Ran r = Simulate(Grid(""));  // q = apc = 0: every PV at unity power factor, no curtailment
  REQUIRE(r.outcome.reason == Outcome::Completed);
  auto at = [&](const std::string& s) { return r.ts->Column(s).back(); };
  double lo = 10, hi = 0, vdm = 0, rplm = 0;
  for (int i = 0; i < 130; ++i) {
    const double v = at("grid.v[" + std::to_string(i) + "]");
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  CHECK(lo == at("grid.v_min"));
  CHECK(hi == at("grid.v_max"));
  CHECK(at("grid.v[119]") == 1.0);  // the slack, bus 150 (line 121 of buses.csv), at scenario 1's 1.00 pu
  for (int z = 0; z < 4; ++z) {
    vdm += at("grid.vdm_zone[" + std::to_string(z) + "]");
    rplm += at("grid.rplm_zone[" + std::to_string(z) + "]");
  }
  CHECK(vdm == doctest::Approx(at("grid.vdm")).epsilon(1e-12));
  CHECK(rplm == doctest::Approx(at("grid.rplm")).epsilon(1e-12));
  CHECK(CompileError(Grid("\"bus_count\": 129")).find("buses.csv has 130 buses") != std::string::npos);
}

TEST_CASE("ieee123_orpf: a power flow that does not converge is a diverged candidate") {
  // Loads x10 with the PVs off: the sweep collapses; the run is a result, not an error.
  RunOptions ro;
  ro.quiet = true;
  const std::string cfg = Grid("\"scenario\": 0, \"load_multiplier\": 10, \"irradiance\": 0");
  std::string dir = TempDir("ieee123_div");
  WriteFile(dir + "/cfg.json", cfg.substr(0, cfg.size() - 1) +
                                   ", \"task\": {\"kind\": \"tune\", \"objective\": {\"signal\": \"grid.f\"},"
                                   " \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 4, \"generations\": 2}}}}");
  Experiment e = LoadExperiment(dir + "/cfg.json", ro, Registry());
  Json m = RunExperiment(e, dir + "/out", ro);
  CHECK(m["diverged"] == 8);
}

TEST_CASE("ieee123_orpf: irradiance outside [0, 1] and a PV on a missing bus are refused by name") {
  std::string m = CompileError(Grid("\"scenario\": 0, \"irradiance\": [1, 1.2, 1, 1]"));
  CHECK(m.find("irradiance") != std::string::npos);
  // A data folder whose pvs.csv names a bus the feeder lacks.
  std::string dir = TempDir("ieee123_badpv");
  const std::string src = std::string(CICADA_SOURCE_DIR) + "/plugins/objectives/ieee123_orpf/data/";
  for (const char* f : {"buses.csv", "branches.csv", "regulators.csv", "capacitors.csv", "scenarios.csv"}) {
    std::ifstream in(src + f);
    std::stringstream ss;
    ss << in.rdbuf();
    WriteFile(dir + "/" + f, ss.str());
  }
  WriteFile(dir + "/pvs.csv", "pv,bus,table1_bus,capacity_kw,rating_kva,zone\n1,6,6,140,155,C1\n2,117,117,140,155,C1\n");
  m = CompileError(Grid("\"data_dir\": \"" + dir + "\", \"pv_count\": 2"));
  CHECK(m.find("pvs.csv:3") != std::string::npos);
  CHECK(m.find("'117'") != std::string::npos);
}
