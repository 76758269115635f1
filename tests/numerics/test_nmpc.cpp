// The NMPC solver of thesis 6.3.2 (nmpc.hpp): cost gradient, settings checks, failure handling,
// constraints, and the NARX closed loop of Table 18 with the true model.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cicada/numerics/systems/cstr/cstr_steady_state.hpp"
#include "cicada/numerics/control/nmpc.hpp"
#include "nmpc_test_models.hpp"

namespace cn = cicada::numerics;
using nmpc_test::NarxModel;

namespace {

// max_p |g_p - fd_p| / max_p |g_p|, fd by central differences of Cost (h = step * max(1, |du|)).
double GradientError(cn::Nmpc& c, const std::vector<double>& ref, std::vector<double> du, double step = 1e-6) {
  std::vector<double> g(du.size());
  c.Cost(ref.data(), du.data(), g.data());
  double err = 0, scale = 0;
  for (size_t p = 0; p < du.size(); ++p) {
    const double h = step * std::max(1.0, std::abs(du[p])), d0 = du[p];
    du[p] = d0 + h;
    const double jp = c.Cost(ref.data(), du.data(), nullptr);
    du[p] = d0 - h;
    const double jm = c.Cost(ref.data(), du.data(), nullptr);
    du[p] = d0;
    err = std::max(err, std::abs(g[p] - (jp - jm) / (2 * h)));
    scale = std::max(scale, std::abs(g[p]));
  }
  return err / scale;
}

cn::NmpcSettings Table17() {
  cn::NmpcSettings s;
  s.hp = 10, s.hu = 8, s.mu = {1.65}, s.rho = {0.7}, s.du_min = {-0.1}, s.du_max = {0.1};
  return s;
}

// History of a NARX plant that has been driven by u(k) = 0.3 sin(k / 4).
void WarmNarx(cn::Nmpc& c) {
  const double y0 = 0, u0 = 0;
  c.Reset(&y0, &u0);
  double y[3] = {0, 0, 0}, u[4] = {0, 0, 0, 0};
  for (int k = 1; k <= 12; ++k) {
    const double yk = 0.72 * y[0] + 0.025 * y[1] * u[0] + 0.01 * u[1] * u[1] + 0.2 * u[2];
    y[1] = y[0], y[0] = yk;
    c.Observe(&yk);
    const double uk = 0.3 * std::sin(k / 4.0);
    std::rotate(u, u + 3, u + 4), u[0] = uk;
    if (k < 12) c.RecordInput(&uk);  // applied without solving
  }
}

}  // namespace

TEST_CASE("nmpc: the analytic cost gradient agrees with finite differences (NARX, eq. 176)") {
  NarxModel narx;
  cn::Nmpc c(nmpc_test::NarxLayout(), Table17());
  c.SetModels({&narx});
  WarmNarx(c);
  std::vector<double> ref(10);
  for (int i = 0; i < 10; ++i) ref[i] = std::sin((13 + i) * M_PI / 100);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> du(8);
    for (double& v : du) v = d(rng);
    const double err = GradientError(c, ref, du);
    MESSAGE("relative gradient error " << err);
    CHECK(err < 1e-6);
  }
}

TEST_CASE("nmpc: the analytic gradient agrees through two chained models, scaling and weights") {
  nmpc_test::ChainA a;
  nmpc_test::ChainB b;
  cn::NmpcSettings s;
  s.hp = 7, s.hu = 3, s.mu = {0.5, 0.5, 1, 1, 2, 2, 3}, s.rho = {0.1, 0.2, 0.2};
  s.output_weight = {1.0, 0.3};
  s.output_scale = {{0.0, 0.5}, {1.0, 2.0}};
  s.input_scale = {{-1.0, 3.0}, {0.0, 0.25}};
  cn::Nmpc c(nmpc_test::ChainLayout(), s);
  c.SetModels({&a, &b});
  const double y0[2] = {0.2, -0.1}, u0[2] = {0.4, 0.1};
  c.Reset(y0, u0);
  const double y1[2] = {0.25, -0.05};
  c.Observe(y1);
  std::vector<double> ref(14);
  for (int i = 0; i < 14; ++i) ref[i] = 0.1 * i - 0.3;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> du(6);
    for (double& v : du) v = d(rng);
    const double err = GradientError(c, ref, du);
    MESSAGE("relative gradient error " << err);
    CHECK(err < 1e-6);
  }
  // The same with both models behind Predict only: the finite-difference Jacobian fallback.
  nmpc_test::WithoutJacobian fa(a), fb(b);
  cn::Nmpc f(nmpc_test::ChainLayout(), s);
  f.SetModels({&fa, &fb});
  f.Reset(y0, u0);
  f.Observe(y1);
  const std::vector<double> du{0.3, -0.2, 0.1, 0.5, -0.4, 0.2};
  std::vector<double> ga(6), gf(6);
  CHECK(c.Cost(ref.data(), du.data(), ga.data()) == f.Cost(ref.data(), du.data(), gf.data()));
  for (int p = 0; p < 6; ++p) CHECK(gf[p] == doctest::Approx(ga[p]).epsilon(1e-8).scale(1e-6));
}

