#include "cicada/numerics/control/nmpc.hpp"
#include "cicada/numerics/io/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "nmpc_nlopt.hpp"

namespace cicada::numerics {

// Where regressor entry e of model m at prediction step i comes from.
struct Nmpc::Source {
  enum Kind { PastOutput, PastInput, Predicted, Decision } kind;
  int index;  // output j or input n
  int at;     // PastOutput/PastInput: age; Predicted: step t (1-based); Decision: block q
};

const char* ToString(NmpcStatus s) {
  switch (s) {
    case NmpcStatus::Converged: return "converged";
    case NmpcStatus::TerminalRelaxed: return "terminal_relaxed";
    case NmpcStatus::ModelFailed: return "model_failed";
    case NmpcStatus::NotConverged: return "not_converged";
    case NmpcStatus::SolverFailed: return "solver_failed";
  }
  return "unknown";
}

namespace {

[[noreturn]] void Bad(const std::string& what) { throw std::invalid_argument("nmpc: " + what); }

std::string Num(double v) { return NumberText(v, 6); }  // %g

// One value for every element, or exactly n values; finite, >= 0 and, when monotone, non-decreasing.
std::vector<double> Expand(const std::vector<double>& v, int n, const char* name, const char* eq) {
  if (v.size() != 1 && static_cast<int>(v.size()) != n)
    Bad(std::string(name) + " has " + std::to_string(v.size()) + " values; give one, or " + std::to_string(n));
  std::vector<double> out(n, v.front());
  if (v.size() > 1) out = v;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(out[i]) || out[i] < 0) Bad(std::string(name) + "(" + std::to_string(i + 1) + ") = " + Num(out[i]) + " must be finite and >= 0");
    if (i > 0 && out[i] < out[i - 1])
      Bad(std::string(name) + " must be non-decreasing (eq. " + eq + ", the stability condition of Theorem 4): " + name + "(" +
          std::to_string(i + 1) + ") = " + Num(out[i]) + " < " + name + "(" + std::to_string(i) + ") = " + Num(out[i - 1]));
  }
  return out;
}

std::vector<double> PerSignal(const std::vector<double>& v, int n, double fallback, const char* name) {
  if (v.empty()) return std::vector<double>(n, fallback);
  if (static_cast<int>(v.size()) != n)
    Bad(std::string(name) + " has " + std::to_string(v.size()) + " values; the layout has " + std::to_string(n));
  return v;
}

std::vector<double> Ranges(const std::vector<SignalScale>& s, int n, const char* name) {
  if (s.empty()) return std::vector<double>(n, 1.0);
  if (static_cast<int>(s.size()) != n)
    Bad(std::string(name) + " has " + std::to_string(s.size()) + " entries; the layout has " + std::to_string(n));
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) {
    if (!(s[i].range > 0) || !std::isfinite(s[i].range) || !std::isfinite(s[i].offset))
      Bad(std::string(name) + "[" + std::to_string(i) + "].range = " + Num(s[i].range) + " must be finite and > 0");
    r[i] = s[i].range;
  }
  return r;
}

}  // namespace

