// The command line's conventions (issue 16 item 3): --version, a hint for a mistyped command,
// run --help naming every task kind, an optimizer budget below the task's, one error per typo,
// and `cicada new`'s refusals (the scaffolds themselves are built and run by tests/sdk/scaffold.sh).
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/abi.h"
#include "support.hpp"

using namespace test;

namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t Lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A tune task of the sphere objective, with the optimizer and budget given.
std::string SphereTune(const std::string& optimizer, long max_evaluations) {
  return "{\n"
         "  \"components\": { \"f\": { \"type\": \"sphere\", \"params\": { \"dim\": 2 } } },\n"
         "  \"simulation\": { \"t_end\": 1.0, \"dt\": 1.0 },\n"
         "  \"task\": {\n"
         "    \"kind\": \"tune\",\n"
         "    \"objective\": { \"signal\": \"f.f\" },\n"
         "    \"optimizer\": " + optimizer + ",\n"
         "    \"max_evaluations\": " + std::to_string(max_evaluations) + ",\n"
         "    \"seed\": 1\n"
         "  }\n"
         "}\n";
}

}  // namespace

TEST_CASE("cli: --version prints the version and the ABI range the host loads") {
  CommandResult r = Cli("--version");
  CHECK_MESSAGE(r.status == 0, r.output);
  const std::string abi = std::to_string(CICADA_ABI_MAJOR) + "." + std::to_string(CICADA_ABI_MINOR);
  CHECK_MESSAGE(Has(r.output, "cicada 0."), r.output);
  CHECK_MESSAGE(Has(r.output, " (build "), r.output);  // the commit that built it (provenance.hpp)
  CHECK_MESSAGE(Has(r.output, "plugin ABI " + abi + " (loads plugins of ABI " + std::to_string(CICADA_ABI_MAJOR) +
                                  ".0 to " + abi + ")"),
                r.output);
}

TEST_CASE("cli: a mistyped command suggests the nearest one and exits 2") {
  CommandResult r = Cli("simlate x.json");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "unknown command 'simlate' (did you mean 'simulate-plant'?)"), r.output);
  CHECK_FALSE(Has(r.output, "A subcommand is required"));
  r = Cli("valdate x.json");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "(did you mean 'validate'?)"), r.output);
  r = Cli("frobnicate");  // nothing near: the list of commands
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "the commands are run, validate, plugins, runs, report, describe, simulate-plant, new"), r.output);
  CHECK_FALSE(Has(r.output, "did you mean"));
}

TEST_CASE("cli: run --help names every task kind") {
  CommandResult r = Cli("run --help");
  CHECK(r.status == 0);
  CHECK_MESSAGE(Has(r.output, "task.kind is simulate, tune, compare or fit"), r.output);
}

TEST_CASE("cli: a task budget above the optimizer's own max_evaluations is a located error") {
  std::string dir = TempDir("budget");
  // nlopt's own max_evaluations defaults to 2000: it would run 2000 of the 3000.
  WriteFile(dir + "/tune.json", SphereTune("{ \"type\": \"nlopt\", \"params\": { \"algorithm\": \"LN_SBPLX\" } }", 3000));
  CommandResult r = Cli("validate '" + dir + "/tune.json'");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, dir + "/tune.json:8:"), r.output);  // at task.max_evaluations
  CHECK_MESSAGE(Has(r.output, "task.max_evaluations is 3000, but optimizer 'nlopt' stops after its own max_evaluations "
                              "2000: set task.optimizer.params.max_evaluations to 3000"),
                r.output);
  r = Cli("run '" + dir + "/tune.json' --out '" + dir + "/out' --quiet");
  CHECK(r.status == 2);
  CHECK_FALSE(Exists(dir + "/out"));
  // Equal budgets are fine.
  WriteFile(dir + "/ok.json",
            SphereTune("{ \"type\": \"nlopt\", \"params\": { \"algorithm\": \"LN_SBPLX\", \"max_evaluations\": 3000 } }", 3000));
  r = Cli("validate '" + dir + "/ok.json'");
  CHECK_MESSAGE(r.status == 0, r.output);
}