TEST_CASE("nmpc: settings that break the formulation are refused") {
  const auto narx = nmpc_test::NarxLayout();
  auto s = Table17();
  s.hu = 11;
  CHECK_THROWS_WITH_AS(cn::Nmpc(narx, s), "nmpc: the control horizon Hu = 11 exceeds the prediction horizon Hp = 10",
                       std::invalid_argument);
  s = Table17();
  s.mu = {1, 1, 2, 2, 2, 1.5, 3, 3, 3, 3};
  CHECK_THROWS_WITH_AS(cn::Nmpc(narx, s),
                       "nmpc: mu must be non-decreasing (eq. 165, the stability condition of Theorem 4): mu(6) = 1.5 < mu(5) = 2",
                       std::invalid_argument);
  s = Table17();
  s.rho = {0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.6};
  CHECK_THROWS_WITH_AS(cn::Nmpc(narx, s),
                       "nmpc: rho must be non-decreasing (eq. 166, the stability condition of Theorem 4): rho(8) = 0.6 < rho(7) = 0.7",
                       std::invalid_argument);
  s = Table17();
  s.mu = {1, 2};
  CHECK_THROWS_WITH_AS(cn::Nmpc(narx, s), "nmpc: mu has 2 values; give one, or 10", std::invalid_argument);
  s = Table17();
  s.du_min = {0.05};
  CHECK_THROWS_AS(cn::Nmpc(narx, s), std::invalid_argument);
  s = Table17();
  s.output_scale = {{0, 0}};
  CHECK_THROWS_WITH_AS(cn::Nmpc(narx, s), "nmpc: output_scale[0].range = 0 must be finite and > 0", std::invalid_argument);
  // Increasing sequences are accepted.
  s = Table17();
  s.mu = {1, 1, 2, 2, 2, 2.5, 3, 3, 3, 3};
  CHECK_NOTHROW(cn::Nmpc(narx, s));
}

TEST_CASE("nmpc: a model of the wrong size is refused when the models are set") {
  nmpc_test::NanModel four_inputs(4, 1);
  cn::Nmpc c(nmpc_test::NarxLayout(), Table17());
  CHECK_THROWS_WITH_AS(c.SetModels({&four_inputs}),
                       "nmpc: prediction model 0 (predicts y0) has 4 inputs; its regressor in the layout has 5 entries",
                       std::invalid_argument);
}

TEST_CASE("nmpc: a model that produces NaN is a counted failed solve that keeps the shifted plan") {
  NarxModel narx;
  nmpc_test::NanModel nan(5, 1);
  cn::Nmpc c(nmpc_test::NarxLayout(), Table17());
  c.SetModels({&narx});
  WarmNarx(c);
  std::vector<double> ref(10, 0.8);
  double u = 0;
  const double u_prev = c.history().input(0, 0);
  const cn::NmpcResult first = c.Solve(ref.data(), &u);
  REQUIRE(first.status == cn::NmpcStatus::Converged);
  const std::vector<double> plan = c.plan();
  CHECK(u == doctest::Approx(u_prev + plan[0]));
  CHECK(std::abs(plan[1]) > 1e-3);  // a non-trivial plan to shift
  c.SetModels({&nan});
  const double y = 0.1;
  c.Observe(&y);
  double u2 = 0;
  cn::NmpcResult r;
  CHECK_NOTHROW(r = c.Solve(ref.data(), &u2));
  CHECK(r.status == cn::NmpcStatus::ModelFailed);
  CHECK(nan.calls > 0);
  CHECK(std::isnan(r.cost));
  CHECK(c.counters().solves == 2);
  CHECK(c.counters().failures == 1);
  CHECK(c.counters().model_failures == 1);
  for (int q = 0; q + 1 < 8; ++q) CHECK(c.plan()[q] == doctest::Approx(plan[q + 1]));
  CHECK(c.plan()[7] == 0.0);
  CHECK(u2 == doctest::Approx(u + plan[1]));
}

