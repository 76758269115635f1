// Nonlinear MPC over chained one-step prediction models, thesis section 6.3.2 (eqs. 159-166),
// solved by SQP (NLopt's SLSQP). docs/nmpc.md gives the formulation and the choices.
//
// At sample k, with the measured outputs y(k), y(k-1), ... and the applied inputs u(k-1), ...
// (SignalHistory), the decision is the move sequence du(k), ..., du(k+Hu-1) (du = 0 beyond Hu,
// eq. 160), and the cost is eq. (159) in scaled variables:
//   J = sum_{i=1}^{Hp} mu(i) sum_j w_j ((r_j(k+i) - yhat_j(k+i)) / range_yj)^2
//     + sum_{q=1}^{Hu} rho(q) sum_n (du_n(k+q-1) / range_un)^2
// subject to du_min <= du <= du_max, u_min <= u <= u_max and, optionally, the zero terminal
// constraint r(k+Hp) - yhat(k+Hp) = 0 on the tracked outputs (w_j > 0). yhat comes from rolling the
// models of a RegressorLayout over the horizon. The gradient is analytic: the sensitivities
// d yhat(k+i) / d du follow forward through the model Jacobians (finite differences of a model's
// Predict when it has none).
//
// Failures are counted, never thrown: a solve that fails, stops at the evaluation budget or meets
// a NaN from a model applies the previous plan shifted by one sample (the thesis' suboptimal
// sequence u_s(k+1) of eq. 171) and keeps it as the plan.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cicada/numerics/learning/prediction_model.hpp"
#include "cicada/numerics/learning/regressor_layout.hpp"
#include "cicada/numerics/learning/signal_history.hpp"

