// The RBF network of rbf_network.hpp evaluated at one raw input into caller-owned buffers, with
// its Jacobian with respect to the raw inputs when asked: the hot call of a model service
// (docs/model-services.md), which allocates nothing. Works on the centres and weights of an
// RbfNetwork (row-major centres) and of an AdaptiveSfm (column-major) alike.
//
// With xn_i = (x_i - min_i) / s_i, mu_l = ||xn - c_l|| and phi(mu) = mu^2 log(1 + mu) (eqs. 1-4):
//   y_j        = sum_l w_lj phi(mu_l)
//   dy_j/dx_i  = sum_l w_lj g_l (xn_i - c_li) / s_i,   g = phi'(mu)/mu = 2 log(1 + mu) + mu / (1 + mu)
//              = (xn_i sum_l w_lj g_l - sum_l w_lj g_l c_li) / s_i;   g(0) = 0, smooth there.
// The logarithms go through Eigen's packet log over all centres at once, as ThinPlateFromSquared.
#pragma once

#include <Eigen/Core>

#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada::numerics {

// Doubles of work space RbfEvaluate needs for n inputs and l centres.
inline size_t RbfEvaluateWork(int n, int l) { return static_cast<size_t>(n) + 4 * static_cast<size_t>(l); }

// y: outputs (M); dydx: M x N row-major, or null for values only; work: RbfEvaluateWork(N, L).
template <class Centres, class Weights>
void RbfEvaluate(const InputScaling& scaling, const Centres& centres, const Weights& weights, const double* x,
                 double* y, double* dydx, double* work) {
  const Eigen::Index n = centres.cols(), m = weights.cols(), l = centres.rows();
  double* xn = work;
  Eigen::Map<Eigen::ArrayXd> d2(work + n, l), lg(work + n + l, l), phi(work + n + 2 * l, l), wg(work + n + 3 * l, l);
  for (Eigen::Index i = 0; i < n; ++i) xn[i] = (x[i] - scaling.min[i]) / scaling.Scale(i);
  d2.setZero();
  for (Eigen::Index i = 0; i < n; ++i) d2 += (centres.col(i).array() - xn[i]).square();
  lg = (d2.sqrt() + 1.0).log();
  phi = d2 * lg;
  for (Eigen::Index j = 0; j < m; ++j) y[j] = weights.col(j).dot(phi.matrix());
  if (!dydx) return;
  // g into lg's place: 2 log(1 + mu) + mu / (1 + mu), with mu = sqrt(d2).
  lg = 2.0 * lg + d2.sqrt() / (d2.sqrt() + 1.0);
  for (Eigen::Index j = 0; j < m; ++j) {
    wg = weights.col(j).array() * lg;
    const double sum = wg.sum();
    for (Eigen::Index i = 0; i < n; ++i)
      dydx[j * n + i] = (xn[i] * sum - centres.col(i).dot(wg.matrix())) / scaling.Scale(i);
  }
}

}  // namespace cicada::numerics
