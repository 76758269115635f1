// The SLSQP side of Nmpc (nmpc.hpp): objective and constraint callbacks, warm start, the solve
// and its failure handling. nmpc.cpp holds the setup, the rollout and the cost.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "nmpc_nlopt.hpp"

namespace cicada::numerics {

// The cost SLSQP sees at a rejected trial point: large enough for any line search to back off,
// finite so that its arithmetic stays finite.
constexpr double kRejected = 1e30;

bool Nmpc::RejectTrial() {
  cache_valid_ = false;
  if (settings_.nonfinite_trial == NonFiniteTrial::Backtrack && run_evaluations_ > 1 && !model_failed_) {
    ++counters_.nonfinite_evaluations;
    return true;
  }
  model_failed_ = true;
  nlopt_force_stop(nlopt_->opt);
  return false;
}

double Nmpc::Objective(const double* z, double* grad) {
  ++counters_.evaluations;
  ++run_evaluations_;
  const auto fail = [&] {
    if (grad) std::fill(grad, grad + nz_, 0.0);
    RejectTrial();
    return kRejected;
  };
  if (model_failed_) return fail();
  if (settings_.gradient == GradientMode::FiniteDifferenceCost && grad) {
    // Forward differences of J over z: the baseline of the benchmark (nz + 1 rollouts).
    std::vector<double> zp(z, z + nz_);
    if (!Rollout(z, false)) return fail();
    const double j0 = CostOfRollout(z, nullptr);
    for (int p = 0; p < nz_; ++p) {
      const double h = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z[p]));
      zp[p] = z[p] + h;
      if (!Rollout(zp.data(), false)) return fail();
      grad[p] = (CostOfRollout(zp.data(), nullptr) - j0) / (zp[p] - z[p]);
      zp[p] = z[p];
    }
    if (!Rollout(z, false)) return fail();  // leave the rollout of z for the constraints
    z_cached_.assign(z, z + nz_), cache_valid_ = true, cache_has_sens_ = false;
    return j0;
  }
  if (!Rollout(z, grad != nullptr)) return fail();
  z_cached_.assign(z, z + nz_), cache_valid_ = true, cache_has_sens_ = grad != nullptr;
  return CostOfRollout(z, grad);
}

// r(k+Hp) - yhat(k+Hp) = 0 on the tracked outputs, scaled (eq. 160, third line).
void Nmpc::Terminal(double* result, const double* z, double* grad) {
  const int m = static_cast<int>(tracked_.size());
  const bool want_sens = grad && settings_.gradient == GradientMode::ModelJacobians;
  const bool cached = cache_valid_ && (!want_sens || cache_has_sens_) &&
                      std::memcmp(z_cached_.data(), z, sizeof(double) * nz_) == 0;
  const auto reject = [&] {
    std::fill(result, result + m, RejectTrial() ? kRejected : 0.0);
    if (grad) std::fill(grad, grad + m * nz_, 0.0);
  };
  if (model_failed_) return reject();
  if (!cached) {
    cache_valid_ = false;
    if (!Rollout(z, want_sens)) return reject();
  }
  for (int c = 0; c < m; ++c) result[c] = (reference_[(hp_ - 1) * ny_ + tracked_[c]] - yhat_[(hp_ - 1) * ny_ + tracked_[c]]) / ry_[tracked_[c]];
  if (!grad) return;
  if (want_sens) {
    for (int c = 0; c < m; ++c) {
      const double* srow = sens_.data() + ((hp_ - 1) * ny_ + tracked_[c]) * nz_;
      for (int p = 0; p < nz_; ++p) grad[c * nz_ + p] = -srow[p] / ry_[tracked_[c]];
    }
    return;
  }
  std::vector<double> zp(z, z + nz_);
  for (int p = 0; p < nz_; ++p) {
    const double h = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z[p]));
    zp[p] = z[p] + h;
    if (!Rollout(zp.data(), false)) return reject();
    for (int c = 0; c < m; ++c) {
      const int t = tracked_[c];
      grad[c * nz_ + p] = ((reference_[(hp_ - 1) * ny_ + t] - yhat_[(hp_ - 1) * ny_ + t]) / ry_[t] - result[c]) / (zp[p] - z[p]);
    }
    zp[p] = z[p];
  }
  cache_valid_ = false;
}