namespace cicada::numerics {

// scaled = (raw - offset) / range. The cost uses differences only (r - yhat and du), so offsets
// cancel there; they are kept so that a config can state a signal's box [offset, offset + range]
// as the RBF networks' input scaling does.
struct SignalScale {
  double offset = 0.0;
  double range = 1.0;  // > 0
};

enum class GradientMode {
  ModelJacobians,       // forward chain rule through the model Jacobians (the default)
  FiniteDifferenceCost  // forward differences of the whole cost in du (a baseline to compare with)
};

// What a non-finite prediction (or a failed model call) at an SLSQP trial point does.
enum class NonFiniteTrial {
  FailSolve,  // the solve stops: a counted model failure, the shifted plan is applied (issue 12)
  Backtrack   // the trial point is rejected (a huge cost, zero gradient) and SLSQP's line search
              // shortens its step; counted in nonfinite_evaluations. At the warm start, or at the
              // final point, a non-finite prediction still fails the solve.
};

struct NmpcSettings {
  int hp = 10;                  // prediction horizon Hp >= 1
  int hu = 8;                   // control horizon, 1 <= Hu <= Hp
  std::vector<double> mu{1.0};  // eq. (164): one value for every step, or Hp values, non-decreasing (165)
  std::vector<double> rho{1.0}; // one value, or Hu values, non-decreasing (166)
  std::vector<double> output_weight;  // w_j >= 0 per output (empty: all 1); w_j = 0: not tracked
  std::vector<double> du_min, du_max; // per input (empty: unbounded); du_min <= 0 <= du_max
  std::vector<double> u_min, u_max;   // per input (empty: unbounded)
  std::vector<SignalScale> output_scale, input_scale;  // per output / input (empty: identity)
  bool terminal_constraint = false;   // eq. (160), third line, at i = Hp
  double terminal_tolerance = 1e-6;   // on |r - yhat| / range at Hp, scaled units
  int max_evaluations = 100;          // SLSQP budget per solve (objective evaluations)
  double ftol_rel = 1e-10, xtol_rel = 1e-8, xtol_abs = 1e-10;  // SLSQP stops (xtol on scaled du)
  GradientMode gradient = GradientMode::ModelJacobians;
  NonFiniteTrial nonfinite_trial = NonFiniteTrial::FailSolve;
  // The first time each model's analytic Jacobian is used (after SetModels), it is compared with
  // finite differences (JacobianAgrees); one that disagrees is replaced by finite differences for
  // good, counted in jacobian_mismatches. Costs 2 inputs + 1 predictions per model, once.
  bool check_jacobians = true;
  // Offset-free prediction (docs/nmpc.md): at each Observe, d(k) = y(k) - yhat(k|k-1), the models'
  // a-priori one-step prediction of the sample just measured (before any model learns it), is
  // added to every model prediction over the horizon (so also to the predictions the chained
  // regressors carry), so a model error no longer becomes a steady offset. Off (eq. 159's
  // predictions, bit for bit) by default.
  bool offset_free = false;
  // d(k) = alpha d(k-1) + (1 - alpha) (y(k) - yhat(k|k-1)), alpha in [0, 1) (0: the raw error).
  double disturbance_filter = 0.0;
  // Reference shaping (docs/nmpc.md, "Approaching the set point gradually"), both off by default
  // (the given reference, bit for bit). reference_rate[j] > 0: the tracked reference of output j
  // moves from the first measured y_j at most that much per sample (raw units), a rate-limited
  // set point s(k), seen over the horizon as s(k-1) moved toward r(k+i) by at most i * rate.
  // reference_filter alpha in [0, 1): the standard MPC reference trajectory
  // r'(k+i) = r(k+i) - alpha^i (r(k+i) - y(k)), from the measured y(k).
  std::vector<double> reference_rate;  // per output (empty or 0: no limit)
  double reference_filter = 0.0;
};

enum class NmpcStatus {
  Converged,        // SLSQP met a tolerance; the plan is its solution
  TerminalRelaxed,  // the terminal constraint was infeasible; solved without it (docs/nmpc.md)
  ModelFailed,      // a model failed or gave a non-finite value: shifted plan kept
  NotConverged,     // the evaluation budget ran out: shifted plan kept
  SolverFailed      // SLSQP stopped with an error: shifted plan kept
};
const char* ToString(NmpcStatus s);

struct NmpcCounters {
  int64_t solves = 0;
  int64_t failures = 0;  // model_failures + not_converged + solver_failures
  int64_t model_failures = 0, not_converged = 0, solver_failures = 0;
  int64_t terminal_relaxations = 0;  // solves that dropped the terminal constraint (not failures)
  int64_t evaluations = 0;           // objective evaluations (each one rollout; SLSQP iterates)
  int64_t nonfinite_evaluations = 0; // trial points rejected under NonFiniteTrial::Backtrack
  int64_t jacobian_mismatches = 0;   // models whose analytic Jacobian failed the check
};

struct NmpcResult {
  NmpcStatus status = NmpcStatus::Converged;
  int evaluations = 0;
  double cost = 0;               // J of the applied plan (NaN after a model failure)
  double terminal_residual = 0;  // max_j |r_j - yhat_j| / range_j at Hp of the applied plan
  int solver_code = 0;           // NLopt's nlopt_result of the last SLSQP run (for logs)
};

class Nmpc {
 public:
  // Throws std::invalid_argument, naming the setting: Hu > Hp, weights that decrease (eqs.
  // 165-166) or are negative, sizes that do not match the layout, du bounds that exclude 0,
  // u_min > u_max, a range <= 0. The history starts at rest with y = 0, u = 0 (see Reset).
  Nmpc(RegressorLayout layout, NmpcSettings settings);
  ~Nmpc();
  Nmpc(Nmpc&&) noexcept;
  Nmpc& operator=(Nmpc&&) noexcept;

  // One model per layout slot, not owned, alive while the controller solves. Throws
  // std::invalid_argument when a model's sizes do not fit its slot (RegressorLayout::CheckModel).
  void SetModels(const std::vector<PredictionModel*>& models);
  // The plant at rest: every past output y0, every past input u0; the plan du = 0; counters kept.
  void Reset(const double* y0, const double* u0);

  // Sample k: record the measured y(k) (ny values). Then, for learning models, TargetRegressor(m)
  // is the regressor whose target is y(k); then Solve.
  void Observe(const double* y);
  void TargetRegressor(int m, double* x) const { history_.TargetRegressor(layout_, m, x); }
  // Optimises and writes u(k) (nu values), which is recorded as applied. reference: r(k+1), ...,
  // r(k+Hp), row-major Hp x ny (untracked outputs' entries are ignored). Never throws for a
  // failed solve; Solve and Cost before SetModels throw std::logic_error (a programming error).
  NmpcResult Solve(const double* reference, double* u);
  // Instead of Solve: record u(k) applied by someone else (an open-loop or manual phase). The
  // plan is cleared, so the next warm start is "no move".
  void RecordInput(const double* u);
  // After Solve: the plant got u instead of the u(k) Solve wrote (a test signal added outside the
  // optimisation, e.g. the plugin's excitation). The history records u; the plan is kept, so
  // the next warm start shifts it from the u actually applied.
  void ReplaceAppliedInput(const double* u);

