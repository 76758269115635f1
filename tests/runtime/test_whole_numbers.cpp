// Issue 22, class 7: whole numbers are read one way for every key (whole_number.hpp): 2.0 and 2e0
// are 2 wherever 2 is taken, a fraction is "not whole", a whole number outside the key's range is
// "out of range", and --seed past 2^64 - 1 is refused instead of saturated.
#include <optional>

#include <doctest/doctest.h>

#include "cicada/runtime/whole_number.hpp"
#include "support.hpp"

using namespace test;

namespace {

const char* kTune = R"({
  "name": "whole",
  "components": {
    "reference": { "type": "sine", "params": { "amplitude": 1.0, "period": 20.0 } },
    "controller": { "type": "pid", "params": { "kp": 0.5, "ki": 0.2, "dt": 1.0 } },
    "plant": { "type": "narx", "params": { "dt": 1.0 } }
  },
  "connections": ["reference.r -> controller.r", "plant.y -> controller.y", "controller.u -> plant.u"],
  "simulation": { "t_end": 20.0, "dt": 1.0 },
  "task": {
    "kind": "tune",
    "objective": { "metric": "sae", "reference": "reference.r", "output": "plant.y" },
    "optimizer": { "type": "pso", "params": { "swarm_size": 4, "generations": 2 } },
    "tunables": { "bounds": { "controller.kp": [0.0, 5.0], "controller.ki": [0.0, 3.0] } },
    "max_evaluations": 8,
    "seed": 1
  }
})";

