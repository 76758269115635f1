#include "cicada/numerics/control/error_mpc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace cicada::numerics {

namespace {

bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

// Gamma_j(:, i) = A^(j-1-i) [0; 1] = [(j-1-i) dt; 1] for i < min(j, nc), else 0 (the input gain b
// is factored out). Phi_j = A^j = [1 j dt; 0 1].
struct Prediction {
  Eigen::MatrixXd gamma;  // 2 x nc
  Eigen::Matrix2d phi;
};

Prediction At(int j, int nc, double dt) {
  Prediction p;
  p.gamma = Eigen::MatrixXd::Zero(2, nc);
  for (int i = 0; i < std::min(j, nc); ++i) {
    p.gamma(0, i) = (j - 1 - i) * dt;
    p.gamma(1, i) = 1.0;
  }
  p.phi << 1.0, j * dt, 0.0, 1.0;
  return p;
}

}  // namespace

ErrorMpc::ErrorMpc(double dt, const ErrorMpcWeights& w, int nc, int np) : dt_(dt), w_(w) {
  if (!(std::isfinite(dt) && dt > 0.0))
    throw std::invalid_argument("error MPC: dt = " + std::to_string(dt) + " must be > 0");
  if (!(std::isfinite(w.r) && w.r > 0.0))
    throw std::invalid_argument("error MPC: the input weight R = " + std::to_string(w.r) +
                                " must be > 0");
  if (!(NonNegative(w.q1) && NonNegative(w.q2) && NonNegative(w.g1) && NonNegative(w.g2)))
    throw std::invalid_argument("error MPC: the weights Q and G must be finite and >= 0");
  if (nc < 1 || np < 1)
    throw std::invalid_argument("error MPC: horizons Nc = " + std::to_string(nc) +
                                ", Np = " + std::to_string(np) + " must be >= 1");
  np_ = np;
  nc_ = std::min(nc, np);

  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nc_, nc_);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(nc_, 2);
  for (int j = 1; j <= np_; ++j) {
    const Prediction p = At(j, nc_, dt_);
    Eigen::Matrix2d W = Eigen::Matrix2d::Zero();
    W(0, 0) = j < np_ ? w_.q1 : w_.g1;
    W(1, 1) = j < np_ ? w_.q2 : w_.g2;
    M.noalias() += p.gamma.transpose() * W * p.gamma;
    L.noalias() += p.gamma.transpose() * W * p.phi;
  }
  M_.assign(M.data(), M.data() + M.size());  // symmetric
  L_.assign(L.data(), L.data() + L.size());  // column-major

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
  const Eigen::MatrixXd& V = eig.eigenvectors();
  const Eigen::MatrixXd D = V.transpose() * L;  // nc x 2
  lambda_.resize(nc_);
  c_.resize(nc_);
  d_.resize(nc_);
  for (int i = 0; i < nc_; ++i) {
    // M is positive semi-definite; round-off may leave a tiny negative eigenvalue.
    lambda_[i] = std::max(eig.eigenvalues()(i), 0.0);
    c_[i] = V(0, i);
    d_[i] = {D(i, 0), D(i, 1)};
  }
}

double ErrorMpc::FirstMove(double position_error, double velocity_error, double b) const {
  const double b2 = b * b;
  double sum = 0.0;
  for (int i = 0; i < nc_; ++i)
    sum += c_[i] * (d_[i][0] * position_error + d_[i][1] * velocity_error) / (b2 * lambda_[i] + w_.r);
  return -b * sum;
}

std::vector<double> ErrorMpc::SolveDirect(double position_error, double velocity_error,
                                          double b) const {
  const Eigen::Map<const Eigen::MatrixXd> M(M_.data(), nc_, nc_);
  const Eigen::Map<const Eigen::MatrixXd> L(L_.data(), nc_, 2);
  const Eigen::MatrixXd H = b * b * M + w_.r * Eigen::MatrixXd::Identity(nc_, nc_);
  const Eigen::VectorXd g = b * (L * Eigen::Vector2d(position_error, velocity_error));
  const Eigen::VectorXd u = H.ldlt().solve(-g);
  return {u.data(), u.data() + u.size()};
}

double ErrorMpc::Cost(double position_error, double velocity_error, double b,
                      const std::vector<double>& moves) const {
  double p = position_error, v = velocity_error, J = 0.0;
  for (int j = 0; j < np_; ++j) {
    const double u = j < nc_ && j < static_cast<int>(moves.size()) ? moves[j] : 0.0;
    if (j < nc_) J += w_.r * u * u;
    // x~(k+1) = A x~(k) + [0; b] u~(k)
    p = p + dt_ * v;
    v = v + b * u;
    const bool terminal = j + 1 == np_;
    J += (terminal ? w_.g1 : w_.q1) * p * p + (terminal ? w_.g2 : w_.q2) * v * v;
  }
  return J;
}

}  // namespace cicada::numerics
