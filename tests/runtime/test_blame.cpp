// Blame the right component: a run that diverges or fails names the block that produced the bad
// value (in evaluation order, not config order) and its port or state, a failure says when, and a
// tune run in which no candidate completed says so. (Both loops: test_loop_kernel.cpp.)
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

// g (first in the config) reads p.b; p's outputs do not read p.u, so p is evaluated first.
std::string GainReadsPlant(const std::string& plant, const std::string& simulation = "{\"t_end\": 1, \"dt\": 0.1}") {
  return "{\"components\": {\"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 2}}, \"p\": " + plant + "},"
         " \"connections\": [\"p.b -> g.u\", \"g.y -> p.u\"], \"simulation\": " + simulation + "}";
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("blame: a NaN output is charged to the block that produced it, with its port, not to its reader") {
  Ran r = Simulate(GainReadsPlant("{\"type\": \"test_nan_plant\", \"params\": {\"fault\": \"output\", \"port\": \"b\", \"at\": 0.5}}"));
  CHECK(r.outcome.reason == Outcome::Diverged);
  CHECK(r.outcome.t_reached == doctest::Approx(0.5));
  CHECK(r.outcome.component == "p");
  CHECK_MESSAGE(Has(r.outcome.message, "non-finite output p.b = nan"), r.outcome.message);
}

TEST_CASE("blame: a plant advanced in one call (ABI 1.2) that outputs NaN is named before its readers") {
  Ran r = Simulate("{\"components\": {\"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 0.5}},"
                   " \"plant\": {\"type\": \"test_lag\", \"params\": {\"a\": 0.5, \"nan_at\": 7}}},"
                   " \"connections\": [\"plant.y -> g.u\", \"g.y -> plant.u\"], \"simulation\": {\"t_end\": 20, \"dt\": 1}}");
  CHECK(r.outcome.reason == Outcome::Diverged);
  CHECK(r.outcome.t_reached == 7);
  CHECK(r.outcome.component == "plant");
  CHECK_MESSAGE(Has(r.outcome.message, "non-finite output plant.y = nan"), r.outcome.message);
}

TEST_CASE("blame: a non-finite derivative names the component and the state, with each integrator") {
  for (const char* integ : {"rk4", "cvode", "arkode"}) {
    CAPTURE(integ);
    Ran r = Simulate(GainReadsPlant("{\"type\": \"test_nan_plant\", \"params\": {\"states\": 2, \"fault\": \"derivative\", \"at\": 0.5}}",
                                    std::string("{\"t_end\": 1, \"dt\": 0.1, \"integrator\": \"") + integ + "\"}"));
    CHECK(r.outcome.reason == Outcome::Diverged);
    CHECK(r.outcome.component == "p");
    CHECK_MESSAGE(Has(r.outcome.message, "non-finite derivative of state 2 of 2"), r.outcome.message);
  }
}

TEST_CASE("blame: a derivative made non-finite by another block's output names that block") {
  // src.b turns NaN at t = 0.55, between two major steps: only the integrator's stages see it, and
  // the gain (first in the config) and p's derivative both read it.
  Ran r = Simulate("{\"components\": {\"g\": {\"type\": \"test_gain\"},"
                   " \"src\": {\"type\": \"test_nan_plant\", \"params\": {\"fault\": \"output\", \"at\": 0.52}},"
                   " \"p\": {\"type\": \"test_nan_plant\", \"params\": {\"states\": 1}}},"
                   " \"connections\": [\"src.b -> g.u\", \"g.y -> p.u\", \"p.a -> src.u\"],"
                   " \"simulation\": {\"t_end\": 1, \"dt\": 0.1, \"integrator\": \"rk4\"}}");
  CHECK(r.outcome.reason == Outcome::Diverged);
  CHECK(r.outcome.component == "src");
  CHECK_MESSAGE(Has(r.outcome.message, "non-finite output src.b = nan"), r.outcome.message);
}

TEST_CASE("blame: a plugin's exception says at what simulation time it was thrown") {
  Ran r = Simulate("{\"components\": {\"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"error\", \"at\": 0.3}}},"
                   " \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}");
  CHECK(r.outcome.reason == Outcome::Failed);
  CHECK(r.outcome.message == "component 'f' at t = 0.3: sensor exploded");
  // Inside the integrator: the time of the right-hand side call (RK4 stages at 0.5, 0.55, 0.6).
  r = Simulate(GainReadsPlant("{\"type\": \"test_nan_plant\", \"params\": {\"states\": 1, \"fault\": \"error\", \"at\": 0.52}}",
                              "{\"t_end\": 1, \"dt\": 0.1, \"integrator\": \"rk4\"}"));
  CHECK(r.outcome.reason == Outcome::Failed);
  CHECK(r.outcome.message == "component 'p' at t = 0.55: derivative exploded");
}

TEST_CASE("blame: a tune run in which every candidate diverged says so, in metrics.json and on stderr") {
  auto config = [](const char* mode) {
    return std::string("{\"name\": \"nan\", \"components\": {\"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"") + mode +
           "\", \"at\": 0.5}}}, \"simulation\": {\"t_end\": 1, \"dt\": 0.5},"
           " \"task\": {\"kind\": \"tune\", \"objective\": {\"signal\": \"f.y\"}, \"max_evaluations\": 8,"
           "  \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 4, \"generations\": 2}},"
           "  \"tunables\": {\"bounds\": {\"f.level\": [-1, 1]}}}}";
  };
  const std::string dir = TempDir("all-diverged");
  WriteFile(dir + "/nan.json", config("nan"));
  WriteFile(dir + "/none.json", config("none"));
  CommandResult bad = Cli("run '" + dir + "/nan.json' --out '" + dir + "/nan' --quiet");
  CHECK_MESSAGE(bad.status == 0, bad.output);
  CHECK_MESSAGE(Has(bad.output, "warning: nan: all 8 candidates diverged; the best fitness 1.5e+06 is the divergence penalty"),
                bad.output);
  CHECK(Has(bad.output, "component 'f': non-finite output f.y = nan"));
  const Json m = Json::parse(Read(dir + "/nan/metrics.json"));
  CHECK(m["all_diverged"] == true);
  CHECK(m["diverged"] == 8);

  CommandResult good = Cli("run '" + dir + "/none.json' --out '" + dir + "/none' --quiet");
  CHECK_MESSAGE(good.status == 0, good.output);
  CHECK_FALSE(Has(good.output, "diverged"));
  CHECK(Json::parse(Read(dir + "/none/metrics.json"))["all_diverged"] == false);
}