TEST_CASE("nmpc: the evaluation budget running out is a counted failure, not a throw") {
  NarxModel narx;
  auto s = Table17();
  s.max_evaluations = 2;
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&narx});
  WarmNarx(c);
  std::vector<double> ref(10, 0.8);
  double u = 0;
  const double u_prev = c.history().input(0, 0);
  const cn::NmpcResult r = c.Solve(ref.data(), &u);
  CHECK(r.status == cn::NmpcStatus::NotConverged);
  CHECK(c.counters().not_converged == 1);
  CHECK(c.counters().failures == 1);
  CHECK(u == u_prev);  // the shifted plan of a zero plan: no move
}

TEST_CASE("nmpc: u bounds and du bounds hold along the plan") {
  NarxModel narx;
  auto s = Table17();
  s.u_min = {-0.05}, s.u_max = {0.12};
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&narx});
  const double y0 = 0, u0 = 0;
  c.Reset(&y0, &u0);
  c.Observe(&y0);
  std::vector<double> ref(10, 0.9);  // wants far more input than u_max allows
  double u = 0;
  REQUIRE(c.Solve(ref.data(), &u).status == cn::NmpcStatus::Converged);
  double uq = u0;
  for (int q = 0; q < 8; ++q) {
    CHECK(c.plan()[q] >= -0.1 - 1e-9);
    CHECK(c.plan()[q] <= 0.1 + 1e-9);
    uq += c.plan()[q];
    CHECK(uq <= 0.12 + 1e-8);
    CHECK(uq >= -0.05 - 1e-8);
  }
  CHECK(uq == doctest::Approx(0.12).epsilon(1e-6));  // pushed to the bound
}

TEST_CASE("nmpc: the terminal constraint is met when feasible and relaxed (counted) when not") {
  NarxModel narx;
  auto s = Table17();
  s.terminal_constraint = true;
  s.du_min = {-1}, s.du_max = {1};
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&narx});
  const double y0 = 0, u0 = 0;
  c.Reset(&y0, &u0);
  c.Observe(&y0);
  std::vector<double> ref(10, 0.3);
  double u = 0;
  cn::NmpcResult r = c.Solve(ref.data(), &u);
  CHECK(r.status == cn::NmpcStatus::Converged);
  CHECK(r.terminal_residual <= 1e-6);
  CHECK(c.counters().terminal_relaxations == 0);
  // |du| <= 0.001 for 8 moves cannot reach 3.0 in 10 steps: infeasible, relaxed.
  s.du_min = {-0.001}, s.du_max = {0.001};
  cn::Nmpc t(nmpc_test::NarxLayout(), s);
  t.SetModels({&narx});
  t.Reset(&y0, &u0);
  t.Observe(&y0);
  std::vector<double> far(10, 3.0);
  r = t.Solve(far.data(), &u);
  CHECK(r.status == cn::NmpcStatus::TerminalRelaxed);
  CHECK(r.terminal_residual > 1);
  CHECK(t.counters().terminal_relaxations == 1);
  CHECK(t.counters().failures == 0);
  CHECK(u == doctest::Approx(0.001));
}

TEST_CASE("nmpc: closed-loop NARX tracking of r(k) = sin(k pi / 100) with the true model (Table 17)") {
  NarxModel narx;
  cn::Nmpc c(nmpc_test::NarxLayout(), Table17());
  c.SetModels({&narx});
  const double zero = 0;
  c.Reset(&zero, &zero);
  const auto r = [](int k) { return std::sin(k * M_PI / 100); };
  double y1 = 0, y2 = 0, u1 = 0, u2 = 0, u3 = 0, abs_sum = 0;
  std::vector<double> ref(10);
  for (int k = 1; k <= 400; ++k) {
    const double y = 0.72 * y1 + 0.025 * y2 * u1 + 0.01 * u2 * u2 + 0.2 * u3;  // eq. (176)
    abs_sum += std::abs(r(k) - y);
    c.Observe(&y);
    for (int i = 0; i < 10; ++i) ref[i] = r(k + 1 + i);
    double u = 0;
    c.Solve(ref.data(), &u);
    y2 = y1, y1 = y, u3 = u2, u2 = u1, u1 = u;
  }
  const double mae = abs_sum / 400;
  std::printf("NARX true-model NMPC (Table 17 settings): MAE %.5f over k = 1..400, %lld solves, %lld failures, "
              "%lld evaluations\n", mae, static_cast<long long>(c.counters().solves),
              static_cast<long long>(c.counters().failures), static_cast<long long>(c.counters().evaluations));
  CHECK(c.counters().failures == 0);
  CHECK(mae < 0.05);
}

