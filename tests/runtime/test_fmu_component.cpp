// The fmu component end to end (host side of wt-shape, plugin of wt-fmuplug): the CSTR FMU in
// model exchange under CVODE follows a recorded jacket-temperature sequence as the native cstr
// plugin does, to 1e-8 relative; a port named with dots and brackets is wired by name.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/runtime/simulate_plant.hpp"
#include "support.hpp"

using namespace test;

namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<double>> CsvRows(const std::string& csv, std::string* header = nullptr) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// The test FMUs sit beside the test plugins in the build tree (tests/fmus).
std::string TestFmu(const std::string& name) { return std::string(CICADA_TEST_PLUGIN_DIR) + "/../fmus/" + name + ".fmu"; }

// The FMU cache of this test process, not the user's.
void PrivateCache() {
  static const std::string dir = TempDir("fmu-cache");
  setenv("XDG_CACHE_HOME", dir.c_str(), 1);
}

}  // namespace

TEST_CASE("fmu component: the CSTR FMU under CVODE follows a recorded Tj sequence as the native cstr does, to 1e-8") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string dir = TempDir("fmu-cstr");
  // A recorded jacket temperature: steps and ramps around the ignited steady state (Tj = 218.778 K).
  std::ostringstream table;
  table << "t,Tj\n";
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.5 * k;
    const double Tj = 218.778 + (k / 20 % 2 ? 6.0 : -4.0) + 0.05 * (k % 20);
    table << t << "," << Tj << "\n";
  }
  WriteFile(dir + "/tj.csv", table.str());
  auto run = [&](const std::string& plant, const Json& params, const std::string& out) {
    SimulatePlantOptions o;
    o.plant = plant;
    o.input_csv = dir + "/tj.csv";
    o.output_csv = dir + "/" + out;
    o.params = params;
    o.dt = 0.5;
    o.integrator = "cvode";
    o.rtol = 1e-12, o.atol = 1e-12;
    REQUIRE(SimulatePlant(Registry(), o) == "completed");
    std::string header;
    const auto rows = CsvRows(ReadAll(o.output_csv), &header);
    return std::make_pair(header, rows);
  };
  const auto [fh, fmu] = run("fmu", Json{{"file", TestFmu("cstr")}}, "fmu.csv");
  const auto [nh, native] = run("cstr", Json::object(), "native.csv");
  CAPTURE(fh);
  CAPTURE(nh);
  CHECK(fh == "t [s],plant.cA [mol/l],plant.T [K]");  // the FMU's ports, named and united as it names them
  REQUIRE(fmu.size() == native.size());
  REQUIRE(fmu.size() > 100);
  // Columns: t, then the outputs in declaration order: FMU cA, T; native cA, T, y[0], y[1].
  double worst = 0;
  for (size_t r = 0; r < fmu.size(); ++r) {
    CHECK(fmu[r][0] == native[r][0]);
    for (int c = 1; c <= 2; ++c)
      worst = std::max(worst, std::fabs(fmu[r][c] - native[r][c]) / std::fabs(native[r][c]));
  }
  double swing = 0;  // the recorded Tj moves the reactor: the comparison is not of two constants
  for (const auto& row : native) swing = std::max(swing, std::fabs(row[2] - native[0][2]));
  CHECK(swing > 1.0);
  MESSAGE("largest relative difference: " << worst << ", largest T swing " << swing << " K");
  CHECK(worst < 1e-8);
}

namespace {
// A config read as if from dir/config.json: a unit step into first_order_dotted.fmu's
// inlet.u[1], in co-simulation.
Compiled CompileDotted(const std::string& dir) {
  const std::string text = R"({"name": "dotted",
    "components": {
      "source": {"type": "step", "params": {"initial": 1, "final": 1, "t_step": 0}},
      "plant": {"type": "fmu", "params": {"file": "first_order_dotted.fmu", "interface": "co_simulation"}}},
    "connections": ["source.r -> plant.inlet.u[1]"],
    "simulation": {"t_end": 1, "dt": 0.01},
    "task": {"kind": "simulate"}})";
  Compiled c;
  c.doc = std::make_unique<JsonDocument>(JsonDocument::Parse(text, dir + "/config.json"));
  c.plan = GraphBuilder(*c.doc, Registry()).Build();
  return c;
}
}  // namespace

TEST_CASE("fmu component: ports named with dots, brackets and parentheses are wired and recorded by name") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string dir = TempDir("fmu-dotted");
  std::filesystem::copy_file(TestFmu("first_order_dotted"), dir + "/first_order_dotted.fmu");
  Compiled c = CompileDotted(dir);
  GraphInstance g(c.plan);
  TimeSeries ts(c.plan, c.plan.signal_names);
  REQUIRE(g.Run(&ts).reason == Outcome::Completed);
  const auto& y = ts.Column("plant.tank.der(h)");  // x' = -x + 1 from x0 = 1: stays at 1
  CHECK(y.back() == doctest::Approx(1.0).epsilon(1e-12));
  // auto picks model exchange for an FMU with events too (ABI 1.6)
  const CommandResult r = Cli("describe first_order_dotted.fmu", dir);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK(Json::parse(r.output)["fmu"]["interface"] == "model_exchange");
}

