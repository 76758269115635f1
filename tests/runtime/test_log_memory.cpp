// Issue 22, class 9: the time-series log's memory is estimated at validation (steps x columns x
// bytes per value) and a run that cannot fit is refused before anything runs, naming the numbers,
// instead of failing hours later with "std::bad_alloc"; and an allocation that fails anyway, in
// the runtime or in a plugin, ends the run with cicada's words, not the library's.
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

namespace {

// No text of the standard library's: what std::bad_alloc and std::length_error say.
void CheckNoLibraryText(const std::string& output) {
  for (const char* library : {"std::", "bad_alloc", "bad_array_new_length", "vector::"}) {
    CAPTURE(library);
    CHECK(output.find(library) == std::string::npos);
  }
}

}  // namespace

TEST_CASE("out of memory: a log that cannot fit the address space ends the run with cicada's message, exit 1") {
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of shadow address space at start-up: under any RLIMIT_AS the process
  // cannot even start, so the limit this test needs cannot be set.
  MESSAGE("skipped under AddressSanitizer: it cannot run under an address-space limit (RLIMIT_AS)");
  return;
#endif
  const std::string dir = TempDir("oom-log");
  // 1e9 steps x 3 columns, the estimate switched off (max_log_mb = 0): the log's up-front
  // reservation (16 GB) fails under the shell's `ulimit -v` of 1.5 GB, inside the run.
  WriteFile(dir + "/big.json", Config("1000", "1e-6", R"(, "max_log_mb": 0)"));
  const std::string cmd = "cd '" + dir + "' && ulimit -v 1500000 && CICADA_PLUGIN_PATH=" + CICADA_TEST_PLUGIN_DIR + " '" +
                          CICADA_CLI + "' run big.json --out out --quiet 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("error: out of memory: ") != std::string::npos);
  CHECK(r.output.find("simulation.max_log_mb") != std::string::npos);  // what to change
  CheckNoLibraryText(r.output);
  CHECK_FALSE(Exists(dir + "/out"));
  CHECK(std::system(("ls -a '" + dir + "' | grep -q partial").c_str()) != 0);  // nothing half-written
}

TEST_CASE("out of memory: a std::bad_alloc thrown by a plugin names the component, not the library") {
  const std::string dir = TempDir("oom-plugin");
  WriteFile(dir + "/c.json", R"({"name": "oom", "components": {"f": {"type": "test_crash", "params": {"mode": "bad_alloc", "at": 0.5, "above": -1}}},
     "simulation": {"t_end": 1, "dt": 0.5}})");
  const CommandResult r = Cli("run c.json --out out --quiet", dir);
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("out of memory: an allocation inside this component failed") != std::string::npos);
  CHECK(r.output.find("'f'") != std::string::npos);
  CheckNoLibraryText(r.output);
  CHECK_FALSE(Exists(dir + "/out"));
}