TEST_CASE("nmpc: the analytic gradient agrees with finite differences through the chained CSTR models") {
  nmpc_test::CstrTrueModel ca(0, 0.5), t(1, 0.5);
  cn::Nmpc c(nmpc_test::CstrLayout(), nmpc_test::CstrTable21());
  c.SetModels({&ca, &t});
  const cn::CstrSteadyState lower = cn::CstrSteadyStateAtConcentration(ca.p, 0.1);
  const double y0[2] = {lower.cA, lower.T};
  c.Reset(y0, &lower.Tj);
  c.Observe(y0);
  std::vector<double> ref(28);
  for (int i = 0; i < 14; ++i) ref[2 * i] = 0.4, ref[2 * i + 1] = 0;
  for (const std::vector<double>& du : {std::vector<double>{-8, -5, -2}, std::vector<double>{3, -7, 9}}) {
    // A larger difference step: the adaptive integrator's output is smooth only to ~1e-10.
    const double err = GradientError(c, ref, du, 1e-4);
    MESSAGE("relative gradient error (CSTR) " << err);
    CHECK(err < 1e-6);
  }
}

TEST_CASE("nmpc: the true-model CSTR NMPC takes cA from the lower steady state to the unstable 0.4 and holds it") {
  nmpc_test::CstrTrueModel ca(0, 0.5), t(1, 0.5);
  cn::Nmpc c(nmpc_test::CstrLayout(), nmpc_test::CstrTable21());
  c.SetModels({&ca, &t});
  const cn::CstrSteadyState lower = cn::CstrSteadyStateAtConcentration(ca.p, 0.1);
  REQUIRE(lower.stable);
  cn::CstrState x{lower.cA, lower.T};
  double tj = lower.Tj;
  c.Reset(x.data(), &tj);
  std::vector<double> ref(28);
  for (int i = 0; i < 14; ++i) ref[2 * i] = 0.4, ref[2 * i + 1] = 0;
  const int samples = 200;  // 100 s at Ts = 0.5 s
  double abs_sum = 0, worst_late = 0;
  for (int k = 1; k <= samples; ++k) {
    x = cn::CstrStep(ca.p, x, tj, 0.5);
    abs_sum += std::abs(0.4 - x[0]);
    if (k > samples - 40) worst_late = std::max(worst_late, std::abs(0.4 - x[0]));
    c.Observe(x.data());
    c.Solve(ref.data(), &tj);
  }
  const double mae = abs_sum / samples;
  std::printf("CSTR true-model NMPC (Table 21, scaled): MAE %.5f over 100 s, |error| over the last 20 s <= %.2e, "
              "Tj at the end %.3f K, %lld solves, %lld failures, %lld evaluations\n",
              mae, worst_late, tj, static_cast<long long>(c.counters().solves),
              static_cast<long long>(c.counters().failures), static_cast<long long>(c.counters().evaluations));
  CHECK(worst_late < 1e-3);
  CHECK(tj == doctest::Approx(182.685).epsilon(1e-3));  // the Tj of the unstable steady state
  CHECK(mae < 0.1);
}

TEST_CASE("nmpc: NaN at a trial point fails the solve by default, and is backtracked from on request") {
  const double zero = 0;
  // The optimum (u near 0.3) is finite, but SLSQP's first steps overshoot into u > 0.5, where the
  // model gives NaN.
  std::vector<double> ref(10, 0.2);
  auto s = Table17();
  s.du_min = {-1}, s.du_max = {1};
  {
    nmpc_test::NanAbove model(0.5);
    cn::Nmpc c(nmpc_test::NarxLayout(), s);
    c.SetModels({&model});
    c.Reset(&zero, &zero);
    c.Observe(&zero);
    double u = 0;
    CHECK(c.Solve(ref.data(), &u).status == cn::NmpcStatus::ModelFailed);
    CHECK(model.nans > 0);
    CHECK(c.counters().model_failures == 1);
    CHECK(u == 0.0);  // the shifted zero plan
  }
  s.nonfinite_trial = cn::NonFiniteTrial::Backtrack;
  nmpc_test::NanAbove model(0.5);
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&model});
  c.Reset(&zero, &zero);
  c.Observe(&zero);
  double u = 0;
  const cn::NmpcResult r = c.Solve(ref.data(), &u);
  MESSAGE("backtracking: " << std::string(cn::ToString(r.status)) << " code " << r.solver_code << ", " << c.counters().nonfinite_evaluations
                           << " rejected trial points, u = " << u);
  CHECK(r.status == cn::NmpcStatus::Converged);
  CHECK(c.counters().nonfinite_evaluations > 0);
  CHECK(c.counters().model_failures == 0);
  CHECK(std::isfinite(r.cost));
  CHECK(u > 0.05);
  CHECK(u <= 0.5);
  // A NaN at the warm start itself still fails the solve: there is no finite point to back off to.
  nmpc_test::NanModel nan(5, 1);
  c.SetModels({&nan});
  c.Observe(&zero);
  CHECK(c.Solve(ref.data(), &u).status == cn::NmpcStatus::ModelFailed);
}

