// The error MPC kernel (thesis 5.2.2.1) against an independent direct solve of its normal
// equations and against its own cost by forward simulation.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "cicada/numerics/control/error_mpc.hpp"

using cicada::numerics::ErrorMpc;
using cicada::numerics::ErrorMpcWeights;

TEST_CASE("error MPC: the O(Nc) first move equals the first element of a direct solve") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> w(0.01, 50.0), r(1e-4, 5.0), e(-2.0, 2.0), b(-0.3, 0.3);
  for (int trial = 0; trial < 200; ++trial) {
    const ErrorMpcWeights weights{w(rng), w(rng), r(rng), w(rng), w(rng)};
    const int np = 1 + static_cast<int>(rng() % 30);
    const int nc = 1 + static_cast<int>(rng() % 12);
    const ErrorMpc mpc(0.01 + 0.1 * (rng() % 5), weights, nc, np);
    const double ep = e(rng), ev = e(rng), bk = b(rng);
    const std::vector<double> u = mpc.SolveDirect(ep, ev, bk);
    REQUIRE(static_cast<int>(u.size()) == std::min(nc, np));
    CHECK(mpc.FirstMove(ep, ev, bk) == doctest::Approx(u[0]).epsilon(1e-9).scale(1e-9));
  }
}

TEST_CASE("error MPC: the solution is the minimum of the cost J of eq. (113)") {
  const ErrorMpcWeights weights{3.0, 0.5, 0.2, 10.0, 2.0};
  const ErrorMpc mpc(0.05, weights, 4, 15);
  const double ep = 0.7, ev = -0.3, bk = 0.4;
  const std::vector<double> u = mpc.SolveDirect(ep, ev, bk);
  const double J = mpc.Cost(ep, ev, bk, u);
  CHECK(J < mpc.Cost(ep, ev, bk, std::vector<double>(u.size(), 0.0)));
  for (std::size_t i = 0; i < u.size(); ++i)
    for (double delta : {-1e-3, 1e-3}) {
      std::vector<double> v = u;
      v[i] += delta;
      CHECK(mpc.Cost(ep, ev, bk, v) > J);
    }
}

TEST_CASE("error MPC: receding horizon drives a double integrator's error to zero") {
  // The error dynamics the controller assumes, closed by the first move at every sample.
  for (const auto& [nc, np] : {std::pair{1, 10}, std::pair{3, 10}, std::pair{8, 40}}) {
    const ErrorMpc mpc(0.01, ErrorMpcWeights{10.0, 1.0, 0.01, 10.0, 1.0}, nc, np);
    double p = 1.0, v = -0.5;
    const double b = 0.01 * 9.81;  // dt U1 / m at hover
    for (int k = 0; k < 3000; ++k) {
      const double u = mpc.FirstMove(p, v, b);
      p += 0.01 * v;
      v += b * u;
    }
    CAPTURE(nc);
    CAPTURE(np);
    CHECK(std::abs(p) < 1e-3);
    CHECK(std::abs(v) < 1e-3);
  }
}

TEST_CASE("error MPC: a zero input gain gives no move, and bad settings are refused") {
  const ErrorMpc mpc(0.1, ErrorMpcWeights{}, 3, 5);
  CHECK(mpc.FirstMove(1.0, 1.0, 0.0) == 0.0);
  const ErrorMpc clipped(0.1, ErrorMpcWeights{}, 9, 4);
  CHECK(clipped.nc() == 4);  // moves after the horizon would cost nothing: Nc is cut to Np
  CHECK_THROWS_AS(ErrorMpc(0.0, ErrorMpcWeights{}, 1, 1), std::invalid_argument);
  CHECK_THROWS_AS(ErrorMpc(0.1, ErrorMpcWeights{1, 1, 0.0, 1, 1}, 1, 1), std::invalid_argument);
  CHECK_THROWS_AS(ErrorMpc(0.1, ErrorMpcWeights{-1, 1, 1, 1, 1}, 1, 1), std::invalid_argument);
  CHECK_THROWS_AS(ErrorMpc(0.1, ErrorMpcWeights{}, 0, 3), std::invalid_argument);
}
