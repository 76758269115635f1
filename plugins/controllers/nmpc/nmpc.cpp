// NMPC controller over model services (thesis 6.3.2, issue 12; docs/nmpc.md "The plugin").
// The solver is numerics::Nmpc; this file adapts the bound model handles to PredictionModels,
// turns parameters into NmpcSettings and runs one solve per sample. One class template: `nmpc`
// predicts with one model (slot m0, the NARX), `nmpc2` with two chained ones (m0, m1, the CSTR);
// the layout's model i is slot m<i>.
#include <cicada/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cicada/numerics/control/nmpc.hpp"
#include "layout_text.hpp"

namespace num = cicada::numerics;

namespace {

// A bound model service as the solver sees it. Failures are values: a call that throws (a model
// that failed or discarded) answers false, which the solver counts as a failed model call.
class HandleModel final : public num::PredictionModel {
 public:
  explicit HandleModel(cicada::ModelHandle& h) : h_(h) {}
  int inputs() const override { return h_.Inputs(); }
  int outputs() const override { return h_.Outputs(); }
  bool Predict(const double* x, double* y) override {
    try {
      h_.Predict(x, y);
      return true;
    } catch (...) {
      return false;
    }
  }
  bool HasJacobian() const override { return h_.HasJacobian(); }
  bool Jacobian(const double* x, double* y, double* dydx) override {
    if (!h_.HasJacobian()) return num::FiniteDifferenceJacobian(*this, x, y, dydx);
    try {
      h_.Jacobian(x, y, dydx);
      return true;
    } catch (...) {
      return false;
    }
  }

 private:
  cicada::ModelHandle& h_;
};

// "1 1 2.5" -> {1, 1, 2.5}; empty -> {}.
std::vector<double> Numbers(const std::string& text, const std::string& key) {
  std::vector<double> v;
  std::istringstream in(text);
  for (std::string t; in >> t;) {
    try {
      size_t used = 0;
      v.push_back(std::stod(t, &used));
      if (used != t.size()) throw std::invalid_argument(t);
    } catch (const std::logic_error&) {
      throw std::invalid_argument("parameter '" + key + "': '" + t + "' is not a number");
    }
  }
  return v;
}

// The defaults +-1e300 stand for "no bound" (JSON has no infinity).
std::vector<double> Unbounded(std::vector<double> v) {
  for (double& x : v)
    if (std::fabs(x) >= 1e299) x = std::copysign(HUGE_VAL, x);
  return v;
}

constexpr const char* kSlots[] = {"m0", "m1"};

}  // namespace

template <int N>
class NmpcController : public cicada::Controller {
 public:
  static constexpr const char* kName = N == 1 ? "nmpc" : "nmpc2";

