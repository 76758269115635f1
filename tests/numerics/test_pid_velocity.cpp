// The velocity-form PID kernel against references written independently of eq. (125): the
// transfer function C(s) under s = (z-1)/dt, and a positional PID (P + forward-Euler integral +
// forward-Euler filtered derivative).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "cicada/numerics/control/pid_velocity.hpp"

using cicada::numerics::PidGains;
using cicada::numerics::PidVelocity;
using cicada::numerics::PidVelocityCoefficients;

namespace {

// The same controller, one term at a time, from the continuous equations:
//   I:  dI/dt = ki e                    ->  I(k) = I(k-1) + dt ki e(k-1)
//   D:  dD/dt = -n D + kd n de/dt       ->  D(k) = D(k-1) - dt n D(k-1) + kd n (e(k) - e(k-1))
// starting at rest (past errors zero) with output u0.
class PositionalPid {
 public:
  PositionalPid(const PidGains& g, double u0) : g_(g), u0_(u0) {}
  double Step(double e) {
    derivative_ += -g_.dt * g_.n * derivative_ + g_.kd * g_.n * (e - e_prev_);
    const double u = u0_ + g_.kp * e + integral_ + derivative_;
    integral_ += g_.dt * g_.ki * e;
    e_prev_ = e;
    return u;
  }

 private:
  PidGains g_;
  double u0_;
  double integral_ = 0.0, derivative_ = 0.0, e_prev_ = 0.0;
};

std::vector<double> RandomErrors(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  std::vector<double> e(n);
  for (auto& x : e) x = dist(rng);
  return e;
}

// A discrete transfer function (b0 + b1 q + b2 q^2) / (1 + a1 q + a2 q^2), q = 1/z.
std::complex<double> Discrete(const PidVelocityCoefficients& c, std::complex<double> z) {
  const std::complex<double> q = 1.0 / z;
  return (c.b0 + c.b1 * q + c.b2 * q * q) / (1.0 + c.a1 * q + c.a2 * q * q);
}

// C(s) = kp + ki/s + kd n s/(s+n) at s = (z-1)/dt.
std::complex<double> ForwardEulerPid(const PidGains& g, std::complex<double> z) {
  const std::complex<double> s = (z - 1.0) / g.dt;
  return g.kp + g.ki / s + g.kd * g.n * s / (s + g.n);
}

const PidGains kGainSets[] = {
    // kp,  ki,   kd,   n,     dt
    {2.0, 3.0, 0.5, 10.0, 0.05},   // n dt = 0.5
    {1.2, 0.4, 0.08, 30.0, 0.01},  // n dt = 0.3
    {0.7, 5.0, 0.2, 150.0, 0.01},  // n dt = 1.5: negative (ringing) but stable filter pole
    {3.0, 0.0, 1.0, 0.5, 0.002},   // slow filter, n dt = 0.001
    {0.5, 2.0, 0.0, 400.0, 0.01},  // PI: n dt = 4 would be unstable if the filter were kept
    {0.0, 1.5, 0.3, 12.0, 0.1},    // ID, n dt = 1.2
    {1.0, 1.0, 0.3, 25.0, 0.1},    // n dt = 2.5: unstable, only its transfer function is compared
};

}  // namespace

TEST_CASE("eq. (125) coefficients for one gain set, worked by hand") {
  const auto c = PidVelocityCoefficients::FromGains({2.0, 3.0, 0.5, 10.0, 0.05});
  CHECK(c.b0 == doctest::Approx(7.0).epsilon(1e-14));
  CHECK(c.b1 == doctest::Approx(-12.85).epsilon(1e-14));
  CHECK(c.b2 == doctest::Approx(5.925).epsilon(1e-14));  // printed (125) would give 1.225
  CHECK(c.a1 == doctest::Approx(-1.5).epsilon(1e-14));
  CHECK(c.a2 == doctest::Approx(0.5).epsilon(1e-14));
}

TEST_CASE("eq. (125) coefficients realise C(s) under s = (z-1)/dt") {
  const std::complex<double> zs[] = {{0.3, 0.4}, {-0.8, 0.1}, {1.7, -0.9}, {0.0, 2.0}, {0.95, 0.0}};
  for (const auto& g : kGainSets) {
    const auto c = PidVelocityCoefficients::FromGains(g);
    for (auto z : zs) {
      const auto want = ForwardEulerPid(g, z);
      const auto got = Discrete(c, z);
      CAPTURE(g.kp);
      CAPTURE(g.ki);
      CAPTURE(g.kd);
      CAPTURE(g.n);
      CAPTURE(g.dt);
      CAPTURE(z);
      CHECK(std::abs(got - want) <= 1e-12 * (1.0 + std::abs(want)));
    }
  }
}

