#include "cicada/numerics/learning/prediction_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cicada::numerics {

bool PredictionModel::Jacobian(const double* x, double* y, double* dydx) {
  return FiniteDifferenceJacobian(*this, x, y, dydx);
}

bool FiniteDifferenceJacobian(PredictionModel& model, const double* x, double* y, double* dydx) {
  const int n = model.inputs(), m = model.outputs();
  const double base = std::cbrt(std::numeric_limits<double>::epsilon());
  std::vector<double> xp(x, x + n), yp(m), ym(m);
  if (!model.Predict(x, y)) return false;
  for (int o = 0; o < m; ++o)
    if (!std::isfinite(y[o])) return false;
  for (int i = 0; i < n; ++i) {
    const double h = base * std::max(1.0, std::abs(x[i]));
    xp[i] = x[i] + h;
    const double hp = xp[i] - x[i];  // the step actually taken, after rounding
    if (!model.Predict(xp.data(), yp.data())) return false;
    xp[i] = x[i] - h;
    const double hm = x[i] - xp[i];
    if (!model.Predict(xp.data(), ym.data())) return false;
    xp[i] = x[i];
    for (int o = 0; o < m; ++o) {
      const double d = (yp[o] - ym[o]) / (hp + hm);
      if (!std::isfinite(d)) return false;
      dydx[o * n + i] = d;
    }
  }
  return true;
}

bool JacobianAgrees(PredictionModel& model, const double* x, double rtol, double atol, double* worst) {
  const int n = model.inputs(), m = model.outputs();
  std::vector<double> y(m), ja(static_cast<size_t>(m) * n), jf(ja.size());
  if (worst) *worst = std::numeric_limits<double>::infinity();
  if (!model.Jacobian(x, y.data(), ja.data()) || !FiniteDifferenceJacobian(model, x, y.data(), jf.data())) return false;
  double ratio = 0;
  for (int o = 0; o < m; ++o) {
    double mo = 0;
    for (int i = 0; i < n; ++i) mo = std::max(mo, std::abs(jf[o * n + i]) * std::max(1.0, std::abs(x[i])));
    for (int i = 0; i < n; ++i) {
      const double tol = rtol * std::abs(jf[o * n + i]) + atol * mo / std::max(1.0, std::abs(x[i]));
      const double err = std::abs(ja[o * n + i] - jf[o * n + i]);
      if (!std::isfinite(err)) return false;
      ratio = std::max(ratio, tol > 0 ? err / tol : (err > 0 ? HUGE_VAL : 0.0));
    }
  }
  if (worst) *worst = ratio;
  return ratio <= 1.0;
}

}  // namespace cicada::numerics