  static void Declare(cicada::Spec<NmpcController>& s) {
    s.Summary(N == 1 ? "NMPC (SLSQP) over one one-step model service, slot m0 (thesis 6.3.2)"
                     : "NMPC (SLSQP) over two chained one-step model services, slots m0 and m1 (thesis 6.3.2)");
    s.Integer("inputs", &NmpcController::nu_, 1).Bounds(1, 100).Structural().Doc("plant inputs nu (u0..)");
    s.Integer("outputs", &NmpcController::ny_, 1).Bounds(1, 100).Structural().Doc("plant outputs ny (y0..)");
    s.String("layout", &NmpcController::layout_, "")
        .Doc("regressor layout: models separated by ';', each '<outputs> <- <entries>', entries y<j>@<lag> or "
             "u<i>@<lag>; model i is slot m<i> (e.g. 'y0 <- y0@1 y0@2 u0@1 u0@2 u0@3')");
    for (int i = 0; i < N; ++i) {
      const std::string m = kSlots[i];
      s.Integer(m + "_inputs", i == 0 ? &NmpcController::in0_ : &NmpcController::in1_, 1).Bounds(1, 1000)
          .Structural().Doc("inputs of the model in slot " + m + " (its regressor's length in the layout)");
      s.Integer(m + "_outputs", i == 0 ? &NmpcController::out0_ : &NmpcController::out1_, 1).Bounds(1, 100)
          .Structural().Doc("outputs of the model in slot " + m);
      s.ModelSlot(m).Inputs((m + "_inputs").c_str()).Outputs((m + "_outputs").c_str())
          .Doc("one-step model of layout entry " + std::to_string(i));
    }
    s.Integer("hp", &NmpcController::hp_, 10).Bounds(1, 1000).Tunable("nmpc").Doc("prediction horizon Hp");
    s.Integer("hu", &NmpcController::hu_, 8).Bounds(1, 1000).Tunable("nmpc").Doc("control horizon Hu <= Hp");
    s.Real("mu", &NmpcController::mu_, 1.0).Bounds(0, 1e12).Tunable("nmpc").Doc("output weight mu, every step");
    s.Real("rho", &NmpcController::rho_, 1.0).Bounds(0, 1e12).Tunable("nmpc").Doc("move weight rho, every step");
    s.String("mu_sequence", &NmpcController::mu_seq_, "")
        .Doc("instead of mu: Hp numbers mu(1..Hp), non-decreasing (eq. 165), separated by spaces");
    s.String("rho_sequence", &NmpcController::rho_seq_, "")
        .Doc("instead of rho: Hu numbers rho(1..Hu), non-decreasing (eq. 166)");
    s.RealVector("du_min", &NmpcController::du_min_, "inputs", -1e300).Doc("move bounds, raw units, <= 0");
    s.RealVector("du_max", &NmpcController::du_max_, "inputs", 1e300).Doc(">= 0");
    s.RealVector("u_min", &NmpcController::u_min_, "inputs", -1e300).Doc("input bounds, raw units");
    s.RealVector("u_max", &NmpcController::u_max_, "inputs", 1e300);
    s.RealVector("u0", &NmpcController::u0_, "inputs", 0.0)
        .Doc("the input the plant rests at before the first sample (the CSTR's 218.7777 K)");
    s.RealVector("output_weight", &NmpcController::w_, "outputs", 1.0).Doc("w_j; 0 = predicted, not tracked");
    s.RealVector("output_offset", &NmpcController::y_off_, "outputs", 0.0).Doc("scaled = (raw - offset) / range");
    s.RealVector("output_range", &NmpcController::y_range_, "outputs", 1.0).Doc("> 0");
    s.RealVector("input_offset", &NmpcController::u_off_, "inputs", 0.0);
    s.RealVector("input_range", &NmpcController::u_range_, "inputs", 1.0).Doc("> 0");
    s.Boolean("terminal_constraint", &NmpcController::terminal_, false)
        .Doc("r - yhat = 0 at Hp (eq. 160); dropped, and counted, when infeasible");
    s.Real("terminal_tolerance", &NmpcController::terminal_tol_, 1e-6).Bounds(0, 1e300);
    s.Integer("max_evaluations", &NmpcController::max_eval_, 100).Bounds(1, 1000000).Doc("SLSQP budget per solve");
    s.String("nonfinite_trial", &NmpcController::nonfinite_, "fail").Choices({"fail", "backtrack"})
        .Doc("a NaN at an SLSQP trial point: fail the solve (shifted plan), or reject the point");
    s.Boolean("check_jacobians", &NmpcController::check_jac_, true)
        .Doc("compare each analytic model Jacobian with differences once; finite differences if it fails");
    s.Boolean("offset_free", &NmpcController::offset_free_, false)
        .Doc("add d(k) = y(k) - yhat(k|k-1) (the models' a-priori one-step error) to the predictions over the "
             "horizon, so a model error does not become a steady offset (docs/nmpc.md, \"Offset-free prediction\")");
    s.Real("disturbance_filter", &NmpcController::d_filter_, 0.0).Bounds(0, 0.999999)
        .Doc("alpha of d(k) = alpha d(k-1) + (1 - alpha) (y(k) - yhat(k|k-1)); 0 = the raw error");
    s.RealVector("reference_rate", &NmpcController::ref_rate_, "outputs", 0.0).Bounds(0, 1e300)
        .Doc("per output: the tracked reference moves from the first measurement toward r by at most this much "
             "per sample (raw units; a rate-limited set point); 0 = off (docs/nmpc.md, \"Approaching the set point gradually\")");
    s.Real("reference_filter", &NmpcController::ref_alpha_, 0.0).Bounds(0, 0.999999)
        .Doc("alpha of the reference trajectory r'(k+i) = r(k+i) - alpha^i (r(k+i) - y(k)); 0 = off");
    s.Boolean("learn", &NmpcController::learn_, true)
        .Doc("feed each new (regressor, measured) sample to the models (online models adapt; all are recorded)");
    s.RealVector("excitation_amplitude", &NmpcController::exc_amp_, "inputs", 0.0).Bounds(0, 1e300)
        .Doc("a: a test signal a*v(k), v uniform in [-1, 1] held for excitation_hold samples, added to the planned "
             "inputs outside the optimisation for the first excitation_samples samples (u bounds kept, du bounds "
             "not); 0 = off");
    s.Integer("excitation_samples", &NmpcController::exc_n_, 0).Bounds(0, 1000000000).Doc("samples the excitation lasts");
    s.Integer("excitation_hold", &NmpcController::exc_hold_, 1).Bounds(1, 1000000000).Doc("samples each level is held");
    s.Integer("excitation_seed", &NmpcController::exc_seed_, 1).Bounds(0, 2000000000).Doc("seed of v (deterministic)");
    s.Real("dt", &NmpcController::dt_, 1.0).Bounds(1e-9, 1e9).Unit("s").Doc("sample period");
    s.SampleTime("dt");
    s.Integer("reference_size", &NmpcController::nr_, 1).Bounds(1, 100000).Structural()
        .Doc("size of input r: P x (tracked outputs, output_weight > 0): r(k+1), ..., r(k+P); the last is held "
             "to Hp (P = 1: r(k+1) held over the horizon)");
    s.Input("r", "reference_size").Doc("references of the tracked outputs, r(k+1) first");
    s.Input("y", "outputs").Doc("measured outputs y(k)");
    s.Output("u", "inputs").DependsOn({"r", "y"}).Doc("u(k)");
    s.Output("solves").DependsOn({"r", "y"}).Doc("solves so far");
    s.Output("failures").DependsOn({"r", "y"}).Doc("failed solves so far (shifted plan applied)");
    s.Output("evaluations").DependsOn({"r", "y"}).Doc("SLSQP objective evaluations of this sample's solve");
    s.Output("yhat", "outputs").DependsOn({"r", "y"})
        .Doc("the models' one-step prediction yhat(k+1|k) along the applied u(k) (Figs. 29, 34, 35); a "
             "non-finite one is held at the last finite value");
  }