namespace {
// NARX whose Jacobian has a wrong entry (dy/du(k-3) = 0.1 instead of 0.2).
class WrongJacobian : public NarxModel {
 public:
  bool Jacobian(const double* x, double* y, double* d) override {
    NarxModel::Jacobian(x, y, d);
    d[4] = 0.1;
    return true;
  }
};
}  // namespace

TEST_CASE("nmpc: a wrong analytic Jacobian is caught by the check and replaced by finite differences") {
  WrongJacobian wrong;
  NarxModel right;
  auto s = Table17();
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&wrong});
  WarmNarx(c);
  std::vector<double> ref(10), du{0.1, -0.2, 0.05, 0, 0.3, -0.1, 0.2, 0.1};
  for (int i = 0; i < 10; ++i) ref[i] = std::sin((13 + i) * M_PI / 100);
  CHECK_FALSE(c.finite_difference_jacobian(0));
  std::vector<double> g(8);
  c.Cost(ref.data(), du.data(), g.data());
  CHECK(c.finite_difference_jacobian(0));
  CHECK(c.counters().jacobian_mismatches == 1);
  CHECK(GradientError(c, ref, du) < 1e-6);
  // Correct Jacobians pass the check: the NARX and the integrated true CSTR.
  cn::Nmpc r(nmpc_test::NarxLayout(), s);
  r.SetModels({&right});
  WarmNarx(r);
  r.Cost(ref.data(), du.data(), g.data());
  CHECK_FALSE(r.finite_difference_jacobian(0));
  nmpc_test::CstrTrueModel ca(0, 0.5), t(1, 0.5);
  for (double cA : {0.1, 0.4, 0.7}) {
    const cn::CstrSteadyState st = cn::CstrSteadyStateAtConcentration(ca.p, cA);
    for (double dtj : {-20.0, 0.0, 15.0}) {
      const double x[3] = {st.Tj + dtj, st.cA, st.T};
      double worst = 0;
      CHECK(cn::JacobianAgrees(ca, x, 1e-3, 1e-4, &worst));
      CHECK(cn::JacobianAgrees(t, x, 1e-3, 1e-4, &worst));
      MESSAGE("CSTR Jacobian check, worst error / tolerance " << worst);
    }
  }
  // Without the check, the wrong Jacobian is used as given (and the gradient is wrong).
  s.check_jacobians = false;
  cn::Nmpc u(nmpc_test::NarxLayout(), s);
  u.SetModels({&wrong});
  WarmNarx(u);
  CHECK(GradientError(u, ref, du) > 1e-3);
  CHECK(u.counters().jacobian_mismatches == 0);
}

// ---------------------------------------------------------------------------------------------
// Behaviours that a one-line fault could break without the tests above noticing (issue 22,
// class 12): the warm start's shift, the du bounds under an input scale, the terminal
// constraint's tolerance.

namespace {

// A solve that ends on a plan whose moves differ from one another (loose du bounds, so none is
// at a bound), then a failed solve (a NaN model): the plan that failure applies is the warm start.
struct FailedAfterVariedPlan {
  NarxModel narx;
  nmpc_test::NanModel nan{5, 1};
  cn::Nmpc c;
  std::vector<double> plan;  // the converged plan, raw du
  double u_first = 0;        // u(k) of the converged solve
  explicit FailedAfterVariedPlan(cn::NmpcSettings s) : c(nmpc_test::NarxLayout(), s) {
    c.SetModels({&narx});
    WarmNarx(c);
    const std::vector<double> ref(10, 0.3);
    REQUIRE(c.Solve(ref.data(), &u_first).status == cn::NmpcStatus::Converged);
    plan = c.plan();
  }
  cn::NmpcResult FailNext(double* u) {
    c.SetModels({&nan});
    const double y = 0.1;
    c.Observe(&y);
    const std::vector<double> ref(10, 0.3);
    return c.Solve(ref.data(), u);
  }
};

}  // namespace