// sign * (u_n(k+q) - limit) <= 0, u_n(k+q) = u_n(k-1) + sum_{p<=q} z_p range_n: linear in z.
void Nmpc::InputBounds(double* result, const double* z, double* grad) const {
  for (size_t b = 0; b < u_bounds_.size(); ++b) {
    const Bound& c = u_bounds_[b];
    double u = history_.input(c.n, 0);
    for (int q = 0; q <= c.q; ++q) u += z[q * nu_ + c.n] * ru_[c.n];
    result[b] = c.sign * (u - c.limit);
    if (!grad) continue;
    double* g = grad + b * nz_;
    std::fill(g, g + nz_, 0.0);
    for (int q = 0; q <= c.q; ++q) g[q * nu_ + c.n] = c.sign * ru_[c.n];
  }
}

double Nmpc::ObjectiveThunk(unsigned, const double* z, double* grad, void* self) {
  return static_cast<Nmpc*>(self)->Objective(z, grad);
}
void Nmpc::TerminalThunk(unsigned, double* r, unsigned, const double* z, double* g, void* self) {
  static_cast<Nmpc*>(self)->Terminal(r, z, g);
}
void Nmpc::InputBoundsThunk(unsigned, double* r, unsigned, const double* z, double* g, void* self) {
  static_cast<Nmpc*>(self)->InputBounds(r, z, g);
}

// The previous plan shifted by one sample with du = 0 appended (the suboptimal sequence of
// eq. 171), projected onto the u and du bounds from the current u(k-1); scaled.
std::vector<double> Nmpc::ShiftedPlan() const {
  const NmpcSettings& s = settings_;
  std::vector<double> z(nz_, 0.0);
  for (int n = 0; n < nu_; ++n) {
    double u = history_.input(n, 0);
    const double lo = s.u_min.empty() ? -HUGE_VAL : s.u_min[n], hi = s.u_max.empty() ? HUGE_VAL : s.u_max[n];
    for (int q = 0; q < hu_; ++q) {
      const double du = q + 1 < hu_ ? plan_[(q + 1) * nu_ + n] : 0.0;
      double zq = (std::clamp(u + du, std::min(lo, u), std::max(hi, u)) - u) / ru_[n];
      zq = std::clamp(zq, zlo_[q * nu_ + n], zhi_[q * nu_ + n]);
      z[q * nu_ + n] = zq;
      u += zq * ru_[n];
    }
  }
  return z;
}

double Nmpc::TerminalResidual() const {
  double r = 0;
  for (int t : tracked_) r = std::max(r, std::abs(reference_[(hp_ - 1) * ny_ + t] - yhat_[(hp_ - 1) * ny_ + t]) / ry_[t]);
  return r;
}

// One SLSQP run from z (in: the warm start; out: its last point). Returns NLopt's result code.
int Nmpc::RunSlsqp(bool with_terminal, std::vector<double>& z, double& cost, int& evaluations) {
  nlopt_opt o = nlopt_->opt;
  nlopt_remove_inequality_constraints(o);
  nlopt_remove_equality_constraints(o);
  nlopt_set_min_objective(o, &Nmpc::ObjectiveThunk, this);
  if (!u_bounds_.empty()) {
    const std::vector<double> tol(u_bounds_.size(), 1e-10);
    nlopt_add_inequality_mconstraint(o, static_cast<unsigned>(u_bounds_.size()), &Nmpc::InputBoundsThunk, this, tol.data());
  }
  if (with_terminal) {
    const std::vector<double> tol(tracked_.size(), 0.01 * settings_.terminal_tolerance);
    nlopt_add_equality_mconstraint(o, static_cast<unsigned>(tracked_.size()), &Nmpc::TerminalThunk, this, tol.data());
  }
  model_failed_ = false;
  cache_valid_ = false;
  run_evaluations_ = 0;
  const int64_t before = counters_.evaluations;
  cost = 0;
  const nlopt_result r = nlopt_optimize(o, z.data(), &cost);
  evaluations += static_cast<int>(counters_.evaluations - before);
  return r;
}

