// CSTR kernel (cstr.hpp, cstr_steady_state.hpp): Jacobians against finite differences, the
// one-sample map against an independent Runge-Kutta-Fehlberg 7(8) integration of the equations
// written here, the steady states the thesis states (section 6.3.4.2, ERRATA C1), and the
// parameter checks. Figures: docs/cstr.md.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "cicada/numerics/systems/cstr/cstr.hpp"
#include "cicada/numerics/systems/cstr/cstr_steady_state.hpp"

namespace n = cicada::numerics;

namespace {

// Eqs. (179)-(180) typed in again from the thesis, Table 19 numbers inline.
void ReferenceRhs(const std::array<double, 2>& x, std::array<double, 2>& dx, double Tj) {
  const double rate = 6.85e11 * std::exp(-76543.704 / (8.314 * x[1])) * x[0] * x[0];
  dx[0] = 20.0 / 100.0 * (1.0 - x[0]) - 2.0 * rate;
  dx[1] = 20.0 / 100.0 * (275.0 - x[1]) + 2.0 * 596619.0 / (1000.0 * 4.2) * rate -
          20000.0 / (100.0 * 1000.0 * 4.2) * (x[1] - Tj);
}

std::array<double, 2> ReferenceStep(std::array<double, 2> x, double Tj, double dt) {
  namespace ode = boost::numeric::odeint;
  auto stepper = ode::make_controlled(1e-13, 1e-13, ode::runge_kutta_fehlberg78<std::array<double, 2>>());
  ode::integrate_adaptive(stepper, [Tj](const auto& s, auto& ds, double) { ReferenceRhs(s, ds, Tj); }, x, 0.0, dt,
                          dt / 100.0);
  return x;
}

const n::CstrStepOptions kTight{1e-13, 1e-15};

// Points: lower steady state (cA = 0.1), the unstable middle one (cA = 0.4), and a transient
// towards ignition.
const double kPoints[][3] = {{0.1, 367.449, 218.778}, {0.4, 326.088, 182.685}, {0.5, 340.0, 300.0}};

}  // namespace

TEST_CASE("cstr: the analytic Jacobian of the right-hand side matches central differences") {
  const n::CstrParameters p;
  for (const auto& pt : kPoints) {
    const n::CstrState x{pt[0], pt[1]};
    const n::CstrJacobian J = n::CstrRhsJacobian(p, x, pt[2]);
    const double h[3] = {1e-6, 1e-4, 1e-4};
    for (int j = 0; j < 3; ++j) {
      double a[3] = {pt[0], pt[1], pt[2]}, b[3] = {pt[0], pt[1], pt[2]};
      a[j] += h[j];
      b[j] -= h[j];
      const n::CstrState fa = n::CstrRhs(p, {a[0], a[1]}, a[2]), fb = n::CstrRhs(p, {b[0], b[1]}, b[2]);
      for (int i = 0; i < 2; ++i) {
        const double fd = (fa[i] - fb[i]) / (2.0 * h[j]);
        CHECK(J[i][j] == doctest::Approx(fd).epsilon(1e-6).scale(1.0));
      }
    }
  }
}

TEST_CASE("cstr: the one-sample sensitivities match finite differences of the step") {
  const n::CstrParameters p;
  const double dt = 0.5;
  for (const auto& pt : kPoints) {
    n::CstrJacobian S{};
    const n::CstrState x{pt[0], pt[1]};
    n::CstrStep(p, x, pt[2], dt, &S);
    const double h[3] = {1e-5, 1e-3, 1e-3};
    for (int j = 0; j < 3; ++j) {
      double a[3] = {pt[0], pt[1], pt[2]}, b[3] = {pt[0], pt[1], pt[2]};
      a[j] += h[j];
      b[j] -= h[j];
      const n::CstrState ya = n::CstrStep(p, {a[0], a[1]}, a[2], dt, nullptr, kTight);
      const n::CstrState yb = n::CstrStep(p, {b[0], b[1]}, b[2], dt, nullptr, kTight);
      for (int i = 0; i < 2; ++i) {
        const double fd = (ya[i] - yb[i]) / (2.0 * h[j]);
        INFO("point cA=" << pt[0] << " row " << i << " column " << j << ": " << S[i][j] << " vs " << fd);
        CHECK(S[i][j] == doctest::Approx(fd).epsilon(1e-6).scale(1e-3));
      }
    }
  }
}