TEST_CASE("nmpc: the warm start is the last plan shifted by one move, a zero move appended") {
  auto s = Table17();
  s.du_min = {-1}, s.du_max = {1};
  FailedAfterVariedPlan f(s);
  // The moves must differ from their neighbours, or shifted and unshifted plans look alike.
  double spread = HUGE_VAL;
  for (int q = 0; q + 1 < 8; ++q) spread = std::min(spread, std::abs(f.plan[q + 1] - f.plan[q]));
  MESSAGE("converged plan: " << f.plan[0] << ", " << f.plan[1] << ", " << f.plan[2] << ", ..., " << f.plan[7]
                             << "; smallest step between moves " << spread);
  REQUIRE(spread > 1e-6);
  for (int q = 0; q < 8; ++q) REQUIRE(std::abs(f.plan[q]) < 1);  // no move at a du bound
  double u = 0;
  REQUIRE(f.FailNext(&u).status == cn::NmpcStatus::ModelFailed);
  // To rounding (du goes through the scaled variable and back): moves differ by far more.
  for (int q = 0; q + 1 < 8; ++q) CHECK(f.c.plan()[q] == doctest::Approx(f.plan[q + 1]).epsilon(1e-12));
  CHECK(f.c.plan()[7] == 0.0);
  CHECK(u == doctest::Approx(f.u_first + f.plan[1]).epsilon(1e-12));
}

TEST_CASE("nmpc: the shifted plan is projected onto the u bounds from the input actually applied") {
  auto s = Table17();
  s.du_min = {-1}, s.du_max = {1};
  s.u_min = {-0.5}, s.u_max = {0.5};
  FailedAfterVariedPlan f(s);
  // The plant got u = 0.45 instead: the shifted moves now run into u_max = 0.5.
  const double applied = 0.45;
  f.c.ReplaceAppliedInput(&applied);
  double u = 0;
  REQUIRE(f.FailNext(&u).status == cn::NmpcStatus::ModelFailed);
  double uq = applied, expected_u = applied;
  bool clamped = false;
  for (int q = 0; q < 8; ++q) {
    const double want = q + 1 < 8 ? f.plan[q + 1] : 0.0;
    const double next = std::clamp(expected_u + want, -0.5, 0.5);
    clamped = clamped || next != expected_u + want;
    CHECK(f.c.plan()[q] == doctest::Approx(next - expected_u).epsilon(1e-12).scale(1e-12));
    expected_u = next;
    uq += f.c.plan()[q];
    CHECK(uq <= 0.5 + 1e-12);
    CHECK(uq >= -0.5 - 1e-12);
  }
  CHECK(clamped);  // the bound was met along the way
  CHECK(u == doctest::Approx(applied + f.c.plan()[0]));
}

TEST_CASE("nmpc: du bounds are in raw input units whatever the input scale (range 186, as the CSTR's Tj)") {
  NarxModel narx;
  auto s = Table17();  // du in [-0.1, 0.1] raw
  s.input_scale = {{0.0, 186.0}};
  cn::Nmpc c(nmpc_test::NarxLayout(), s);
  c.SetModels({&narx});
  const double zero = 0;
  c.Reset(&zero, &zero);
  c.Observe(&zero);
  const std::vector<double> ref(10, 0.9);  // wants larger moves than the bound allows
  double u = 0;
  REQUIRE(c.Solve(ref.data(), &u).status == cn::NmpcStatus::Converged);
  for (int q = 0; q < 8; ++q) {
    CHECK(c.plan()[q] <= 0.1 + 1e-9);
    CHECK(c.plan()[q] >= -0.1 - 1e-9);
  }
  CHECK(c.plan()[0] == doctest::Approx(0.1).epsilon(1e-9));  // pushed to the bound
  CHECK(u == doctest::Approx(0.1).epsilon(1e-9));
}