TEST_CASE("the kernel's coefficients realise C(s), also when it drops an absent filter") {
  const std::complex<double> zs[] = {{0.3, 0.4}, {-0.8, 0.1}, {1.7, -0.9}};
  const PidGains without_derivative[] = {{0.5, 2.0, 0.0, 400.0, 0.01}, {0.5, 2.0, 0.7, 0.0, 0.01}};
  for (const auto& g : without_derivative) {
    PidVelocity pid(g);
    CHECK(pid.coefficients().a1 == doctest::Approx(-1.0));  // pole z = 1 (integrator) ...
    CHECK(std::abs(pid.coefficients().a2) < 1e-15);         // ... and the filter pole at z = 0
    CHECK(std::abs(pid.coefficients().b2) < 1e-15);         // u(k) = u(k-1) + kp de + ki dt e(k-1)
    for (auto z : zs)
      CHECK(std::abs(Discrete(pid.coefficients(), z) - ForwardEulerPid(g, z)) < 1e-12);
  }
}

TEST_CASE("velocity form equals the positional form on a random error sequence") {
  const auto errors = RandomErrors(5000, 20240611);
  for (const auto& g : kGainSets) {
    if (!cicada::numerics::PidDiscretisationIsStable(g))
      continue;  // compared in the stability case
    for (double u0 : {0.0, -2.5}) {
      PidVelocity velocity(g);
      velocity.Reset(u0);
      PositionalPid positional(g, u0);
      double worst = 0.0;
      for (double e : errors) {
        const auto out = velocity.Step(e);
        const double want = positional.Step(e);
        CHECK(out.saturated == out.unsaturated);  // no limits: nothing to clamp
        worst = std::max(worst, std::abs(out.saturated - want));
      }
      CAPTURE(g.kp);
      CAPTURE(g.ki);
      CAPTURE(g.kd);
      CAPTURE(g.n);
      CAPTURE(g.dt);
      CAPTURE(u0);
      CHECK(worst < 1e-9);
    }
  }
}

TEST_CASE("pure P: u(k) = u0 + kp e(k)") {
  const double kp = 1.7, u0 = 0.25;
  PidVelocity pid({kp, 0.0, 0.0, 50.0, 0.01});
  pid.Reset(u0);
  for (double e : RandomErrors(200, 7))
    CHECK(pid.Step(e).saturated == doctest::Approx(u0 + kp * e).epsilon(1e-12));
}

TEST_CASE("pure I: u(k) = u0 + ki dt * sum of e(0..k-1) (forward Euler delays one sample)") {
  const double ki = 3.0, dt = 0.02, u0 = -1.0;
  PidVelocity pid({0.0, ki, 0.0, 0.0, dt});
  pid.Reset(u0);
  double sum = 0.0;
  for (double e : RandomErrors(500, 8)) {
    CHECK(pid.Step(e).saturated == doctest::Approx(u0 + ki * dt * sum).epsilon(1e-12));
    sum += e;
  }
}

TEST_CASE("Evaluate leaves the state alone, Step commits what Evaluate showed") {
  PidVelocity pid({1.0, 2.0, 0.1, 20.0, 0.01}, -0.5, 0.5);
  for (double e : RandomErrors(100, 9)) {
    const auto before = pid.state();
    const auto a = pid.Evaluate(e);
    const auto b = pid.Evaluate(e);
    CHECK(a.saturated == b.saturated);
    CHECK(pid.state().e1 == before.e1);
    CHECK(pid.state().u1 == before.u1);
    CHECK(pid.state().du1 == before.du1);
    const auto c = pid.Step(e);
    CHECK(c.saturated == a.saturated);
    CHECK(pid.state().u1 == c.saturated);  // the applied value becomes u(k-1)
    CHECK(pid.state().e1 == e);
  }
}

TEST_CASE("saturation clamps the output and reports the unclamped value") {
  PidVelocity pid({10.0, 0.0, 0.0, 0.0, 0.01}, -1.0, 2.0);
  auto hi = pid.Step(0.5);
  CHECK(hi.unsaturated == doctest::Approx(5.0));
  CHECK(hi.saturated == 2.0);
  auto lo = pid.Step(-0.3);
  CHECK(lo.unsaturated == doctest::Approx(2.0 + 10.0 * (-0.3 - 0.5)));  // from the applied 2.0
  CHECK(lo.saturated == -1.0);
  auto inside = pid.Step(-0.05);
  CHECK(inside.saturated == doctest::Approx(-1.0 + 10.0 * (-0.05 + 0.3)));
  CHECK(inside.saturated == inside.unsaturated);
}

TEST_CASE("anti-windup: each step adds the linear controller's increment to the applied output") {
  const PidGains g{1.5, 4.0, 0.2, 40.0, 0.01};
  const double lo = -0.3, hi = 0.4;
  PidVelocity clamped(g, lo, hi);
  PidVelocity linear(g);  // the same controller without limits
  double applied = 0.0, linear_prev = 0.0, worst = 0.0;
  int clamped_steps = 0, outside = 0;
  for (double e : RandomErrors(3000, 10)) {
    const auto out = clamped.Step(e);
    const double lin = linear.Step(e).saturated;
    worst = std::max(worst, std::abs(out.unsaturated - (applied + (lin - linear_prev))));
    outside += out.saturated != std::clamp(out.unsaturated, lo, hi);
    clamped_steps += out.saturated != out.unsaturated;
    applied = out.saturated;
    linear_prev = lin;
  }
  CHECK(worst < 1e-9);
  CHECK(outside == 0);
  CHECK(clamped_steps > 100);  // the limits were actually exercised
}