namespace {
NmpcStatus Classify(int r, bool model_failed) {
  if (model_failed) return NmpcStatus::ModelFailed;
  if (r == NLOPT_MAXEVAL_REACHED || r == NLOPT_MAXTIME_REACHED) return NmpcStatus::NotConverged;
  return r > 0 ? NmpcStatus::Converged : NmpcStatus::SolverFailed;
}
}  // namespace

// The reference the solve tracks: the given one, or (reference_rate, reference_filter) shaped from
// the measured outputs so that a model that has not seen the target region is led there gradually.
const double* Nmpc::ShapeReference(const double* reference) {
  const bool rate = std::any_of(rate_.begin(), rate_.end(), [](double v) { return v > 0; });
  const double alpha = settings_.reference_filter;
  if (!rate && alpha == 0) return reference;
  shaped_.assign(reference, reference + hp_ * ny_);
  for (int t : tracked_) {
    const double y = history_.output(t, 0);
    if (rate_[t] > 0) {
      if (!rate_started_) rate_state_[t] = y;
      for (int i = 0; i < hp_; ++i) {
        const double step = (i + 1) * rate_[t];
        shaped_[i * ny_ + t] = rate_state_[t] + std::clamp(reference[i * ny_ + t] - rate_state_[t], -step, step);
      }
      rate_state_[t] = shaped_[t];
    }
    double a = 1;
    for (int i = 0; alpha > 0 && i < hp_; ++i) {
      a *= alpha;
      double& r = shaped_[i * ny_ + t];
      r -= a * (r - y);
    }
  }
  rate_started_ = true;
  return shaped_.data();
}

NmpcResult Nmpc::Solve(const double* reference, double* u) {
  for (PredictionModel* m : models_)
    if (!m) throw std::logic_error("nmpc: Solve before SetModels");
  reference_ = ShapeReference(reference);
  ++counters_.solves;
  NmpcResult res;
  const std::vector<double> warm = ShiftedPlan();
  std::vector<double> z = warm;
  double cost = 0;
  int r = RunSlsqp(settings_.terminal_constraint, z, cost, res.evaluations);
  res.status = Classify(r, model_failed_);
  if (settings_.terminal_constraint && res.status != NmpcStatus::ModelFailed) {
    // Infeasible (or not met): drop the terminal constraint and solve again from the warm start.
    const bool met = res.status == NmpcStatus::Converged && Rollout(z.data(), false) &&
                     TerminalResidual() <= settings_.terminal_tolerance;
    if (!met) {
      z = warm;
      r = RunSlsqp(false, z, cost, res.evaluations);
      res.status = Classify(r, model_failed_);
      if (res.status == NmpcStatus::Converged) res.status = NmpcStatus::TerminalRelaxed, ++counters_.terminal_relaxations;
    }
  }
  res.solver_code = r;
  // The applied plan's predictions (kept for logging), cost and terminal residual. A solution that
  // does not roll out finitely (SLSQP ended on a rejected point) is a model failure.
  cache_valid_ = false;
  bool ok = res.status == NmpcStatus::Converged || res.status == NmpcStatus::TerminalRelaxed;
  bool finite = ok && Rollout(z.data(), false);
  if (ok && !finite) res.status = NmpcStatus::ModelFailed, ok = false;
  switch (res.status) {
    case NmpcStatus::Converged: case NmpcStatus::TerminalRelaxed: break;
    case NmpcStatus::ModelFailed: ++counters_.model_failures; break;
    case NmpcStatus::NotConverged: ++counters_.not_converged; break;
    case NmpcStatus::SolverFailed: ++counters_.solver_failures; break;
  }
  if (!ok) ++counters_.failures, z = warm, finite = Rollout(z.data(), false);
  for (int p = 0; p < nz_; ++p) plan_[p] = z[p] * ru_[p % nu_];
  res.cost = finite ? CostOfRollout(z.data(), nullptr) : std::numeric_limits<double>::quiet_NaN();
  res.terminal_residual = finite ? TerminalResidual() : std::numeric_limits<double>::quiet_NaN();
  for (int n = 0; n < nu_; ++n) {
    u[n] = history_.input(n, 0) + plan_[n];
    if (!settings_.u_min.empty()) u[n] = std::max(u[n], settings_.u_min[n]);
    if (!settings_.u_max.empty()) u[n] = std::min(u[n], settings_.u_max[n]);
  }
  history_.PushInput(u);
  return res;
}

}  // namespace cicada::numerics
