// Unconstrained linear time-varying error MPC for one double-integrator channel, thesis section
// 5.2.2.1 (eqs. 110-116 for the altitude, 117-121 for each of x and y).
//
// The tracking error x~ = [p - p_ref, v - v_ref] of one axis obeys, by forward Euler,
//   x~(k+1) = A x~(k) + [0; b_k] u~(k),   A = [1 dt; 0 1],
// where u~ = u - u_ref is the input's deviation from its feedforward and b_k the input gain frozen
// at sample k (eq. 111: dt cos(theta) cos(phi) / m for the altitude; eq. 118: dt U1 / m for x and
// y). Over a prediction horizon Np with Nc free moves (u~ = 0, i.e. the feedforward alone, after
// Nc), the cost
//   J = sum_{j=1}^{Np-1} x~(k+j)' Q x~(k+j) + x~(k+Np)' G x~(k+Np) + sum_{i=0}^{Nc-1} R u~(k+i)^2,
// with Q = diag(q1, q2), G = diag(g1, g2), R > 0 (eqs. 113, 120), is minimised in closed form and
// only the first move is applied (receding horizon, eq. 116).
//
// Why this is cheap: the predictions are x~(k+j) = Phi_j x~0 + b Gamma_j u~, with Phi_j and
// Gamma_j independent of b. So the Hessian is b^2 M + R I and the gradient b L x~0, with M (Nc x Nc)
// and L (Nc x 2) fixed by (dt, Q, G, Nc, Np). With M = V diag(lambda) V' computed once, the first
// move is
//   u~0 = -b sum_i V(0,i) (V' L x~0)_i / (b^2 lambda_i + R),
// exact for every b in O(Nc) per sample: the time-varying problem costs no factorisation online.
// The derivation is in docs/mpc-pid.md.
#pragma once

#include <array>
#include <vector>

namespace cicada::numerics {

struct ErrorMpcWeights {
  double q1 = 1.0, q2 = 1.0;  // stage weights on the position and velocity errors (Q)
  double r = 1.0;             // input weight (R), > 0
  double g1 = 1.0, g2 = 1.0;  // terminal weights (G)
};

class ErrorMpc {
 public:
  ErrorMpc() = default;
  // Throws std::invalid_argument for dt <= 0, r <= 0, negative or non-finite weights, nc < 1 or
  // np < 1. nc > np is accepted and treated as nc = np (moves after the horizon cost nothing).
  ErrorMpc(double dt, const ErrorMpcWeights& w, int nc, int np);

  // The first optimal move u~0 for the error [position, velocity] and input gain b (b may be 0 or
  // negative; the cost stays convex because R > 0).
  double FirstMove(double position_error, double velocity_error, double b) const;

  // The full optimal move sequence (nc elements), computed by a direct solve of the normal
  // equations: the reference FirstMove is checked against in tests.
  std::vector<double> SolveDirect(double position_error, double velocity_error, double b) const;

  // The cost J of a move sequence (nc elements) from the error and gain, by forward simulation.
  double Cost(double position_error, double velocity_error, double b,
              const std::vector<double>& moves) const;

  int nc() const { return nc_; }
  int np() const { return np_; }

 private:
  double dt_ = 1.0;
  ErrorMpcWeights w_;
  int nc_ = 1, np_ = 1;
  // M = sum_j Gamma_j' W_j Gamma_j and L = sum_j Gamma_j' W_j Phi_j (column-major, nc x nc and nc x 2).
  std::vector<double> M_, L_;
  // Eigen-decomposition of M: lambda_i, c_i = V(0, i), d_i = (V' L)_i (two columns).
  std::vector<double> lambda_, c_;
  std::vector<std::array<double, 2>> d_;
};

}  // namespace cicada::numerics