TEST_CASE("nmpc: the terminal constraint's tolerance decides between met and relaxed") {
  // A feasible terminal constraint (NARX to a constant reference, |du| <= 1). SLSQP returns the
  // lowest-cost point it counts feasible, so its equality tolerance must sit well inside the
  // acceptance check (residual <= terminal_tolerance): with a heavy move weight rho, points just
  // outside the constraint cost less, and a tolerance as loose as the check returns them at its
  // edge, a looser one relaxes a feasible constraint. With loose SLSQP stops (ftol/xtol) a solve
  // SLSQP calls converged may still miss terminal_tolerance: relaxed, visibly.
  NarxModel narx;
  const double zero = 0;
  struct Case {
    double rho, reference, tolerance, stops;
    cn::NmpcStatus status;
  };
  const auto met = cn::NmpcStatus::Converged, relaxed = cn::NmpcStatus::TerminalRelaxed;
  const Case cases[] = {
      {0.7, 0.3, 1e-1, 0.5, met},   {0.7, 0.3, 1e-2, 0.5, met},   {0.7, 0.3, 1e-4, 0.1, met},
      {0.7, 0.3, 1e-6, 1e-10, met}, {0.7, 0.3, 1e-13, 1e-10, met},
      {10, 1.0, 1e-2, 1e-10, met},  {10, 1.0, 1e-4, 1e-10, met},  {10, 1.0, 1e-6, 1e-10, met},
      {100, 0.3, 1e-2, 1e-10, met}, {100, 0.3, 1e-6, 1e-10, met},
      {0.7, 0.3, 1e-4, 0.5, relaxed},   // SLSQP ends at a residual of ~3e-3
      {0.7, 0.3, 1e-6, 0.1, relaxed},   // ... of ~8e-6
      {0.7, 0.3, 1e-13, 1e-4, relaxed}, // ... of ~7e-10
  };
  for (const Case& k : cases) {
    auto s = Table17();
    s.rho = {k.rho};
    s.terminal_constraint = true;
    s.terminal_tolerance = k.tolerance;
    s.ftol_rel = s.xtol_rel = k.stops;
    s.du_min = {-1}, s.du_max = {1};
    cn::Nmpc c(nmpc_test::NarxLayout(), s);
    c.SetModels({&narx});
    c.Reset(&zero, &zero);
    c.Observe(&zero);
    const std::vector<double> ref(10, k.reference);
    double u = 0;
    const cn::NmpcResult r = c.Solve(ref.data(), &u);
    INFO("rho " << k.rho << ", r " << k.reference << ", terminal_tolerance " << k.tolerance << ", ftol/xtol " << k.stops
                << ": " << std::string(cn::ToString(r.status)) << ", residual " << r.terminal_residual << ", "
                << r.evaluations << " evaluations");
    CHECK(r.status == k.status);
    CHECK(c.counters().terminal_relaxations == (k.status == relaxed ? 1 : 0));
    CHECK(c.counters().failures == 0);
    if (k.status == met) CHECK(r.terminal_residual <= k.tolerance);
    // Where SLSQP converges tightly, the solution is within its own tolerance, 1 % of the check's
    // (or at rounding level).
    if (k.status == met && k.stops == 1e-10) CHECK(r.terminal_residual <= std::max(0.01 * k.tolerance, 1e-13));
  }
}

TEST_CASE("nmpc: asymmetric du bounds: each side holds its own limit") {
  // du in [-0.02, 0.1]: a reference far above pushes the first move to +0.1, one far below to -0.02.
  NarxModel narx;
  auto s = Table17();
  s.du_min = {-0.02}, s.du_max = {0.1};
  for (const double target : {0.9, -0.9}) {
    cn::Nmpc c(nmpc_test::NarxLayout(), s);
    c.SetModels({&narx});
    const double zero = 0;
    c.Reset(&zero, &zero);
    c.Observe(&zero);
    const std::vector<double> ref(10, target);
    double u = 0;
    REQUIRE(c.Solve(ref.data(), &u).status == cn::NmpcStatus::Converged);
    for (int q = 0; q < 8; ++q) {
      CHECK(c.plan()[q] <= 0.1 + 1e-9);
      CHECK(c.plan()[q] >= -0.02 - 1e-9);
    }
    CHECK(u == doctest::Approx(target > 0 ? 0.1 : -0.02).epsilon(1e-9));
  }
}

