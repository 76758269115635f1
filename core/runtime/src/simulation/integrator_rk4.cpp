// Classical fixed-step Runge–Kutta 4: no allocation, no error control; the fast path for smooth
// non-stiff plants when the major step (or max_step) resolves the dynamics.
#include <algorithm>
#include <cmath>

#include "simulation/integrators.hpp"
#include "simulation/rk4_integrator.hpp"

namespace cicada::runtime {

Rk4Integrator::Rk4Integrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o, double major_step)
    : n_(n), rhs_(rhs), ctx_(ctx), k1_(n), k2_(n), k3_(n), k4_(n), tmp_(n), x_(n) {
  substeps_ = o.max_step > 0 ? std::max(1L, (long)std::ceil(major_step / o.max_step - 1e-12)) : 1;
}

void Rk4Integrator::Start(double t0, const double* x0) {
  t_ = t0;
  for (int i = 0; i < n_; ++i) x_[i] = x0[i];
}

int Rk4Integrator::Step(double t, double h, const double* x0, double* x1) {
  if (Eval(t, x0, k1_.data())) return -1;
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + 0.5 * h * k1_[i];
  if (Eval(t + 0.5 * h, tmp_.data(), k2_.data())) return -1;
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + 0.5 * h * k2_[i];
  if (Eval(t + 0.5 * h, tmp_.data(), k3_.data())) return -1;
  for (int i = 0; i < n_; ++i) tmp_[i] = x0[i] + h * k3_[i];
  if (Eval(t + h, tmp_.data(), k4_.data())) return -1;
  for (int i = 0; i < n_; ++i) x1[i] = x0[i] + h / 6.0 * (k1_[i] + 2 * k2_[i] + 2 * k3_[i] + k4_[i]);
  return 0;
}

// The plain path, written out as before events existed (not through Step): the same code, so
// that a graph without events pays nothing for them.
int Rk4Integrator::Advance(double t1, double* x) {
  const double h = (t1 - t_) / substeps_;
  for (long s = 0; s < substeps_; ++s) {
    const double t = t_ + s * h;
    if (Eval(t, x_.data(), k1_.data())) return -1;
    for (int i = 0; i < n_; ++i) tmp_[i] = x_[i] + 0.5 * h * k1_[i];
    if (Eval(t + 0.5 * h, tmp_.data(), k2_.data())) return -1;
    for (int i = 0; i < n_; ++i) tmp_[i] = x_[i] + 0.5 * h * k2_[i];
    if (Eval(t + 0.5 * h, tmp_.data(), k3_.data())) return -1;
    for (int i = 0; i < n_; ++i) tmp_[i] = x_[i] + h * k3_[i];
    if (Eval(t + h, tmp_.data(), k4_.data())) return -1;
    for (int i = 0; i < n_; ++i) x_[i] += h / 6.0 * (k1_[i] + 2 * k2_[i] + 2 * k3_[i] + k4_[i]);
  }
  t_ = t1;
  for (int i = 0; i < n_; ++i) x[i] = x_[i];
  return 0;
}

std::unique_ptr<Integrator> MakeRk4(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o, double major_step) {
  if (o.events) return MakeRk4WithEvents(n, rhs, ctx, o, major_step);
  return std::make_unique<Rk4Integrator>(n, rhs, ctx, o, major_step);
}

}  // namespace cicada::runtime