TEST_CASE("cstr: the one-sample map agrees with an independent Fehlberg 7(8) integration") {
  const n::CstrParameters p;
  // From the lower steady state through ignition and back: Tj steps every 0.5 s.
  const double Tj[] = {218.778, 350.0, 350.0, 300.0, 164.0, 164.0, 250.0, 182.685};
  n::CstrState x{0.1, 367.449};
  std::array<double, 2> ref{0.1, 367.449};
  for (double tj : Tj) {
    for (int k = 0; k < 4; ++k) {
      x = n::CstrStep(p, x, tj, 0.5);
      ref = ReferenceStep(ref, tj, 0.5);
      CHECK(x[0] == doctest::Approx(ref[0]).epsilon(1e-8).scale(1.0));
      CHECK(x[1] == doctest::Approx(ref[1]).epsilon(1e-9));
    }
  }
}

TEST_CASE("cstr: three steady states for Tj inside the multiplicity range, one outside") {
  const n::CstrParameters p;
  double lo = 0, hi = 0;
  REQUIRE(n::CstrMultiplicityRange(p, 250.0, 500.0, &lo, &hi));
  MESSAGE("three steady states for Tj in (" << lo << ", " << hi << ") K");
  // The thesis: "roughly 170-290 K"; measured 166.01-298.11 K (docs/cstr.md).
  CHECK(lo == doctest::Approx(166.01).epsilon(1e-4));
  CHECK(hi == doctest::Approx(298.11).epsilon(1e-4));

  for (double tj : {lo + 0.5, 182.685, 230.0, 270.0, hi - 0.5}) {
    const auto ss = n::CstrSteadyStates(p, tj);
    REQUIRE(ss.size() == 3);
    CHECK(ss[0].stable);
    CHECK_FALSE(ss[1].stable);
    CHECK(ss[2].stable);
    CHECK(ss[0].cA > ss[1].cA);  // ordered by temperature: the cold state converts least
    CHECK(ss[1].cA > ss[2].cA);
    for (const auto& s : ss) {
      const n::CstrState f = n::CstrRhs(p, {s.cA, s.T}, tj);
      CHECK(std::fabs(f[0]) < 1e-9);
      CHECK(std::fabs(f[1]) < 1e-7);
    }
  }
  CHECK(n::CstrSteadyStates(p, lo - 1.0).size() == 1);
  CHECK(n::CstrSteadyStates(p, hi + 1.0).size() == 1);
}

TEST_CASE("cstr: cA = 0.4 is the unstable middle steady state at Tj = 182.69 K, T = 326.09 K") {
  const n::CstrParameters p;
  const n::CstrSteadyState s = n::CstrSteadyStateAtConcentration(p, 0.4);
  CHECK(s.Tj == doctest::Approx(182.685).epsilon(1e-5));
  CHECK(s.T == doctest::Approx(326.088).epsilon(1e-5));
  CHECK_FALSE(s.stable);
  CHECK(s.eig_re[0] == doctest::Approx(-0.164).epsilon(5e-3));
  CHECK(s.eig_re[1] == doctest::Approx(0.592).epsilon(5e-3));
  const auto ss = n::CstrSteadyStates(p, s.Tj);
  REQUIRE(ss.size() == 3);
  CHECK(ss[1].cA == doctest::Approx(0.4).epsilon(1e-9));
  CHECK(ss[1].T == doctest::Approx(s.T).epsilon(1e-10));

  // The initial state of the experiments: the stable steady state with cA = 0.1, the hot
  // (ignited) branch, "lower" in the thesis's sense of low concentration.
  const n::CstrSteadyState low = n::CstrSteadyStateAtConcentration(p, 0.1);
  CHECK(low.stable);
  CHECK(low.Tj == doctest::Approx(218.778).epsilon(1e-5));
  CHECK(low.T == doctest::Approx(367.449).epsilon(1e-5));
  const auto at_low = n::CstrSteadyStates(p, low.Tj);
  REQUIRE(at_low.size() == 3);
  CHECK(at_low[2].cA == doctest::Approx(0.1).epsilon(1e-9));
  CHECK(at_low[2].stable);
}

TEST_CASE("cstr: non-physical parameters and inputs are refused, naming the parameter") {
  n::CstrParameters p;
  p.V = -100.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("parameter V"), std::invalid_argument);
  p = {};
  p.F = 0.0;
  CHECK_THROWS_WITH_AS(n::CstrSteadyStates(p, 200.0), doctest::Contains("parameter F"), std::invalid_argument);
  p = {};
  p.dH = -1.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("parameter dH"), std::invalid_argument);
  p = {};
  CHECK_THROWS_WITH_AS(n::CstrStep(p, {0.1, 360.0}, 200.0, 0.0), doctest::Contains("dt"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(n::CstrStep(p, {0.1, -1.0}, 200.0, 0.5), doctest::Contains("temperature"),
                       std::invalid_argument);
  CHECK_THROWS_AS(n::CstrSteadyStateAtConcentration(p, 1.2), std::invalid_argument);
}
