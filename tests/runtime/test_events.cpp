// Events (ABI 1.6) through the runtime's integrators: a bouncing ball, native (tests/plugins/
// bouncer, through the SDK) and the Reference FMUs' BouncingBall (FMI 2.0 and 3.0, model exchange).
// The first impact is at sqrt(2 h0 / g); each bounce multiplies the speed by e, so the n-th
// impact is at t1 (1 + 2 e + ... + 2 e^(n-1)). The impact times are read back from the recorded
// velocity: between impacts n and n+1, v(t) = e^n g t1 - g (t - t_n), whatever the sample grid.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

constexpr double kH0 = 1.0, kE = 0.7;

std::string Config(const std::string& plant, const std::string& integrator, const std::string& extra) {
  return R"({"name": "ball", "components": {"plant": )" + plant + R"(},
    "simulation": {"t_end": 2.5, "dt": 0.01, "integrator": ")" + integrator + R"(", )" + extra + R"(},
    "task": {"kind": "simulate"}})";
}

std::string Native(const std::string& params = "{}") { return R"({"type": "test_bouncer", "params": )" + params + "}"; }

struct Ball {
  std::vector<double> t, h, v;
};

Ball Run(const std::string& cfg, const std::string& h = "plant.h", const std::string& v = "plant.v") {
  const Ran r = Simulate(cfg);
  REQUIRE_MESSAGE(r.outcome.reason == Outcome::Completed, r.outcome.message);
  return Ball{r.ts->Column("t"), r.ts->Column(h), r.ts->Column(v)};
}

// The impact times the recorded velocity implies: at each upward jump of v, the sample after it
// gives t_n = t_k - (v_up - v_k) / g with v_up = e^n g t1 (t1 exact), so that an error in the
// event's location shows as an error in t_n.
std::vector<double> Impacts(const Ball& b, double g) {
  std::vector<double> out;
  const double t1 = std::sqrt(2 * kH0 / g);
  for (size_t k = 1; k < b.v.size(); ++k)
    if (b.v[k] > b.v[k - 1] + 1e-9) {
      const double v_up = std::pow(kE, (double)out.size() + 1) * g * t1;
      out.push_back(b.t[k] - (v_up - b.v[k]) / g);
    }
  return out;
}

double ExactImpact(int n, double g) {  // n = 0: the first
  double t = std::sqrt(2 * kH0 / g), sum = t;
  for (int i = 1; i <= n; ++i) sum += 2 * t * std::pow(kE, i);
  return sum;
}

double Lowest(const Ball& b) {
  double lo = HUGE_VAL;
  for (double h : b.h) lo = std::min(lo, h);
  return lo;
}

void CheckBounces(const Ball& b, double g, double tol) {
  const std::vector<double> at = Impacts(b, g);
  REQUIRE(at.size() >= 3);  // several bounces within 2.5 s (the 5th is at 2.24 s)
  for (int n = 0; n < 3; ++n) CHECK_MESSAGE(std::fabs(at[n] - ExactImpact(n, g)) < tol, "impact " << n << " at " << at[n]);
  CHECK(Lowest(b) > -tol);
}

std::string ReferenceFmu(const std::string& version) {
  const std::string p = std::string(CICADA_SOURCE_DIR) + "/../shared/fmus/" + version + "/BouncingBall.fmu";
  return std::filesystem::exists(p) ? p : "";
}

void PrivateCache() {
  static const std::string dir = TempDir("fmu-cache-events");
  setenv("XDG_CACHE_HOME", dir.c_str(), 1);
}

}  // namespace

TEST_CASE("events: a native bouncing ball under CVODE bounces at sqrt(2 h0/g) and after, within the tolerance") {
  const Ball b = Run(Config(Native(), "cvode", R"("rtol": 1e-10, "atol": 1e-12)"));
  CheckBounces(b, 9.81, 1e-7);
}

TEST_CASE("events: the same under ARKODE") {
  const Ball b = Run(Config(Native(), "arkode", R"("rtol": 1e-10, "atol": 1e-12)"));
  CheckBounces(b, 9.81, 1e-7);
}

TEST_CASE("events: the same under RK4, the event located by bisection to 1e-13 relative") {
  // RK4 is exact on h'' = -g, so what remains is the location: far below 1e-10.
  const Ball b = Run(Config(Native(), "rk4", R"("max_step": 0.002)"));
  CheckBounces(b, 9.81, 1e-10);
}