Nmpc::Nmpc(RegressorLayout layout, NmpcSettings settings)
    : layout_(std::move(layout)), settings_(std::move(settings)), history_(layout_) {
  const NmpcSettings& s = settings_;
  nu_ = layout_.inputs(), ny_ = layout_.outputs(), hp_ = s.hp, hu_ = s.hu;
  if (hp_ < 1) Bad("the prediction horizon Hp = " + std::to_string(hp_) + " must be >= 1");
  if (hu_ < 1) Bad("the control horizon Hu = " + std::to_string(hu_) + " must be >= 1");
  if (hu_ > hp_) Bad("the control horizon Hu = " + std::to_string(hu_) + " exceeds the prediction horizon Hp = " + std::to_string(hp_));
  nz_ = hu_ * nu_;
  mu_ = Expand(s.mu, hp_, "mu", "165");
  rho_ = Expand(s.rho, hu_, "rho", "166");
  w_ = PerSignal(s.output_weight, ny_, 1.0, "output_weight");
  for (int j = 0; j < ny_; ++j) {
    if (!std::isfinite(w_[j]) || w_[j] < 0) Bad("output_weight[" + std::to_string(j) + "] must be finite and >= 0");
    if (w_[j] > 0) tracked_.push_back(j);
  }
  if (tracked_.empty()) Bad("no output is tracked (every output_weight is 0)");
  ry_ = Ranges(s.output_scale, ny_, "output_scale");
  ru_ = Ranges(s.input_scale, nu_, "input_scale");
  const double inf = std::numeric_limits<double>::infinity();
  const auto dlo = PerSignal(s.du_min, nu_, -inf, "du_min"), dhi = PerSignal(s.du_max, nu_, inf, "du_max");
  const auto ulo = PerSignal(s.u_min, nu_, -inf, "u_min"), uhi = PerSignal(s.u_max, nu_, inf, "u_max");
  for (int n = 0; n < nu_; ++n) {
    if (!(dlo[n] <= 0 && dhi[n] >= 0))
      Bad("du bounds of u" + std::to_string(n) + " [" + Num(dlo[n]) + ", " + Num(dhi[n]) +
          "] must contain 0 (du = 0 beyond Hu, eq. 160)");
    if (!(ulo[n] <= uhi[n])) Bad("u_min of u" + std::to_string(n) + " exceeds its u_max");
    for (int q = 0; q < hu_; ++q) {
      if (std::isfinite(uhi[n])) u_bounds_.push_back({q, n, 1.0, uhi[n]});
      if (std::isfinite(ulo[n])) u_bounds_.push_back({q, n, -1.0, ulo[n]});
    }
  }
  zlo_.resize(nz_), zhi_.resize(nz_);
  for (int q = 0; q < hu_; ++q)
    for (int n = 0; n < nu_; ++n) zlo_[q * nu_ + n] = dlo[n] / ru_[n], zhi_[q * nu_ + n] = dhi[n] / ru_[n];
  if (s.max_evaluations < 1) Bad("max_evaluations must be >= 1");
  if (!(s.terminal_tolerance > 0)) Bad("terminal_tolerance must be > 0");
  if (!(s.disturbance_filter >= 0 && s.disturbance_filter < 1)) Bad("disturbance_filter must lie in [0, 1)");
  d_.assign(ny_, 0.0);
  rate_ = PerSignal(s.reference_rate, ny_, 0.0, "reference_rate");
  for (int j = 0; j < ny_; ++j)
    if (!(rate_[j] >= 0) || !std::isfinite(rate_[j])) Bad("reference_rate[" + std::to_string(j) + "] must be finite and >= 0");
  if (!(s.reference_filter >= 0 && s.reference_filter < 1)) Bad("reference_filter must lie in [0, 1)");
  rate_state_.assign(ny_, 0.0);
  BuildSources();
  plan_.assign(nz_, 0.0);
  yhat_.assign(hp_ * ny_, 0.0), sens_.assign(hp_ * ny_ * nz_, 0.0), useq_.assign(nz_, 0.0);
  models_.assign(layout_.models(), nullptr);
  nlopt_ = std::make_unique<Nlopt>();
  nlopt_->opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(nz_));
  if (!nlopt_->opt) throw std::runtime_error("nmpc: NLopt could not create an SLSQP solver");
  nlopt_set_lower_bounds(nlopt_->opt, zlo_.data());
  nlopt_set_upper_bounds(nlopt_->opt, zhi_.data());
  nlopt_set_maxeval(nlopt_->opt, s.max_evaluations);
  nlopt_set_ftol_rel(nlopt_->opt, s.ftol_rel);
  nlopt_set_xtol_rel(nlopt_->opt, s.xtol_rel);
  nlopt_set_xtol_abs1(nlopt_->opt, s.xtol_abs);
  const std::vector<double> y0(ny_, 0.0), u0(nu_, 0.0);
  history_.Fill(y0.data(), u0.data());
}

Nmpc::~Nmpc() = default;
Nmpc::Nmpc(Nmpc&&) noexcept = default;
Nmpc& Nmpc::operator=(Nmpc&&) noexcept = default;

