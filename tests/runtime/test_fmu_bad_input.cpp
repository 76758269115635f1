// Issue 24's bad input that reaches a run through the fmu component (the archive's own refusals
// are core/fmi's, tests/fmi): a connection to a variable the FMU lacks (did you mean), a String
// input wired to a real signal, both exit 2 with nothing written; an FMU that returns Error from
// a step fails the run (exit 1) naming the FMU, the function, the time and the FMU's own log
// message, in a simulate and, as for a plugin's error, in a tune (a failed candidate ends it).
#include <filesystem>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string TestFmu(const std::string& name) { return std::string(CICADA_TEST_PLUGIN_DIR) + "/../fmus/" + name + ".fmu"; }

void PrivateCache() {
  static const std::string dir = TempDir("fmu-cache-bad-input");
  setenv("XDG_CACHE_HOME", dir.c_str(), 1);
}

// A folder holding `fmu` (copied from the build) and x.json: a step source into the FMU's input.
std::string Folder(const std::string& name, const std::string& fmu_file, const std::string& plant_params,
                   const std::string& connection, const std::string& task) {
  const std::string dir = TempDir(name);
  std::filesystem::copy_file(fmu_file, dir + "/" + std::filesystem::path(fmu_file).filename().string());
  WriteFile(dir + "/x.json", R"({"name": "bad", "components": {
      "source": {"type": "step", "params": {"initial": 0, "final": 1, "t_step": 0.1}},
      "plant": {"type": "fmu", "params": )" + plant_params + R"(}},
    "connections": [")" + connection + R"("],
    "simulation": {"t_end": 1, "dt": 0.1},
    "task": )" + task + "}");
  return dir;
}

const char* kSimulate = R"({"kind": "simulate"})";

}  // namespace

TEST_CASE("fmu bad input: a connection to a variable the FMU lacks names the nearest one, exit 2, nothing written") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string dir = Folder("fmu-bad-name", TestFmu("first_order"), R"({"file": "first_order.fmu"})",
                                 "source.r -> plant.uu", kSimulate);
  const CommandResult r = Cli("run x.json --out runs/x", dir);
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "component 'plant' (fmu) has no input 'uu' (did you mean 'u'?)"), r.output);
  CHECK_FALSE(std::filesystem::exists(dir + "/runs/x"));
}

TEST_CASE("fmu bad input: a String input of the FMU wired to a real signal is refused by name, exit 2") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  const std::string feedthrough = std::string(CICADA_SOURCE_DIR) + "/../shared/fmus/fmi2/Feedthrough.fmu";
  if (!std::filesystem::exists(feedthrough)) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  PrivateCache();
  const std::string dir = Folder("fmu-string-input", feedthrough, R"({"file": "Feedthrough.fmu", "interface": "co_simulation", "step": 0.1})",
                                 "source.r -> plant.String_input", kSimulate);
  const CommandResult r = Cli("run x.json --out runs/x", dir);
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "has no input 'String_input': 'String_input' is a String variable of Feedthrough.fmu"), r.output);
  CHECK_FALSE(std::filesystem::exists(dir + "/runs/x"));
}

TEST_CASE("fmu bad input: an Error from the FMU's step fails the run, exit 1, with the FMU, function, time and its message") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  const std::string plant = R"({"file": "first_order.fmu", "interface": "co_simulation", "step": 0.1, "fail_at": 0.45})";
  const std::string expected = "first_order.fmu: fmi2DoStep at t = 0.4 returned Error: Error [logStatusError]: the test asked me to fail here";
  SUBCASE("simulate") {
    const std::string dir = Folder("fmu-step-error", TestFmu("first_order"), plant, "source.r -> plant.u", kSimulate);
    const CommandResult r = Cli("run x.json --out runs/x", dir);
    CHECK(r.status == 1);
    CHECK_MESSAGE(Has(r.output, "component 'plant'"), r.output);
    CHECK_MESSAGE(Has(r.output, expected), r.output);
  }
  SUBCASE("tune: a failed candidate ends the tune, as a plugin's error does") {
    const std::string tune = R"({"kind": "tune", "max_evaluations": 4,
        "tunables": {"only": ["plant.k"]},
        "objective": {"metric": "sae", "reference": "source.r", "output": "plant.y"},
        "optimizer": {"type": "pso", "params": {"swarm_size": 2, "generations": 2}}})";
    const std::string dir = Folder("fmu-tune-error", TestFmu("first_order"), plant, "source.r -> plant.u", tune);
    const CommandResult r = Cli("run x.json --out runs/x", dir);
    CHECK(r.status == 1);
    CHECK_MESSAGE(Has(r.output, expected), r.output);
  }
}