// The ConfigError's text for the tune above with one --set ("" when it loads).
std::string Refusal(const std::string& dir, const std::string& set, std::optional<Experiment>* loaded = nullptr) {
  WriteFile(dir + "/t.json", kTune);
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = {set};
  try {
    if (loaded) loaded->emplace(LoadExperiment(dir + "/t.json", ro, Registry()));
    else LoadExperiment(dir + "/t.json", ro, Registry());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

struct Accepted {
  const char* set;
  const char* resolved_pointer;  // in config.resolved.json
  Json value;
};

struct Refused {
  const char* set;
  const char* says;
};

}  // namespace

TEST_CASE("whole numbers: 2.0, 2e0 and 2 are the same number for every integer key and parameter") {
  const std::string dir = TempDir("whole-accepted");
  const Accepted cases[] = {
      {"task.seed=1.0", "/task/seed", 1},
      {"task.seed=1e0", "/task/seed", 1},
      {"task.seed=18446744073709551615", "/task/seed", 18446744073709551615ull},
      {"task.threads=1.0", "/task/threads", 1},
      {"task.max_evaluations=8.0", "/task/max_evaluations", 8},
      {"task.max_evaluations=1.8e3", "/task/max_evaluations", 1800},
      {"task.converged_decimals=2.0", "", Json()},
      // Integer plugin parameters reach the plugin, and the resolved config, as integers.
      {"task.optimizer.params.swarm_size=4.0", "/task/optimizer/params/swarm_size", 4},
      {"components.reference.params.preview=1e0", "/components/reference/params/preview", 1},
  };
  for (const Accepted& c : cases) {
    INFO(c.set);
    std::optional<Experiment> e;
    CHECK(Refusal(dir, c.set, &e) == "");
    if (*c.resolved_pointer && e) {
      const Json& got = e->plan.resolved[Json::json_pointer(c.resolved_pointer)];
      CHECK(got == c.value);
      CHECK(got.is_number_integer());
    }
  }
}

TEST_CASE("whole numbers: a fraction is not whole, a whole number outside the range is out of range") {
  const std::string dir = TempDir("whole-refused");
  const Refused cases[] = {
      {"task.threads=2.5", "task.threads must be a whole number from 0 to 1048576 (0 = every core), got 2.5"},
      {"task.threads=-1", "task.threads = -1 is out of range: it must be from 0 to 1048576"},
      {"task.threads=1e12", "task.threads = 1000000000000.0 is out of range"},
      {"task.seed=-1", "task.seed = -1 is out of range: it must be from 0 to 18446744073709551615"},
      {"task.seed=18446744073709551616", "task.seed = 1.8446744073709552e+19 is out of range"},
      {"task.seed=1e30", "task.seed = 1e+30 is out of range"},
      {"task.seed=0.5", "task.seed must be a whole number from 0 to 18446744073709551615, got 0.5"},
      {"task.max_evaluations=-5", "task.max_evaluations = -5 is out of range: it must be from 0 to 1000000000000"},
      {"task.max_evaluations=1e300", "task.max_evaluations = 1e+300 is out of range"},
      {"task.max_evaluations=10.5", "task.max_evaluations must be a whole number"},
      {"task.converged_decimals=16", "task.converged_decimals = 16 is out of range: it must be from 0 to 15"},
      {"task.converged_decimals=2.5", "task.converged_decimals must be a whole number from 0 to 15"},
      {"task.optimizer.params.swarm_size=4.5", "parameter 'swarm_size' must be a whole number, got 4.5"},
      {"task.optimizer.params.swarm_size=1e300", "parameter 'swarm_size' = 1e+300 is outside its bounds"},
  };
  for (const Refused& c : cases) {
    INFO(c.set);
    const std::string m = Refusal(dir, c.set);
    INFO(m);
    CHECK(m.find(c.says) != std::string::npos);
    // An out-of-range number is never called "not whole".
    CHECK((m.find("whole number") != std::string::npos) == (std::string(c.says).find("whole number") != std::string::npos));
  }
}

TEST_CASE("whole numbers: the reader itself, at the edges of int64 and uint64") {
  using V = WholeNumber::Verdict;
  struct Case {
    Json v;
    int64_t lo, hi;
    V verdict;
    int64_t value;
  };
  const Case cases[] = {
      {Json(2.0), 0, 10, V::kWhole, 2},
      {Json(-3), -5, 5, V::kWhole, -3},
      {Json(INT64_MIN), INT64_MIN, 0, V::kWhole, INT64_MIN},
      {Json(INT64_MAX), 0, INT64_MAX, V::kWhole, INT64_MAX},
      {Json(9223372036854775808ull), 0, INT64_MAX, V::kOutOfRange, 0},
      {Json(9.3e18), 0, INT64_MAX, V::kOutOfRange, 0},
      {Json(11), 0, 10, V::kOutOfRange, 0},
      {Json(2.5), 0, 10, V::kNotWhole, 0},
      {Json("2"), 0, 10, V::kNotWhole, 0},
      {Json(), 0, 10, V::kNotWhole, 0},
  };
  for (const Case& c : cases) {
    INFO(c.v.dump());
    const WholeNumber w = ReadWhole(c.v, c.lo, c.hi);
    CHECK(w.verdict == c.verdict);
    if (c.verdict == V::kWhole) CHECK(w.value == c.value);
  }
  CHECK(ReadUnsignedWholeText("18446744073709551615").unsigned_value == UINT64_MAX);
  CHECK(ReadUnsignedWholeText("18446744073709551616").verdict == V::kOutOfRange);
  CHECK(ReadUnsignedWholeText("1.0").unsigned_value == 1);
  CHECK(ReadUnsignedWholeText("x").verdict == V::kNotWhole);
}

TEST_CASE("whole numbers: --seed and --threads are read as task.seed and task.threads") {
  const std::string dir = TempDir("whole-cli");
  WriteFile(dir + "/t.json", kTune);
  const Refused cases[] = {
      {"--seed 18446744073709551616", "--seed = 18446744073709551616 is out of range: it must be from 0 to 18446744073709551615"},
      {"--seed 99999999999999999999999", "--seed = 99999999999999999999999 is out of range"},
      {"--seed 1.5", "--seed must be a whole number from 0 to 18446744073709551615, got 1.5"},
      {"--threads 2.5", "--threads must be a whole number from 0 to 1048576 (0 = every core), got 2.5"},
      {"--threads 4294967297", "--threads = 4294967297 is out of range"},
  };
  for (const Refused& c : cases) {
    const CommandResult r = Cli("run '" + dir + "/t.json' " + c.set + " --quiet --out '" + dir + "/out'");
    INFO(c.set << "\n" << r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find(c.says) != std::string::npos);
    CHECK_FALSE(Exists(dir + "/out"));
  }
  const CommandResult ok = Cli("run '" + dir + "/t.json' --seed 7.0 --threads 1.0 --quiet --out '" + dir + "/ok'");
  INFO(ok.output);
  CHECK(ok.status == 0);
}