  // Every refusal of the settings (Hu > Hp, decreasing weights, sizes) surfaces here, at validation.
  void DoConfigure() override {
    try {
      layout_obj_ = cicada::nmpc_plugin::ParseLayout(layout_, nu_, ny_);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("parameter 'layout': ") + e.what());
    }
    if (layout_obj_.models() != N)
      throw std::invalid_argument("parameter 'layout' has " + std::to_string(layout_obj_.models()) +
                                  " model(s); " + kName + " predicts with " + std::to_string(N) +
                                  (N == 1 ? " (use nmpc2 for two)" : ""));
    for (int i = 0; i < N; ++i) {
      const int in = i == 0 ? in0_ : in1_, out = i == 0 ? out0_ : out1_;
      try {
        layout_obj_.CheckModel(i, in, out);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("parameter '" + std::string(kSlots[i]) + "_inputs' / '" + kSlots[i] +
                                    "_outputs' does not fit the layout: " + e.what());
      }
    }
    tracked_.clear();
    for (int j = 0; j < ny_; ++j)
      if (w_[j] > 0) tracked_.push_back(j);
    if (tracked_.empty() || nr_ % static_cast<int>(tracked_.size()) != 0)
      throw std::invalid_argument("parameter 'reference_size' = " + std::to_string(nr_) +
                                  " is not a multiple of the " + std::to_string(tracked_.size()) +
                                  " output(s) output_weight tracks");
    Build();
  }

  void DoBindModels() override {
    adapters_.clear();
    for (int i = 0; i < N; ++i) adapters_.push_back(std::make_unique<HandleModel>(BoundModel(kSlots[i])));
    Build();
  }

  // Tunables (hp, hu, mu, rho) are set before init: the solver is rebuilt with them.
  void DoInit(double, double*) override {
    Build();
    started_ = false;
  }
  void DoReset() override { started_ = false; }

  // One solve per sample: the first output call at a sample time observes, learns and solves;
  // repeated calls at that time (and the update) reuse it.
  void DoOutput(double t, const double*, const double* in, double* out) override {
    if (!started_ || t != solved_t_) Sample(t, in, in + nr_);
    for (int i = 0; i < nu_; ++i) out[i] = u_[i];
    out[nu_] = static_cast<double>(nmpc_->counters().solves);
    out[nu_ + 1] = static_cast<double>(nmpc_->counters().failures);
    out[nu_ + 2] = evaluations_;
    for (int j = 0; j < ny_; ++j) out[nu_ + 3 + j] = yhat1_[j];
  }

  int nu_ = 1, ny_ = 1, nr_ = 1, in0_ = 1, out0_ = 1, in1_ = 1, out1_ = 1, hp_ = 10, hu_ = 8, max_eval_ = 100;
  int exc_n_ = 0, exc_hold_ = 1, exc_seed_ = 1;
  std::string layout_, mu_seq_, rho_seq_, nonfinite_;
  double mu_ = 1, rho_ = 1, terminal_tol_ = 1e-6, dt_ = 1, d_filter_ = 0, ref_alpha_ = 0;
  std::vector<double> du_min_, du_max_, u_min_, u_max_, u0_, w_, y_off_, y_range_, u_off_, u_range_, exc_amp_, ref_rate_;
  bool terminal_ = false, check_jac_ = true, learn_ = true, offset_free_ = false;

 private:
  num::NmpcSettings Settings() const {
    num::NmpcSettings st;
    st.hp = hp_, st.hu = hu_;
    st.mu = mu_seq_.empty() ? std::vector<double>{mu_} : Numbers(mu_seq_, "mu_sequence");
    st.rho = rho_seq_.empty() ? std::vector<double>{rho_} : Numbers(rho_seq_, "rho_sequence");
    st.output_weight = w_;
    st.du_min = Unbounded(du_min_), st.du_max = Unbounded(du_max_);
    st.u_min = Unbounded(u_min_), st.u_max = Unbounded(u_max_);
    for (int j = 0; j < ny_; ++j) st.output_scale.push_back({y_off_[j], y_range_[j]});
    for (int i = 0; i < nu_; ++i) st.input_scale.push_back({u_off_[i], u_range_[i]});
    st.terminal_constraint = terminal_, st.terminal_tolerance = terminal_tol_;
    st.max_evaluations = max_eval_;
    st.nonfinite_trial = nonfinite_ == "backtrack" ? num::NonFiniteTrial::Backtrack : num::NonFiniteTrial::FailSolve;
    st.check_jacobians = check_jac_;
    st.offset_free = offset_free_, st.disturbance_filter = d_filter_;
    st.reference_rate = ref_rate_, st.reference_filter = ref_alpha_;
    return st;
  }

  void Build() {
    nmpc_ = std::make_unique<num::Nmpc>(layout_obj_, Settings());
    if (adapters_.empty()) return;
    std::vector<num::PredictionModel*> models;
    for (auto& a : adapters_) models.push_back(a.get());
    nmpc_->SetModels(models);
  }

  void Sample(double t, const double* r, const double* y) {
    if (!started_) {
      nmpc_->Reset(y, u0_.data());  // the plant at rest at its first measurement
      u_.assign(nu_, 0.0);
      yhat1_.assign(y, y + ny_);
      excitation_.seed(static_cast<uint64_t>(exc_seed_));
      std::fill(level_.begin(), level_.end(), 0.0);
      samples_ = 0;
      ref_.assign(static_cast<size_t>(hp_) * ny_, 0.0);
    }
    nmpc_->Observe(y);
    if (learn_ && started_) Learn(y);
    const int nt = static_cast<int>(tracked_.size()), preview = nr_ / nt;
    for (int i = 0; i < hp_; ++i)
      for (int j = 0; j < nt; ++j) ref_[static_cast<size_t>(i) * ny_ + tracked_[j]] = r[std::min(i, preview - 1) * nt + j];
    evaluations_ = nmpc_->Solve(ref_.data(), u_.data()).evaluations;
    if (exc_n_ > 0 && samples_ <= exc_n_) Excite();
    ++samples_;
    // Row 1 of the applied plan's rollout. A non-finite value (a model that overflowed) would
    // stop the run as a divergence of this block's output, so the last finite one is held.
    const std::vector<double>& p = nmpc_->predictions();
    for (int j = 0; j < ny_; ++j)
      if (std::isfinite(p[j])) yhat1_[j] = p[j];
    started_ = true;
    solved_t_ = t;
  }

  // The test signal a v(k) on top of the plan's inputs, within the u bounds, recorded as applied
  // (docs/nmpc.md, "Excitation"). Solve moved from the applied u(k-1), which carries a v(k-1), so
  // the step adds a (v(k) - v(k-1)); at sample N the level returns to 0.
  void Excite() {
    const bool change = samples_ % exc_hold_ == 0 || samples_ == exc_n_;
    for (int i = 0; i < nu_; ++i) {
      const double before = level_[i];
      if (change)
        level_[i] = samples_ == exc_n_ ? 0.0 : 2.0 * static_cast<double>(excitation_() >> 11) * 0x1.0p-53 - 1.0;
      u_[i] = std::clamp(u_[i] + exc_amp_[i] * (level_[i] - before), std::max(u_min_[i], -1e300),
                         std::min(u_max_[i], 1e300));
    }
    nmpc_->ReplaceAppliedInput(u_.data());
  }

  // The sample just measured is the target of each model's regressor one step back.
  void Learn(const double* y) {
    for (int m = 0; m < N; ++m) {
      const num::ModelSlot& slot = layout_obj_.model(m);
      x_.resize(slot.regressor.size());
      target_.resize(slot.predicts.size());
      nmpc_->TargetRegressor(m, x_.data());
      for (size_t o = 0; o < slot.predicts.size(); ++o) target_[o] = y[slot.predicts[o]];
      BoundModel(kSlots[m]).Learn(x_.data(), target_.data());
    }
  }

  num::RegressorLayout layout_obj_;
  std::unique_ptr<num::Nmpc> nmpc_;
  std::vector<std::unique_ptr<HandleModel>> adapters_;
  std::vector<double> u_, ref_, x_, target_, yhat1_, level_ = std::vector<double>(100, 0.0);
  std::mt19937_64 excitation_;
  int samples_ = 0;
  std::vector<int> tracked_;
  double solved_t_ = 0, evaluations_ = 0;
  bool started_ = false;
};

CICADA_PLUGIN("nmpc", NmpcController<1>, NmpcController<2>)