TEST_CASE("events: a time event between major steps changes the state there, under CVODE and RK4") {
  // A kick of +1 m/s at t = 0.205 (inside the major step [0.20, 0.21)): h(t) = h0 - g t^2 / 2 +
  // (t - 0.205) for t in (0.205, first impact).
  for (const char* integrator : {"cvode", "rk4"}) {
    CAPTURE(integrator);
    const Ball b = Run(Config(Native(R"({"kick_at": 0.205, "kick": 1.0})"), integrator, R"("rtol": 1e-10, "atol": 1e-12)"));
    const size_t k = 30;  // t = 0.30
    REQUIRE(b.t[k] == doctest::Approx(0.30));
    CHECK(b.h[k] == doctest::Approx(kH0 - 9.81 * 0.09 / 2 + (0.30 - 0.205)).epsilon(1e-9));
    CHECK(b.v[20] == doctest::Approx(-9.81 * 0.20).epsilon(1e-9));  // before the kick
  }
}

TEST_CASE("events: the Reference FMUs' BouncingBall (FMI 2.0 and 3.0) in model exchange, CVODE and RK4") {
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  for (const char* version : {"fmi2", "fmi3"}) {
    CAPTURE(version);
    const std::string file = ReferenceFmu(version);
    if (file.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    const std::string plant = R"({"type": "fmu", "params": {"file": ")" + file + R"("}})";
    // auto picks model exchange now that events are supported
    const Compiled c = Compile(Config(plant, "cvode", R"("rtol": 1e-10, "atol": 1e-12)"));
    CHECK(c.plan.n_states == 2);
    const Ball cv = Run(Config(plant, "cvode", R"("rtol": 1e-10, "atol": 1e-12)"));
    CheckBounces(cv, 9.81, 1e-7);
    const Ball rk = Run(Config(plant, "rk4", R"("max_step": 0.002)"));
    CheckBounces(rk, 9.81, 1e-10);
  }
}

namespace {

std::string InputEventFmu() { return std::string(CICADA_TEST_PLUGIN_DIR) + "/../fmus/input_event.fmu"; }

// A discrete random source (held 0.5 s, in [0, 1]) drives input_event.fmu, whose one indicator is
// u - 0.5: a crossing happens only when the source samples, between two integrations.
Ran InputEvents(const std::string& integrator) {
  return Simulate(R"({"name": "input_event", "components": {
      "source": {"type": "random_hold", "params": {"low": 0, "high": 1, "hold": 0.5, "seed": 3}},
      "plant": {"type": "fmu", "params": {"file": ")" + InputEventFmu() + R"("}}},
    "connections": ["source.r -> plant.u"],
    "simulation": {"t_end": 10, "dt": 0.5, "integrator": ")" + integrator + R"(", "rtol": 1e-10, "atol": 1e-12},
    "task": {"kind": "simulate"}})");
}

}  // namespace

TEST_CASE("events: an input that flips an indicator at a sample hit is an event there, under CVODE, ARKODE and RK4") {
  // What the FMU must show if every such crossing is handled at its sample time t_j (FMI: after
  // new inputs, evaluate the indicators, and enter event mode if one changed sign): the row at
  // t_k holds crossings = the flips at j < k, and x = t_k - the last of them (the FMU's output at
  // t_k is read before the event at t_k). Without the check at the restart the integrators only
  // compare indicators under one held input, never see a flip, and x grows as t.
  if (!Registry().FindBlock("fmu")) { MESSAGE("skipped: the fmu plugin is not built (no cicada_fmi)"); return; }
  PrivateCache();
  for (const std::string integrator : {"cvode", "arkode", "rk4"}) {
    CAPTURE(integrator);
    const Ran r = InputEvents(integrator);
    REQUIRE_MESSAGE(r.outcome.reason == Outcome::Completed, r.outcome.message);
    const std::vector<double> t = r.ts->Column("t"), u = r.ts->Column("source.r");
    const std::vector<double> x = r.ts->Column("plant.x"), crossings = r.ts->Column("plant.crossings");
    // The FMU starts below the threshold (u's start is 0): seed 3's first value is too, so the
    // first sample is no crossing (cicada's init gives an FMU no inputs, docs/fmi.md).
    REQUIRE(u[0] < 0.5);
    int flips = 0;
    double last = 0.0;
    for (size_t k = 0; k < t.size(); ++k) {
      CAPTURE(t[k]);
      CHECK(crossings[k] == flips);
      CHECK(x[k] == doctest::Approx(t[k] - last).epsilon(1e-9));
      if (k > 0 && (u[k] > 0.5) != (u[k - 1] > 0.5)) ++flips, last = t[k];
    }
    CHECK(flips >= 4);  // the case is not vacuous: seed 3 crosses often in 10 s
  }
}