// Issue 28, item 3: the plant is the NARX of eq. (176) plus a constant 0.05 the model does not
// know. Tracking r = 0.5: the thesis' cost leaves a steady offset; offset_free removes it.
TEST_CASE("nmpc: offset-free prediction removes the steady offset of a biased model") {
  const auto run = [](bool offset_free, double* d_end) {
    NarxModel narx;
    cn::NmpcSettings s = Table17();
    s.offset_free = offset_free;
    cn::Nmpc c(nmpc_test::NarxLayout(), s);
    c.SetModels({&narx});
    const double zero = 0;
    c.Reset(&zero, &zero);
    double y1 = 0, y2 = 0, u1 = 0, u2 = 0, u3 = 0, y = 0;
    const std::vector<double> ref(10, 0.5);
    for (int k = 1; k <= 200; ++k) {
      y = 0.72 * y1 + 0.025 * y2 * u1 + 0.01 * u2 * u2 + 0.2 * u3 + 0.05;
      c.Observe(&y);
      double u = 0;
      c.Solve(ref.data(), &u);
      y2 = y1, y1 = y, u3 = u2, u2 = u1, u1 = u;
    }
    *d_end = c.disturbance()[0];
    return y;
  };
  double d_plain = 0, d_free = 0;
  const double plain = run(false, &d_plain), free = run(true, &d_free);
  CHECK(d_plain == 0.0);
  CHECK(std::abs(plain - 0.5) > 0.05);   // measured 0.68: the bias over 1 - 0.72 - ... of gain
  CHECK(std::abs(free - 0.5) < 1e-6);
  CHECK(d_free == doctest::Approx(0.05).epsilon(1e-9));  // y(k) - yhat(k|k-1) at rest is the bias
}

TEST_CASE("nmpc: a disturbance_filter of 1 or more is refused") {
  cn::NmpcSettings s = Table17();
  s.offset_free = true, s.disturbance_filter = 1.0;
  CHECK_THROWS_WITH_AS(cn::Nmpc(nmpc_test::NarxLayout(), s), doctest::Contains("disturbance_filter"), std::invalid_argument);
}

// Issue 28, reference shaping: the reference each solve tracks, from y(k) = 0.1 toward r = 0.5.
TEST_CASE("nmpc: reference_filter tracks r - alpha^i (r - y(k)), reference_rate a rate-limited set point") {
  NarxModel narx;
  const std::vector<double> ref(10, 0.5);
  const auto first_solves = [&](cn::NmpcSettings s, std::vector<double>* second) {
    cn::Nmpc c(nmpc_test::NarxLayout(), s);
    c.SetModels({&narx});
    const double zero = 0, y = 0.1, y_next = 0.3;
    c.Reset(&zero, &zero);
    double u = 0;
    c.Observe(&y);
    c.Solve(ref.data(), &u);
    std::vector<double> r1(c.tracked_reference(), c.tracked_reference() + 10);
    c.Observe(&y_next);
    c.Solve(ref.data(), &u);
    second->assign(c.tracked_reference(), c.tracked_reference() + 10);
    return r1;
  };
  std::vector<double> second;
  cn::NmpcSettings off = Table17();
  CHECK(first_solves(off, &second) == ref);  // off: the reference as given
  CHECK(second == ref);
  cn::NmpcSettings filter = Table17();
  filter.reference_filter = 0.8;
  const auto r1 = first_solves(filter, &second);
  for (int i = 0; i < 10; ++i) {
    CHECK(r1[i] == doctest::Approx(0.5 - std::pow(0.8, i + 1) * 0.4).epsilon(1e-12));
    CHECK(second[i] == doctest::Approx(0.5 - std::pow(0.8, i + 1) * 0.2).epsilon(1e-12));  // from y = 0.3
  }
  cn::NmpcSettings rate = Table17();
  rate.reference_rate = {0.05};
  const auto s1 = first_solves(rate, &second);
  for (int i = 0; i < 10; ++i) {
    CHECK(s1[i] == doctest::Approx(std::min(0.5, 0.1 + 0.05 * (i + 1))).epsilon(1e-12));
    // the set point moved on from s(k) = 0.15, whatever was measured
    CHECK(second[i] == doctest::Approx(std::min(0.5, 0.15 + 0.05 * (i + 1))).epsilon(1e-12));
  }
  cn::NmpcSettings bad = Table17();
  bad.reference_filter = 1.0;
  CHECK_THROWS_WITH_AS(cn::Nmpc(nmpc_test::NarxLayout(), bad), doctest::Contains("reference_filter"), std::invalid_argument);
  bad = Table17(), bad.reference_rate = {-0.1};
  CHECK_THROWS_WITH_AS(cn::Nmpc(nmpc_test::NarxLayout(), bad), doctest::Contains("reference_rate"), std::invalid_argument);
}
