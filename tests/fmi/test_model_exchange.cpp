// Model exchange driven by the test's own RK4 (the runtime's integrators come next session):
// Dahlquist against its exact solution, BouncingBall's first impact, the test FMU's reset event.
#include <doctest/doctest.h>

#include <cmath>

#include "cicada/fmi/instance.hpp"
#include "fmu_fixtures.hpp"

using namespace fmi_test;

namespace {

void derivatives(cf::ModelExchange& me, double t, const std::vector<double>& x, std::vector<double>& dx) {
  REQUIRE(me.SetTime(t) == CICADA_OK);
  REQUIRE(me.SetContinuousStates(x.data()) == CICADA_OK);
  REQUIRE(me.GetDerivatives(dx.data()) == CICADA_OK);
}

std::vector<double> rk4(cf::ModelExchange& me, double t, double h, const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), y(n), out(n);
  derivatives(me, t, x, k1);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k1[i];
  derivatives(me, t + 0.5 * h, y, k2);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k2[i];
  derivatives(me, t + 0.5 * h, y, k3);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
  derivatives(me, t + h, y, k4);
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return out;
}

double indicator(cf::ModelExchange& me, double t, const std::vector<double>& x) {
  REQUIRE(me.SetTime(t) == CICADA_OK);
  REQUIRE(me.SetContinuousStates(x.data()) == CICADA_OK);
  std::vector<double> z(me.number_of_event_indicators());
  REQUIRE(me.GetEventIndicators(z.data()) == CICADA_OK);
  return z.at(0);
}

// Initialisation as the standard has it: init mode, then the event iteration, then continuous time.
std::vector<double> start(cf::ModelExchange& me) {
  REQUIRE(me.EnterInitializationMode({}) == CICADA_OK);
  REQUIRE(me.ExitInitializationMode() == CICADA_OK);
  cf::EventUpdate update;
  REQUIRE(me.UpdateDiscreteStates(update) == CICADA_OK);
  REQUIRE(me.EnterContinuousTimeMode() == CICADA_OK);
  std::vector<double> x(me.number_of_states());
  REQUIRE(me.GetContinuousStates(x.data()) == CICADA_OK);
  return x;
}

struct Crossing {
  double t;
  std::vector<double> x;  // just after the crossing
};

// Fixed-step RK4 until the first indicator falls through zero, located by bisection on the step.
Crossing first_crossing(cf::ModelExchange& me, std::vector<double> x, double h, double t_end) {
  double t = 0;
  while (t < t_end) {
    const std::vector<double> next = rk4(me, t, h, x);
    if (indicator(me, t + h, next) <= 0) {
      double lo = 0, hi = h;
      for (int i = 0; i < 60 && hi - lo > 1e-15; ++i) {
        const double mid = 0.5 * (lo + hi);
        (indicator(me, t + mid, rk4(me, t, mid, x)) > 0 ? lo : hi) = mid;
      }
      return {t + hi, rk4(me, t, hi, x)};
    }
    bool event = false, stop = false;
    REQUIRE(me.CompletedIntegratorStep(event, stop) == CICADA_OK);
    x = next;
    t += h;
  }
  FAIL("no crossing before t_end");
  return {};
}

}  // namespace