void Nmpc::BuildSources() {
  source_begin_.clear();
  sources_.clear();
  size_t widest = 0;
  for (int i = 1; i <= hp_; ++i)
    for (int m = 0; m < layout_.models(); ++m) {
      source_begin_.push_back(static_cast<int>(sources_.size()));
      for (const RegressorEntry& e : layout_.model(m).regressor) {
        const int t = i - e.lag;  // the entry is the signal at time k + t
        if (e.signal == Signal::Output)
          sources_.push_back(t <= 0 ? Source{Source::PastOutput, e.index, -t} : Source{Source::Predicted, e.index, t});
        else
          sources_.push_back(t <= -1 ? Source{Source::PastInput, e.index, -t - 1}
                                     : Source{Source::Decision, e.index, std::min(t, hu_ - 1)});
      }
      widest = std::max(widest, layout_.model(m).regressor.size());
    }
  source_begin_.push_back(static_cast<int>(sources_.size()));
  x_.resize(widest), dxdz_.resize(widest * nz_);
}

void Nmpc::SetModels(const std::vector<PredictionModel*>& models) {
  if (static_cast<int>(models.size()) != layout_.models())
    Bad(std::to_string(models.size()) + " prediction models given; the layout has " + std::to_string(layout_.models()));
  size_t widest_out = 0, widest_jac = 0;
  for (int m = 0; m < layout_.models(); ++m) {
    if (!models[m]) Bad("prediction model " + std::to_string(m) + " is missing");
    layout_.CheckModel(m, models[m]->inputs(), models[m]->outputs(), "nmpc");
    widest_out = std::max(widest_out, static_cast<size_t>(models[m]->outputs()));
    widest_jac = std::max(widest_jac, static_cast<size_t>(models[m]->outputs() * models[m]->inputs()));
  }
  models_ = models;
  fd_jacobian_.assign(models_.size(), 0);
  check_pending_.assign(models_.size(), 0);
  for (size_t m = 0; m < models_.size(); ++m) {
    fd_jacobian_[m] = !models_[m]->HasJacobian();
    check_pending_[m] = !fd_jacobian_[m] && settings_.check_jacobians;
  }
  y_.resize(widest_out), jac_.resize(widest_jac);
  cache_valid_ = false;
}

void Nmpc::Reset(const double* y0, const double* u0) {
  history_.Fill(y0, u0);
  std::fill(plan_.begin(), plan_.end(), 0.0);
  std::fill(d_.begin(), d_.end(), 0.0);
  rate_started_ = false;
  cache_valid_ = false;
}

void Nmpc::Observe(const double* y) {
  history_.PushOutput(y);
  cache_valid_ = false;
  if (settings_.offset_free) EstimateDisturbance(y);
}

// d(k) = y(k) - yhat(k|k-1): each model at the regressor whose target is y(k), before it learns
// y(k). A model that fails there keeps the previous estimate of its outputs.
void Nmpc::EstimateDisturbance(const double* y) {
  const double alpha = settings_.disturbance_filter;
  for (int m = 0; m < layout_.models(); ++m) {
    if (!models_[m]) return;
    TargetRegressor(m, x_.data());
    if (!models_[m]->Predict(x_.data(), y_.data())) continue;
    const auto& outs = layout_.model(m).predicts;
    for (size_t o = 0; o < outs.size(); ++o)
      if (std::isfinite(y_[o])) d_[outs[o]] = alpha * d_[outs[o]] + (1 - alpha) * (y[outs[o]] - y_[o]);
  }
}

void Nmpc::RecordInput(const double* u) {
  history_.PushInput(u);
  std::fill(plan_.begin(), plan_.end(), 0.0);
  cache_valid_ = false;
}

void Nmpc::ReplaceAppliedInput(const double* u) {
  history_.ReplaceNewestInput(u);
  cache_valid_ = false;
}

