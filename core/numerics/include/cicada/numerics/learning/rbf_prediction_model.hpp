// An RBF network (rbf_network.hpp) as an NMPC prediction model, with its analytic Jacobian:
//   y_o = sum_l w_lo phi(mu_l), mu_l = ||xn - c_l||, xn_i = (x_i - min_i) / s_i, phi = mu^2 log(1 + mu)
//   dy_o/dx_i = sum_l w_lo g(mu_l) (xn_i - c_li) / s_i,   g(mu) = phi'(mu) / mu = 2 log(1 + mu) + mu / (1 + mu)
// g is finite at mu = 0 (a centre hit exactly), so the Jacobian has no special case. For an ASFM
// model, Assign(asfm.Model()) after each update.
#pragma once

#include <vector>

#include "cicada/numerics/learning/prediction_model.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada::numerics {

class RbfPredictionModel final : public PredictionModel {
 public:
  RbfPredictionModel() = default;
  explicit RbfPredictionModel(RbfNetwork network) { Assign(std::move(network)); }
  void Assign(RbfNetwork network);
  const RbfNetwork& network() const { return net_; }

  int inputs() const override { return net_.inputs(); }
  int outputs() const override { return net_.outputs(); }
  bool Predict(const double* x, double* y) override;
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* dydx) override;

 private:
  bool Evaluate(const double* x, double* y, double* dydx);
  RbfNetwork net_;
  std::vector<double> work_;  // RbfEvaluateWork doubles
};

}  // namespace cicada::numerics