TEST_CASE("model exchange: Dahlquist under RK4 agrees with x0 exp(-k t)") {
  for (int version : {2, 3}) {
    CAPTURE(version);
    const fs::path path = reference_fmu(version, "Dahlquist");
    if (path.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    const cf::Fmu fmu = cf::Fmu::Open(path, options());
    const double k = *cf::NumericStart(*fmu.description().Find("k"));
    cf::ModelExchange me(fmu, "dahlquist");
    REQUIRE(me.number_of_states() == 1);
    std::vector<double> x = start(me);
    const double x0 = x[0];
    const double h = 1e-3;
    for (int i = 0; i < 10000; ++i) {
      x = rk4(me, i * h, h, x);
      bool event = false, stop = false;
      REQUIRE(me.CompletedIntegratorStep(event, stop) == CICADA_OK);
    }
    CHECK(x[0] == doctest::Approx(x0 * std::exp(-k * 10.0)).epsilon(1e-9));
    CHECK(x0 == 1.0);
  }
}

TEST_CASE("model exchange: BouncingBall's first impact at sqrt(2 h0 / g), the velocity reversed") {
  for (int version : {2, 3}) {
    CAPTURE(version);
    const fs::path path = reference_fmu(version, "BouncingBall");
    if (path.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    const cf::Fmu fmu = cf::Fmu::Open(path, options());
    const cf::ModelDescription& md = fmu.description();
    const double g = std::fabs(*cf::NumericStart(*md.Find("g"))), e = *cf::NumericStart(*md.Find("e"));
    cf::ModelExchange me(fmu, "ball");
    const std::vector<double> x = start(me);
    const double h0 = x[0];
    const Crossing c = first_crossing(me, x, 1e-3, 3.0);
    CHECK(c.t == doctest::Approx(std::sqrt(2 * h0 / g)).epsilon(1e-10));
    REQUIRE(me.SetTime(c.t) == CICADA_OK);
    REQUIRE(me.SetContinuousStates(c.x.data()) == CICADA_OK);
    REQUIRE(me.EnterEventMode() == CICADA_OK);
    cf::EventUpdate update;
    REQUIRE(me.UpdateDiscreteStates(update) == CICADA_OK);
    CHECK(update.states_changed);
    std::vector<double> after(2);
    REQUIRE(me.GetContinuousStates(after.data()) == CICADA_OK);
    CHECK(after[1] == doctest::Approx(-e * c.x[1]).epsilon(1e-12));
    CHECK(me.EnterContinuousTimeMode() == CICADA_OK);
  }
}

TEST_CASE("model exchange: the test FMU's reset event at ln(x0 / x_low) / k restarts x at x0") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  const cf::ModelDescription& md = fmu.description();
  cf::ModelExchange me(fmu, "reset");
  REQUIRE(me.SetValue(*md.Find("k"), 1.5) == CICADA_OK);
  REQUIRE(me.SetValue(*md.Find("x_low"), 0.5) == CICADA_OK);
  const std::vector<double> x = start(me);
  const Crossing c = first_crossing(me, x, 1e-2, 5.0);
  CHECK(c.t == doctest::Approx(std::log(2.0) / 1.5).epsilon(1e-9));
  REQUIRE(me.SetTime(c.t) == CICADA_OK);
  REQUIRE(me.SetContinuousStates(c.x.data()) == CICADA_OK);
  REQUIRE(me.EnterEventMode() == CICADA_OK);
  cf::EventUpdate update;
  REQUIRE(me.UpdateDiscreteStates(update) == CICADA_OK);
  CHECK(update.states_changed);
  double after = 0, resets = 0;
  REQUIRE(me.GetContinuousStates(&after) == CICADA_OK);
  REQUIRE(me.GetValue(*md.Find("resets"), resets) == CICADA_OK);
  CHECK(after == 1.0);
  CHECK(resets == 1.0);
  double nominal = 0;
  CHECK(me.GetNominalStates(&nominal) == CICADA_OK);
  CHECK(nominal == 1.0);
}

TEST_CASE("a model-exchange call the FMU fails names the function and the time") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  cf::ModelExchange me(fmu, "failing");
  REQUIRE(me.SetValue(*fmu.description().Find("fail_at"), 1.0) == CICADA_OK);
  start(me);
  CHECK(me.SetTime(0.5) == CICADA_OK);
  CHECK(me.SetTime(1.25) == CICADA_ERROR);
  CHECK(me.last_error().find("first_order.fmu: fmi2SetTime at t = 1.25 returned Error: Error [logStatusError]: the test asked me to fail here (t = 1.25)") != std::string::npos);
  // The next failure quotes only what the FMU said since its own call began.
  CHECK(me.SetTime(1.5) == CICADA_ERROR);
  const std::string& e = me.last_error();
  CHECK(e.find("asked me to fail") == e.rfind("asked me to fail"));
  CHECK(e.find("(t = 1.5)") != std::string::npos);
  CHECK(me.log().messages().size() == 2);
}
