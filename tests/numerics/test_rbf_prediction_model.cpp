// The RBF network as an NMPC prediction model: the same predictions as RbfNetwork, and an
// analytic Jacobian that agrees with central differences (also at a centre, where mu = 0).
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cicada/numerics/learning/rbf_prediction_model.hpp"

namespace cn = cicada::numerics;

TEST_CASE("rbf prediction model: predictions equal the network's, the Jacobian agrees with finite differences") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1), w(-2, 2);
  cn::InputScaling box;
  box.min = Eigen::Vector3d(164, 0, 300);
  box.max = Eigen::Vector3d(350, 1, 450);
  cn::RbfNetwork::Matrix c(25, 3);
  Eigen::MatrixXd weights(25, 2);
  for (int l = 0; l < 25; ++l) {
    for (int i = 0; i < 3; ++i) c(l, i) = u(rng);
    weights(l, 0) = w(rng), weights(l, 1) = w(rng);
  }
  const cn::RbfNetwork net(box, c, weights);
  cn::RbfPredictionModel model(net);
  REQUIRE(model.inputs() == 3);
  REQUIRE(model.outputs() == 2);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::RowVector3d x(164 + 186 * u(rng), u(rng), 300 + 150 * u(rng));
    if (trial == 0)  // exactly on centre 0: mu = 0 there
      for (int i = 0; i < 3; ++i) x[i] = box.min[i] + c(0, i) * (box.max[i] - box.min[i]);
    const Eigen::RowVectorXd ref = net.Predict(x);
    double y[2], yf[2], d[6], df[6];
    REQUIRE(model.Jacobian(x.data(), y, d));
    REQUIRE(cn::FiniteDifferenceJacobian(model, x.data(), yf, df));
    for (int o = 0; o < 2; ++o) {
      CHECK(y[o] == doctest::Approx(ref[o]).epsilon(1e-13));
      for (int i = 0; i < 3; ++i) CHECK(d[o * 3 + i] == doctest::Approx(df[o * 3 + i]).epsilon(1e-7).scale(1e-7));
    }
  }
}
