// Issue 22, class 9: the time-series log's memory is estimated at validation (steps x columns x
// bytes per value) and a run that cannot fit is refused before anything runs, naming the numbers,
// instead of failing hours later with "std::bad_alloc".
#include <doctest/doctest.h>

#include "cicada/runtime/log_memory.hpp"
#include "support.hpp"

using namespace test;

namespace {

// A lag driven by a step: two logged scalars (plus t), t_end / dt steps.
std::string Config(const std::string& t_end, const std::string& dt, const std::string& extra) {
  return R"({"name": "mem", "components": {"s": {"type": "step"}, "plant": {"type": "test_lag", "params": {"dt": )" + dt +
         R"(}}}, "connections": ["s.r -> plant.u"],
   "simulation": {"t_end": )" + t_end + R"(, "dt": )" + dt + R"(, "log": ["s.r", "plant.y"])" + extra + "}}";
}

}  // namespace

TEST_CASE("log memory: a log that cannot fit is refused by validate and run, naming steps, columns and bytes") {
  const std::string dir = TempDir("logmem");
  struct Case {
    const char* name;
    std::string config;
    const char* says;  // "" = accepted
  };
  const Case cases[] = {
      // 1e9 steps x 3 columns x 28 bytes = 84 GB, above the default 1024 MB.
      {"default", Config("1000", "1e-6", ""),
       "the time-series log needs about 84000 MB (1000000001 steps x 3 columns x 28 bytes), above "
       "simulation.max_log_mb = 1024"},
      // 1e6 steps: 84 MB, above a limit of 10 MB, within one of 100 MB.
      {"own_limit", Config("1000", "1e-3", R"(, "max_log_mb": 10)"), "needs about 84 MB (1000001 steps x 3 columns"},
      {"within", Config("1000", "1e-3", R"(, "max_log_mb": 100)"), ""},
      {"no_limit", Config("1000", "1e-6", R"(, "max_log_mb": 0)"), ""},
      // A raised limit still meets the machine: 1e13 steps need more than any memory here.
      {"machine", Config("1e7", "1e-6", R"(, "max_log_mb": 1000000000000)"), "of memory is available"},
      {"fraction", Config("10", "1", R"(, "max_log_mb": 1.5)"), "simulation.max_log_mb must be a whole number"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = dir + "/" + c.name + ".json";
    WriteFile(path, c.config);
    const CommandResult v = Cli("validate '" + path + "'");
    INFO(v.output);
    if (*c.says) {
      CHECK(v.status == 2);
      CHECK(v.output.find(c.name + std::string(".json:")) != std::string::npos);
      CHECK(v.output.find(c.says) != std::string::npos);
      const CommandResult r = Cli("run '" + path + "' --quiet --out '" + dir + "/out'");
      CHECK(r.status == 2);
      CHECK(r.output.find(c.says) != std::string::npos);
      CHECK_FALSE(Exists(dir + "/out"));
    } else {
      CHECK(v.status == 0);
    }
  }
}

TEST_CASE("log memory: the estimate counts every logged element, and the time column") {
  Compiled c = Compile(R"({"components": {"s": {"type": "step"}, "plant": {"type": "test_lag"}},
     "connections": ["s.r -> plant.u"], "simulation": {"t_end": 9, "dt": 1, "log": ["plant.y"]}})");
  CHECK(EstimatedLogBytes(c.plan) == 10 * 2 * 28);
  CHECK(AvailableMemoryBytes() > 0);
}