TEST_CASE("anti-windup: the output leaves the limit on the first step the error reverses") {
  const double kp = 0.5, ki = 2.0, dt = 0.01, hi = 1.0;
  PidVelocity pid({kp, ki, 0.0, 0.0, dt}, -hi, hi);
  PositionalPid wound_up({kp, ki, 0.0, 0.0, dt}, 0.0);  // positional with a plain clamp winds up
  for (int k = 0; k < 500; ++k) {
    CHECK(pid.Step(1.0).saturated <= hi);
    wound_up.Step(1.0);
  }
  CHECK(pid.state().u1 == hi);
  const auto first = pid.Step(-0.1);
  CHECK(first.saturated == doctest::Approx(hi + kp * (-0.1 - 1.0) + ki * dt * 1.0));
  CHECK(std::min(wound_up.Step(-0.1), hi) == hi);  // its integral (~10) keeps it clamped
}

TEST_CASE("closed loop through a saturation reaches the reference, even with a slow filter") {
  // Plant: forward-Euler first-order lag y(k+1) = y + dt (u - y). Storing the saturated u also as
  // u(k-2) would freeze the integral here (filter pole 0.99999) and stop short of r.
  for (double n : {0.001, 10.0, 150.0}) {
    const PidGains g{0.5, 2.0, 0.05, n, 0.01};
    PidVelocity pid(g, -1.0, 1.0);
    const double r = 0.8;
    double y = 0.0;
    int saturated = 0;
    for (int k = 0; k < 20000; ++k) {
      const auto out = pid.Step(r - y);
      saturated += out.saturated != out.unsaturated;
      y += g.dt * (out.saturated - y);
    }
    CAPTURE(n);
    CHECK(saturated > 10);
    CHECK(y == doctest::Approx(r).epsilon(1e-6));
  }
}

TEST_CASE("stability of the forward-Euler filter: 0 < n dt < 2") {
  using cicada::numerics::DerivativeFilterPole;
  using cicada::numerics::PidDiscretisationIsStable;
  CHECK(PidDiscretisationIsStable({1.0, 1.0, 0.1, 10.0, 0.1}));        // n dt = 1 (pole 0)
  CHECK(PidDiscretisationIsStable({1.0, 1.0, 0.1, 19.0, 0.1}));        // n dt = 1.9
  CHECK_FALSE(PidDiscretisationIsStable({1.0, 1.0, 0.1, 20.0, 0.1}));  // n dt = 2 (pole -1)
  CHECK_FALSE(PidDiscretisationIsStable({1.0, 1.0, 0.1, 25.0, 0.1}));
  CHECK_FALSE(PidDiscretisationIsStable({1.0, 1.0, 0.1, -1.0, 0.1}));  // pole outside at 1.1
  CHECK(PidDiscretisationIsStable({1.0, 1.0, 0.0, 25.0, 0.1}));        // no derivative: no filter
  CHECK(PidDiscretisationIsStable({1.0, 1.0, 0.1, 0.0, 0.1}));         // kd n = 0: no filter
  CHECK(DerivativeFilterPole({1.0, 1.0, 0.1, 25.0, 0.1}) == doctest::Approx(-1.5));

  // The report is not idle: with n dt = 2.5 a single error impulse grows like 1.5^k.
  PidVelocity unstable({1.0, 0.0, 0.1, 25.0, 0.1});
  CHECK_FALSE(unstable.IsStable());
  double u = unstable.Step(1.0).saturated;
  for (int k = 0; k < 60; ++k) u = unstable.Step(0.0).saturated;
  CHECK(std::abs(u) > 1e6);

  // Without a derivative term the same n is harmless, and the output matches the positional PI.
  const PidGains pi{0.5, 2.0, 0.0, 250.0, 0.1};
  PidVelocity kept(pi);
  PositionalPid positional(pi, 0.0);
  double worst = 0.0;
  for (double e : RandomErrors(10000, 11))
    worst = std::max(worst, std::abs(kept.Step(e).saturated - positional.Step(e)));
  CHECK(kept.IsStable());
  CHECK(worst < 1e-9);
}

TEST_CASE("invalid arguments are refused") {
  CHECK_THROWS_AS(PidVelocity({1.0, 0.0, 0.0, 0.0, 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(PidVelocity({1.0, 0.0, 0.0, 0.0, -0.1}), std::invalid_argument);
  CHECK_THROWS_AS(PidVelocity({NAN, 0.0, 0.0, 0.0, 0.1}), std::invalid_argument);
  CHECK_THROWS_AS(PidVelocity({1.0, 0.0, 0.0, 0.0, 0.1}, 1.0, -1.0), std::invalid_argument);
  CHECK_NOTHROW(PidVelocity({1.0, 0.0, 0.0, 0.0, 0.1}, 1.0, 1.0));
}
