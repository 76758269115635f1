// A one-step prediction model as the NMPC solver (nmpc.hpp) sees it: x (the regressor, inputs())
// -> y (outputs()), optionally with its Jacobian dy/dx. Offline RBF networks, ASFM networks, a
// plant's one-step map or a model service handle of the C ABI all sit behind this interface, so
// the solver never knows which one it predicts with.
//
// Failures are values, never exceptions: Predict and Jacobian return false when the model cannot
// answer (a service call failed, a non-finite result). The solver also checks the outputs for
// NaN/Inf itself, so a model need not.
#pragma once

namespace cicada::numerics {

class PredictionModel {
 public:
  virtual ~PredictionModel() = default;
  virtual int inputs() const = 0;
  virtual int outputs() const = 0;

  // y = f(x); x has inputs() values, y has room for outputs(). Not const: a model may keep work
  // space, and an instance is used by one thread at a time.
  virtual bool Predict(const double* x, double* y) = 0;

  // True when Jacobian gives analytic derivatives; otherwise the solver uses
  // FiniteDifferenceJacobian below.
  virtual bool HasJacobian() const { return false; }
  // y = f(x) and dydx = df/dx, row-major outputs() x inputs() (dydx[o * inputs() + i] =
  // dy_o/dx_i). The default answers with central finite differences of Predict.
  virtual bool Jacobian(const double* x, double* y, double* dydx);
};

// Central differences of model.Predict around x: step h_i = cbrt(eps) * max(1, |x_i|) (the step
// that balances truncation, O(h^2), against rounding, O(eps / h)). Writes y = f(x) too. Costs
// 2 inputs() + 1 predictions; false if any of them fails or is not finite.
bool FiniteDifferenceJacobian(PredictionModel& model, const double* x, double* y, double* dydx);

// The check of a model's analytic Jacobian at x against FiniteDifferenceJacobian: every entry
// must satisfy |J - J_fd| <= rtol |J_fd| + atol M_o / max(1, |x_i|), where M_o = max_i |J_fd,oi|
// max(1, |x_i|) is output o's largest response to a relative change of one input (so inputs of very
// different magnitudes, like a temperature and a concentration, are judged alike). The defaults
// leave room for models that are themselves adaptive integrations (noise ~1e-10) and catch a wrong
// derivative. False also when either Jacobian cannot be computed; *worst (if set) gets the largest
// ratio of an entry's error to its tolerance.
bool JacobianAgrees(PredictionModel& model, const double* x, double rtol = 1e-3, double atol = 1e-4,
                    double* worst = nullptr);

}  // namespace cicada::numerics