TEST_CASE("fmu component: an FMU's parameters are searched only when task.tunables names them (opt_in)") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string dir = TempDir("fmu-opt-in");
  std::filesystem::copy_file(TestFmu("cstr"), dir + "/cstr.fmu");
  struct Case { const char* tunables; std::vector<std::string> want; };
  const std::vector<Case> cases = {
      {R"({})", {"controller.kp", "controller.ki", "controller.kd", "controller.n"}},
      {R"({"bounds": {"plant.UA": [1e4, 1e5]}})", {"controller.kp", "controller.ki", "controller.kd", "controller.n", "plant.UA"}},
      {R"({"groups": {"plant.E": "physics"}})", {"controller.kp", "controller.ki", "controller.kd", "controller.n", "plant.E"}},
      {R"({"only": ["plant.UA", "controller.kp"]})", {"controller.kp", "plant.UA"}},
      {R"({"exclude": ["controller.n"]})", {"controller.kp", "controller.ki", "controller.kd"}},
  };
  for (const Case& k : cases) {
    CAPTURE(k.tunables);
    std::ofstream(dir + "/tune.json") << R"({"name": "opt_in",
      "components": {"reference": {"type": "step", "params": {"initial": 367.449, "final": 370, "t_step": 1}},
        "controller": {"type": "pid", "params": {"dt": 0.1, "u0": 218.778, "u_min": 140, "u_max": 330}},
        "plant": {"type": "fmu", "params": {"file": "cstr.fmu"}}},
      "connections": ["reference.r -> controller.r", "plant.T -> controller.y", "controller.u -> plant.Tj"],
      "simulation": {"t_end": 2, "dt": 0.1},
      "task": {"kind": "tune", "max_evaluations": 10, "objective": {"metric": "sae", "reference": "reference.r", "output": "plant.T"},
        "optimizer": {"type": "pso", "params": {"swarm_size": 5, "generations": 2}},
        "tunables": )" << k.tunables << "}}";
    const CommandResult r = Cli("run tune.json --out out --quiet", dir);
    REQUIRE_MESSAGE(r.status == 0, r.output);
    const Json m = Json::parse(ReadAll(dir + "/out/metrics.json"));
    std::vector<std::string> got;
    for (auto g = m["best_parameters"].begin(); g != m["best_parameters"].end(); ++g)
      for (auto p = g.value().begin(); p != g.value().end(); ++p) got.push_back(p.key());
    std::sort(got.begin(), got.end());
    std::vector<std::string> want = k.want;
    std::sort(want.begin(), want.end());
    CHECK(got == want);
    std::filesystem::remove_all(dir + "/out");
  }
}

TEST_CASE("cli: describe cstr.fmu prints the FMU's ports, parameters, interface and FMI version") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string dir = TempDir("fmu-describe");
  std::filesystem::copy_file(TestFmu("cstr"), dir + "/cstr.fmu");
  const CommandResult r = Cli("describe cstr.fmu", dir);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const Json d = Json::parse(r.output);
  CHECK(d["inputs"][0]["name"] == "Tj");
  CHECK(d["inputs"][0]["unit"] == "K");
  CHECK(d["states"] == 2);
  CHECK(d["fmu"]["fmi_version"] == "2.0");
  CHECK(d["fmu"]["interface"] == "model_exchange");
}

TEST_CASE("fmu component: a CPSO tune on the FMU plant killed mid-way resumes to the same files, bit for bit") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  // Both interfaces: in co-simulation the FMU holds the state, so each evaluation must reset it
  // for a resumed process (fresh instances, another order) to give the same numbers.
  for (const std::string interface : {"model_exchange", "co_simulation"}) {
    INFO(interface);
    const std::string dir = TempDir("fmu-resume-" + interface);
    const std::string run = "run '" + std::string(CICADA_SOURCE_DIR) + "/configs/fmu_cstr_pid_cpso.json'" +
                            " --set components.plant.params.file='" + TestFmu("cstr") + "' --set task.max_evaluations=120" +
                            " --set components.plant.params.interface=" + interface;
    REQUIRE(Cli(run + " --quiet --out '" + dir + "/full'").status == 0);
    // CICADA_TEST_KILL_AFTER=n: SIGKILL right after the n-th checkpoint entry (test_resume.cpp).
    setenv("CICADA_TEST_KILL_AFTER", "3", 1);
    const CommandResult killed = Cli(run + " --quiet --out '" + dir + "/cut'");
    unsetenv("CICADA_TEST_KILL_AFTER");
    CHECK((killed.status == -1 || killed.status == 137));
    CHECK_FALSE(std::filesystem::exists(dir + "/cut"));
    REQUIRE(std::filesystem::exists(dir + "/.cut.checkpoint/tune.entry"));
    const CommandResult resumed = Cli(run + " --out '" + dir + "/cut' --resume --threads 2");
    INFO(resumed.output);
    REQUIRE(resumed.status == 0);
    CHECK(resumed.output.find("resuming the tune after") != std::string::npos);
    for (const char* file : {"history.csv", "timeseries.csv", "best_signals.csv"}) {
      INFO(file);
      if (!std::filesystem::exists(dir + "/full/" + file)) continue;
      CHECK(ReadAll(dir + "/cut/" + file) == ReadAll(dir + "/full/" + file));
    }
    CHECK(ReadAll(dir + "/full/history.csv").size() > 200);
    const Json a = Json::parse(ReadAll(dir + "/full/metrics.json")), b = Json::parse(ReadAll(dir + "/cut/metrics.json"));
    CHECK(a["best_fitness"].get<double>() == b["best_fitness"].get<double>());
    CHECK(a["best_parameters_flat"] == b["best_parameters_flat"]);
    CHECK(a["evaluations"] == b["evaluations"]);
  }
}