TEST_CASE("cli: a compare method whose optimizer caps itself below the budget is named") {
  std::string dir = TempDir("budget-compare");
  WriteFile(dir + "/cmp.json",
            "{\n"
            "  \"components\": { \"f\": { \"type\": \"sphere\", \"params\": { \"dim\": 2 } } },\n"
            "  \"simulation\": { \"t_end\": 1.0, \"dt\": 1.0 },\n"
            "  \"task\": {\n"
            "    \"kind\": \"compare\", \"runs\": 2, \"max_evaluations\": 300,\n"
            "    \"objective\": { \"signal\": \"f.f\" },\n"
            "    \"methods\": [\n"
            "      { \"name\": \"PSO\", \"optimizer\": { \"type\": \"pso\", \"params\": { \"swarm_size\": 10, \"generations\": 30 } } },\n"
            "      { \"name\": \"Subplex\", \"optimizer\": { \"type\": \"nlopt\", \"params\": { \"algorithm\": \"LN_SBPLX\", \"max_evaluations\": 200 } } }\n"
            "    ]\n"
            "  }\n"
            "}\n");
  CommandResult r = Cli("validate '" + dir + "/cmp.json'");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "task.max_evaluations is 300, but method 'Subplex' (optimizer 'nlopt') stops after its own "
                              "max_evaluations 200: set task.methods.1.optimizer.params.max_evaluations to 300"),
                r.output);
  CHECK(Lines(r.output) == 1);
}

TEST_CASE("cli: a tune that stops by the optimizer's own rule before the budget says so") {
  std::string dir = TempDir("budget-note");
  // 5 particles x 4 generations: 20 of the 100 evaluations.
  WriteFile(dir + "/tune.json", SphereTune("{ \"type\": \"pso\", \"params\": { \"swarm_size\": 5, \"generations\": 4 } }", 100));
  CommandResult r = Cli("run '" + dir + "/tune.json' --out '" + dir + "/out' --quiet");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK_MESSAGE(Has(r.output, "note: optimizer 'pso' stopped by its own rule"), r.output);
  CHECK_MESSAGE(Has(r.output, "after 20 of task.max_evaluations 100"), r.output);
  Json m = Json::parse(ReadAll(dir + "/out/metrics.json"));
  CHECK(m["evaluations"] == 20);
  // A budget the optimizer spends: no note.
  WriteFile(dir + "/full.json", SphereTune("{ \"type\": \"pso\", \"params\": { \"swarm_size\": 5, \"generations\": 4 } }", 20));
  r = Cli("run '" + dir + "/full.json' --out '" + dir + "/out2' --quiet");
  CHECK(r.status == 0);
  CHECK_FALSE(Has(r.output, "note:"));
}

