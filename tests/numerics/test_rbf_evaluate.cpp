// The allocation-free evaluation of an RBF network and its input Jacobian (rbf_evaluate.hpp), the
// hot call of the model services: values as RbfNetwork::Predict, Jacobians as central differences
// of those values; the same on an ASFM model's network; the NARX one-step map's gradient.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "cicada/numerics/learning/asfm.hpp"
#include "cicada/numerics/systems/narx/narx_benchmark.hpp"
#include "cicada/numerics/learning/rbf_evaluate.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"

namespace cn = cicada::numerics;

namespace {

// A network of 3 inputs, 2 outputs and 9 random centres over the box [-1, 2] x [0, 5] x [-3, -1].
cn::RbfNetwork RandomNetwork() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1), w(-2, 2);
  cn::InputScaling s;
  s.min = Eigen::Vector3d(-1, 0, -3);
  s.max = Eigen::Vector3d(2, 5, -1);
  cn::RbfNetwork::Matrix c(9, 3);
  Eigen::MatrixXd wt(9, 2);
  for (int l = 0; l < 9; ++l) {
    for (int i = 0; i < 3; ++i) c(l, i) = u(rng);
    for (int j = 0; j < 2; ++j) wt(l, j) = w(rng);
  }
  return cn::RbfNetwork(s, c, wt);
}

// Max relative difference of the analytic Jacobian from central differences of the values.
template <class Eval>
double JacobianError(Eval eval, const double* x0, int n, int m) {
  std::vector<double> y(m), jac(m * n), yp(m), ym(m), x(x0, x0 + n);
  eval(x.data(), y.data(), jac.data());
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const double h = 1e-6 * std::max(1.0, std::fabs(x0[i]));
    x[i] = x0[i] + h;
    eval(x.data(), yp.data(), nullptr);
    x[i] = x0[i] - h;
    eval(x.data(), ym.data(), nullptr);
    x[i] = x0[i];
    for (int j = 0; j < m; ++j) {
      const double fd = (yp[j] - ym[j]) / (2 * h);
      worst = std::max(worst, std::fabs(fd - jac[j * n + i]) / std::max(1.0, std::fabs(fd)));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("RbfEvaluate: values as RbfNetwork::Predict, Jacobian as central differences") {
  const cn::RbfNetwork net = RandomNetwork();
  std::vector<double> xn(cn::RbfEvaluateWork(3, net.centres_count()));
  auto eval = [&](const double* x, double* y, double* jac) {
    cn::RbfEvaluate(net.scaling(), net.centres(), net.weights(), x, y, jac, xn.data());
  };
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 4);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::RowVector3d x(u(rng), u(rng) + 1, u(rng) - 3);  // inside and outside the box
    double y[2], jac[6];
    eval(x.data(), y, jac);
    const Eigen::RowVectorXd ref = net.Predict(x);
    CHECK(y[0] == doctest::Approx(ref[0]).epsilon(1e-13));
    CHECK(y[1] == doctest::Approx(ref[1]).epsilon(1e-13));
    CHECK(JacobianError(eval, x.data(), 3, 2) < 1e-7);
  }
  // At a centre (mu = 0) the activation's gradient is 0, and the formula stays finite.
  const Eigen::RowVector3d at_centre(-1 + 3 * net.centres()(0, 0), 5 * net.centres()(0, 1), -3 + 2 * net.centres()(0, 2));
  CHECK(JacobianError(eval, at_centre.data(), 3, 2) < 1e-7);
}

TEST_CASE("RbfEvaluate on an ASFM model's network: Predict's values, differences' Jacobian") {
  cn::InputScaling s;
  s.min = Eigen::Vector2d(-1, -1);
  s.max = Eigen::Vector2d(1, 1);
  cn::AsfmOptions o;
  o.fuzzy_sets = 8;
  o.n_s = 40;
  cn::AdaptiveSfm m(s, 1, o);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::RowVector2d x(u(rng), u(rng));
    m.Update(x, Eigen::RowVectorXd::Constant(1, std::sin(2 * x[0]) + x[0] * x[1]));
  }
  REQUIRE(m.centres() > 3);
  std::vector<double> xn(cn::RbfEvaluateWork(2, m.centres()));
  auto eval = [&](const double* x, double* y, double* jac) {
    cn::RbfEvaluate(m.scaling(), m.centres_normalised(), m.weights(), x, y, jac, xn.data());
  };
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::RowVector2d x(u(rng), u(rng));
    double y;
    eval(x.data(), &y, nullptr);
    CHECK(y == doctest::Approx(m.Predict(x)[0]).epsilon(1e-12));
    CHECK(JacobianError(eval, x.data(), 2, 1) < 1e-7);
  }
}

TEST_CASE("NARX one-step map: eq. (176) over the regressor of eq. (178), gradient as differences") {
  const cn::NarxCoefficients c;
  const double r[5] = {0.3, -0.2, 0.7, -0.4, 0.9};
  CHECK(cn::NarxStep(c, r[0], r[1], r[2], r[3], r[4]) ==
        doctest::Approx(0.72 * 0.3 + 0.025 * -0.2 * 0.7 + 0.01 * 0.16 + 0.2 * 0.9).epsilon(1e-15));
  auto eval = [&](const double* x, double* y, double* g) {
    y[0] = cn::NarxStep(c, x[0], x[1], x[2], x[3], x[4]);
    if (g) cn::NarxGradient(c, x, g);
  };
  CHECK(JacobianError(eval, r, 5, 1) < 1e-9);
}