// Predictions yhat(k+1..k+Hp) of the scaled moves z; with `sensitivities`, also d yhat / dz.
bool Nmpc::Rollout(const double* z, bool sensitivities) {
  for (int n = 0; n < nu_; ++n) {
    double u = history_.input(n, 0);
    for (int q = 0; q < hu_; ++q) useq_[q * nu_ + n] = (u += z[q * nu_ + n] * ru_[n]);
  }
  int block = 0;
  for (int i = 1; i <= hp_; ++i)
    for (int m = 0; m < layout_.models(); ++m, ++block) {
      const Source* src = sources_.data() + source_begin_[block];
      const int nin = source_begin_[block + 1] - source_begin_[block];
      for (int e = 0; e < nin; ++e) {
        const Source& s = src[e];
        double* row = dxdz_.data() + e * nz_;
        switch (s.kind) {
          case Source::PastOutput: x_[e] = history_.output(s.index, s.at); break;
          case Source::PastInput: x_[e] = history_.input(s.index, s.at); break;
          case Source::Predicted: x_[e] = yhat_[(s.at - 1) * ny_ + s.index]; break;
          case Source::Decision: x_[e] = useq_[s.at * nu_ + s.index]; break;
        }
        if (!sensitivities) continue;
        if (s.kind == Source::Predicted) {
          std::memcpy(row, sens_.data() + ((s.at - 1) * ny_ + s.index) * nz_, sizeof(double) * nz_);
        } else {
          std::fill(row, row + nz_, 0.0);
          if (s.kind == Source::Decision)
            for (int q = 0; q <= s.at; ++q) row[q * nu_ + s.index] = ru_[s.index];
        }
      }
      PredictionModel& model = *models_[m];
      if (sensitivities && check_pending_[m]) {
        check_pending_[m] = 0;
        if (!JacobianAgrees(model, x_.data())) fd_jacobian_[m] = 1, ++counters_.jacobian_mismatches;
      }
      bool ok;
      if (!sensitivities) ok = model.Predict(x_.data(), y_.data());
      else if (fd_jacobian_[m]) ok = FiniteDifferenceJacobian(model, x_.data(), y_.data(), jac_.data());
      else ok = model.Jacobian(x_.data(), y_.data(), jac_.data());
      const auto& outs = layout_.model(m).predicts;
      for (size_t o = 0; ok && o < outs.size(); ++o) ok = std::isfinite(y_[o]);
      if (!ok) return false;
      for (size_t o = 0; o < outs.size(); ++o) {
        // Offset-free: d(k) rides on every prediction, so the chained regressors carry it too
        // (at a steady state the corrected prediction is then the plant's own, step after step).
        yhat_[(i - 1) * ny_ + outs[o]] = settings_.offset_free ? y_[o] + d_[outs[o]] : y_[o];
        if (!sensitivities) continue;
        double* srow = sens_.data() + ((i - 1) * ny_ + outs[o]) * nz_;
        std::fill(srow, srow + nz_, 0.0);
        for (int e = 0; e < nin; ++e) {
          const double d = jac_[o * nin + e];
          if (!std::isfinite(d)) return false;
          if (d == 0.0) continue;
          const double* row = dxdz_.data() + e * nz_;
          for (int p = 0; p < nz_; ++p) srow[p] += d * row[p];
        }
      }
    }
  return true;
}

// J of eq. (159) in scaled variables from the last rollout; its gradient in z when grad_z is set
// (then the rollout must have had sensitivities).
double Nmpc::CostOfRollout(const double* z, double* grad_z) const {
  double j = 0;
  if (grad_z) std::fill(grad_z, grad_z + nz_, 0.0);
  for (int i = 0; i < hp_; ++i)
    for (int t : tracked_) {
      const double e = (reference_[i * ny_ + t] - yhat_[i * ny_ + t]) / ry_[t];
      const double c = mu_[i] * w_[t];
      j += c * e * e;
      if (!grad_z) continue;
      const double g = -2.0 * c * e / ry_[t];
      const double* srow = sens_.data() + (i * ny_ + t) * nz_;
      for (int p = 0; p < nz_; ++p) grad_z[p] += g * srow[p];
    }
  for (int q = 0; q < hu_; ++q)
    for (int n = 0; n < nu_; ++n) {
      const double v = z[q * nu_ + n];
      j += rho_[q] * v * v;
      if (grad_z) grad_z[q * nu_ + n] += 2.0 * rho_[q] * v;
    }
  return j;
}

double Nmpc::Cost(const double* reference, const double* du, double* grad) {
  for (PredictionModel* m : models_)
    if (!m) throw std::logic_error("nmpc: Cost before SetModels");
  reference_ = reference;
  std::vector<double> z(nz_), gz(nz_);
  for (int p = 0; p < nz_; ++p) z[p] = du[p] / ru_[p % nu_];
  cache_valid_ = false;
  if (!Rollout(z.data(), grad != nullptr)) return std::numeric_limits<double>::quiet_NaN();
  const double j = CostOfRollout(z.data(), grad ? gz.data() : nullptr);
  if (grad)
    for (int p = 0; p < nz_; ++p) grad[p] = gz[p] / ru_[p % nu_];
  return j;
}

}  // namespace cicada::numerics