  // J (eq. 159, scaled) of the raw move sequence du (Hu x nu, row-major) from the current
  // history, and its gradient in raw du units when grad is not null (always by the model
  // Jacobians). NaN when a model fails.
  double Cost(const double* reference, const double* du, double* grad);

  const std::vector<double>& plan() const { return plan_; }             // raw du, Hu x nu
  const std::vector<double>& predictions() const { return yhat_; }     // Hp x ny, of the last rollout (with d when offset_free)
  const std::vector<double>& disturbance() const { return d_; }        // d(k) per output (0 unless offset_free)
  // The reference the last solve tracked, Hp x ny: its shaped version (owned here), or the one given
  // to Solve when no shaping is set (valid while that is). Cost uses its reference as given.
  const double* tracked_reference() const { return reference_; }
  const NmpcCounters& counters() const { return counters_; }
  const RegressorLayout& layout() const { return layout_; }
  const NmpcSettings& settings() const { return settings_; }
  const SignalHistory& history() const { return history_; }
  // True when model m is differentiated by finite differences (it has no Jacobian, or its
  // Jacobian failed the check).
  bool finite_difference_jacobian(int m) const { return fd_jacobian_.at(m) != 0; }

 private:
  struct Source;
  struct Nlopt;
  void BuildSources();
  bool Rollout(const double* z, bool sensitivities);
  double CostOfRollout(const double* z, double* grad_z) const;
  double Objective(const double* z, double* grad_z);
  void Terminal(double* result, const double* z, double* grad);
  void InputBounds(double* result, const double* z, double* grad) const;
  double TerminalResidual() const;
  std::vector<double> ShiftedPlan() const;  // scaled, projected onto the bounds
  int RunSlsqp(bool with_terminal, std::vector<double>& z, double& cost, int& evaluations);
  static double ObjectiveThunk(unsigned n, const double* z, double* grad, void* self);
  static void TerminalThunk(unsigned m, double* r, unsigned n, const double* z, double* g, void* self);
  static void InputBoundsThunk(unsigned m, double* r, unsigned n, const double* z, double* g, void* self);

  RegressorLayout layout_;
  NmpcSettings settings_;
  SignalHistory history_;
  std::vector<PredictionModel*> models_;
  std::vector<char> fd_jacobian_;     // per model: no (trusted) analytic Jacobian
  std::vector<char> check_pending_;   // per model: its Jacobian is still to be checked
  int nu_, ny_, hp_, hu_, nz_;
  std::vector<double> mu_, rho_, w_, ry_, ru_;  // expanded weights, output weights, ranges
  std::vector<double> zlo_, zhi_;               // scaled du bounds
  std::vector<int> tracked_;
  std::vector<Source> sources_;                 // per step i, model m, entry e
  std::vector<int> source_begin_;               // index into sources_ of (i, m)
  const double* reference_ = nullptr;           // Hp x ny during a solve
  std::vector<double> plan_;                    // raw du, Hu x nu
  // Rollout state: predictions Hp x ny, sensitivities (Hp * ny) x nz, inputs u(k+q) Hu x nu.
  std::vector<double> yhat_, sens_, useq_, x_, dxdz_, y_, jac_;
  std::vector<double> z_cached_;
  std::vector<double> d_;  // output disturbance estimate d(k), ny (offset_free)
  void EstimateDisturbance(const double* y);
  // Reference shaping: rate_ per output (0: none), s(k-1) per output, shaped Hp x ny.
  std::vector<double> rate_, rate_state_, shaped_;
  bool rate_started_ = false;
  const double* ShapeReference(const double* reference);
  bool cache_valid_ = false, cache_has_sens_ = false, model_failed_ = false;
  int run_evaluations_ = 0;  // objective evaluations in the current SLSQP run
  bool RejectTrial();        // a non-finite trial point: true = backtrack, false = stop the solve
  struct Bound { int q, n; double sign, limit; };  // sign * u_n(k+q) <= sign * limit
  std::vector<Bound> u_bounds_;
  std::unique_ptr<Nlopt> nlopt_;
  NmpcCounters counters_;
};

}  // namespace cicada::numerics