TEST_CASE("cli: a component with a bad parameter or type is reported once, not again by what names it") {
  std::string dir = TempDir("one-typo");
  // The controller is named by connections (it drives plant.u), a logged signal and the tunables.
  const std::string loop =
      "{\n"
      "  \"components\": {\n"
      "    \"reference\": { \"type\": \"step\" },\n"
      "    \"controller\": CONTROLLER,\n"
      "    \"plant\": { \"type\": \"lag1\", \"params\": { \"tau\": 2.0 } }\n"
      "  },\n"
      "  \"connections\": [\"reference.r -> controller.r\", \"plant.y -> controller.y\", \"controller.u -> plant.u\"],\n"
      "  \"simulation\": { \"t_end\": 2.0, \"dt\": 0.1, \"log\": [\"reference.r\", \"plant.y\", \"controller.u\"] },\n"
      "  \"task\": { \"kind\": \"tune\", \"objective\": { \"metric\": \"sae\", \"reference\": \"reference.r\", \"output\": \"plant.y\" },\n"
      "            \"optimizer\": { \"type\": \"pso\" },\n"
      "            \"tunables\": { \"only\": [\"controller.kp\", \"controller.ki\"], \"bounds\": { \"controller.kp\": [0, 5] } } }\n"
      "}\n";
  auto with = [&](const std::string& controller) {
    std::string s = loop;
    s.replace(s.find("CONTROLLER"), 10, controller);
    return s;
  };
  for (const char* controller : {"{ \"type\": \"pid\", \"params\": { \"kpp\": 1.0, \"dt\": 0.1 } }",   // unknown parameter
                                 "{ \"type\": \"pid\", \"params\": { \"kp\": \"1\", \"dt\": 0.1 } }",   // wrong type
                                 "{ \"type\": \"pdi\", \"params\": { \"kp\": 1.0, \"dt\": 0.1 } }"}) {  // unknown type
    const std::string variant = controller;
    CAPTURE(variant);
    WriteFile(dir + "/loop.json", with(variant));
    CommandResult r = Cli("validate '" + dir + "/loop.json'");
    CHECK(r.status == 2);
    CHECK_MESSAGE(Lines(r.output) == 1, r.output);
    CHECK_MESSAGE(Has(r.output, dir + "/loop.json:4:"), r.output);
    for (const char* follow_on : {"is not connected", "unknown component 'controller'", "unknown signal", "unknown tunable"})
      CHECK_MESSAGE(!Has(r.output, follow_on), follow_on);
  }
  // The same config with a good controller is valid: the single error above was the typo's.
  WriteFile(dir + "/loop.json", with("{ \"type\": \"pid\", \"params\": { \"kp\": 1.0, \"dt\": 0.1 } }"));
  CommandResult r = Cli("validate '" + dir + "/loop.json'");
  CHECK_MESSAGE(r.status == 0, r.output);
}

TEST_CASE("cli: new writes a plugin folder, and refuses a bad kind, name or folder having written nothing") {
  std::string dir = TempDir("new");
  CommandResult r = Cli("new plant tank", dir);
  CHECK_MESSAGE(r.status == 0, r.output);
  for (const char* f : {"tank/tank.cpp", "tank/CMakeLists.txt", "tank/experiment.json"}) CHECK_MESSAGE(Exists(dir + "/" + f), f);
  const std::string cpp = ReadAll(dir + "/tank/tank.cpp");
  CHECK(Has(cpp, "class Tank : public cicada::Plant"));
  CHECK(Has(cpp, "CICADA_PLUGIN(\"tank\", Tank)"));
  CHECK_FALSE(Has(cpp + ReadAll(dir + "/tank/CMakeLists.txt") + ReadAll(dir + "/tank/experiment.json"), "@"));
  Json cfg = Json::parse(ReadAll(dir + "/tank/experiment.json"));
  CHECK(cfg["components"]["plant"]["type"] == "tank");
  CHECK(cfg["plugin_paths"] == Json::array({"build"}));
  CHECK_MESSAGE(Has(r.output, "cmake -S tank -B tank/build -Dcicada_DIR="), r.output);

  r = Cli("new plant tank", dir);  // the folder exists
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "'tank' already exists and is not an empty folder; nothing written"), r.output);
  r = Cli("new plnt cart_pole", dir);
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "unknown kind 'plnt' (did you mean 'plant'?)"), r.output);
  r = Cli("new controller My-Ctrl", dir);
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "name 'My-Ctrl' must be lower-case letters"), r.output);
  r = Cli("new controller pid", dir);  // a built-in's name
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "'pid' is already a component"), r.output);
  for (const char* d : {"cart_pole", "My-Ctrl", "pid"}) CHECK_FALSE(Exists(dir + "/" + d));
  r = Cli("new optimizer rs --dir sub/rs", dir);
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK(Exists(dir + "/sub/rs/rs.cpp"));
}
