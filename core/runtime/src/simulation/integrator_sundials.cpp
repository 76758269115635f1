// SUNDIALS integrators: CVODE with BDF and a direct solver for stiff plants (CSTR, BSM1): dense
// LU, or KLU with a coloured difference-quotient Jacobian when the graph's sparsity pattern is
// known; ARKODE's ERKStep (explicit adaptive RK) for non-stiff ones (the quadrotor).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "cicada/block.h"
#include "simulation/indicator_crossing.hpp"
#include "simulation/integrators.hpp"
#include "simulation/sundials_fast_ops.hpp"

namespace cicada::runtime {

namespace {

struct Rhs {
  RhsFn fn;
  void* ctx;
  void* owner;  // the integrator: CVODE's one user pointer is the Rhs, the Jacobian needs more
  const EventHooks* events;  // null without events
};

int SundialsRhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* r = static_cast<Rhs*>(user);
  return r->fn(r->ctx, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

// The graph's event indicators as SUNDIALS's root functions (ABI 1.6).
int SundialsRoots(realtype t, N_Vector y, realtype* g, void* user) {
  auto* r = static_cast<Rhs*>(user);
  return r->events->indicators(r->events->ctx, t, N_VGetArrayPointer(y), g);
}

// SUNDIALS prints errors by default; keep the message for the outcome instead.
void KeepMessage(int, const char* module, const char* function, char* msg, void* user) {
  auto* s = static_cast<std::string*>(user);
  *s = std::string(module) + "/" + function + ": " + msg;
}

class SundialsBase : public Integrator {
 public:
  SundialsBase(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o)
      : n_(n), rhs_{rhs, ctx, this, o.events}, o_(o) {
    SUNContext_Create(nullptr, &sunctx_);
    y_ = N_VNew_Serial(n, sunctx_);
    UseFastVectorOps(y_);  // the vectors CVODE and ARKODE clone from it too
  }
  ~SundialsBase() override {
    if (y_) N_VDestroy(y_);
    if (sunctx_) SUNContext_Free(&sunctx_);
  }
  const std::string& message() const override { return message_; }

 protected:
  // What one solver call towards a stop time ended with.
  enum Reached { kFailed = -1, kStep, kStop, kRoot };
  virtual Reached SolveTo(double stop, bool one_step, double* tret) = 0;
  virtual void RootInfo(int* roots) = 0;
  virtual void ReInitAt(double t, const double* x) = 0;  // the state changed at an event

  // After (re)initialisation: the first time event, the root buffers.
  void StartEvents() {
    roots_.assign(rhs_.events->n_indicators, 0);
    event_x_.assign(n_, 0.0);
    held_known_ = false;
    event_failed_ = rhs_.events->next_time(rhs_.events->ctx, &next_time_) < 0;
  }

  // A restart at new held inputs (ABI 1.6): the indicators under them against those at the end of
  // the last Advance, under the old inputs. A sign change is a state event at t0, handled before
  // integrating on, as FMI asks of an importer that sets inputs (evaluate the indicators, enter
  // event mode if one changed sign): root finding alone compares points under the same inputs
  // and never sees it. x: the state, which the event may reinitialise. False: a hook failed.
  bool InputEvent(double t0, double* x) {
    const EventHooks& ev = *rhs_.events;
    if (ev.n_indicators == 0 || !held_known_) return true;
    z_now_.resize(ev.n_indicators);
    if (ev.indicators(ev.ctx, t0, x, z_now_.data()) < 0) return false;
    if (!Crossings(z_held_, z_now_, roots_)) return true;
    bool changed = false;
    return ev.event(ev.ctx, t0, x, CICADA_EVENT_STATE, roots_.data(), &changed) >= 0;
  }

  // Restart through InputEvent, then start(t0, state) as a first start would; a failed hook is
  // reported by the next Advance.
  template <class StartFn>
  void RestartWithEvents(double t0, const double* x0, StartFn start) {
    restart_x_.assign(x0, x0 + n_);
    const bool ok = InputEvent(t0, restart_x_.data());
    start(t0, restart_x_.data());
    event_failed_ = event_failed_ || !ok;
  }

  // Advance with events (ABI 1.6): integrate to the earlier of t1 and the next time event, with
  // the indicators as root functions (one internal step at a time when a block wants
  // completed_step); at a root, a time event or a step event call the graph's handler and, if it
  // changed the state, re-initialise there. An event at t1 itself is handled before returning.
  int AdvanceWithEvents(double t1, double* x) {
    const EventHooks& ev = *rhs_.events;
    if (event_failed_) return -1;
    long calls = 0;  // in one-step mode CVODE's own step limit counts one call at a time
    for (double t = -HUGE_VAL; t < t1;) {
      if (++calls > o_.max_internal_steps) return TooManyEvents(t);
      const double stop = std::min(t1, next_time_);
      const Reached r = SolveTo(stop, ev.step_hooks, &t);
      if (r == kFailed) return -1;
      int kind = 0;
      std::fill(roots_.begin(), roots_.end(), 0);
      if (r == kRoot) RootInfo(roots_.data()), kind |= CICADA_EVENT_STATE;
      if (r == kStop && stop == next_time_) kind |= CICADA_EVENT_TIME;
      double* y = N_VGetArrayPointer(y_);
      bool enter = false;
      if (ev.step_hooks && r != kRoot && ev.completed_step(ev.ctx, t, y, &enter) < 0) return -1;
      if (enter) kind |= CICADA_EVENT_STEP;
      if (kind == 0) continue;
      std::copy(y, y + n_, event_x_.begin());
      bool changed = false;
      if (ev.event(ev.ctx, t, event_x_.data(), kind, roots_.data(), &changed) < 0) return -1;
      if (changed) ReInitAt(t, event_x_.data());
      if (ev.next_time(ev.ctx, &next_time_) < 0) return -1;
    }
    std::memcpy(x, N_VGetArrayPointer(y_), sizeof(double) * n_);
    // The reference of a restart's InputEvent: the indicators at t1 under the inputs held so far.
    held_known_ = false;
    if (ev.n_indicators > 0) {
      z_held_.resize(ev.n_indicators);
      if (ev.indicators(ev.ctx, t1, x, z_held_.data()) < 0) return -1;
      held_known_ = true;
    }
    return 0;
  }

  int TooManyEvents(double t) {
    message_ = "more than " + std::to_string(o_.max_internal_steps) + " integrator steps and events in one major step "
               "(from t = " + std::to_string(t) + "): events that follow each other without end?";
    return -1;
  }

  int n_;
  Rhs rhs_;
  IntegratorOptions o_;
  SUNContext sunctx_ = nullptr;
  N_Vector y_ = nullptr;
  std::string message_;
  bool started_ = false;
  std::vector<int> roots_;       // the last root return's directions, per indicator
  std::vector<double> event_x_;  // the state an event handler may reinitialise
  double next_time_ = HUGE_VAL;  // the graph's next time event
  bool event_failed_ = false;    // next_time failed at Start: the next Advance reports it
  std::vector<double> z_held_, z_now_;  // indicators at the last Advance's end; at a restart
  bool held_known_ = false;             // z_held_ is from this run's last Advance
  std::vector<double> restart_x_;       // the state at a restart, which an input event may change
};

class CvodeIntegrator : public SundialsBase {
 public:
  CvodeIntegrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o) : SundialsBase(n, rhs, ctx, o) {
    mem_ = CVodeCreate(CV_BDF, sunctx_);
    if (o.jacobian_col_ptr.empty()) {
      A_ = SUNDenseMatrix(n, n, sunctx_);
      ls_ = SUNLinSol_Dense(y_, A_, sunctx_);
    } else {
      A_ = SUNSparseMatrix(n, n, (sunindextype)o.jacobian_rows.size(), CSC_MAT, sunctx_);
      UseFastSparseOps(A_);
      ls_ = SUNLinSol_KLU(y_, A_, sunctx_);
      ColourColumns();
    }
  }
  ~CvodeIntegrator() override {
    CVodeFree(&mem_);
    SUNLinSolFree(ls_);
    SUNMatDestroy(A_);
  }
  void Start(double t0, const double* x0) override {
    std::memcpy(N_VGetArrayPointer(y_), x0, sizeof(double) * n_);
    jacobian_rhs_ = 0;  // CVODE's counters restart too
    carried_run_ = false;
    if (!started_) {
      CVodeInit(mem_, SundialsRhs, t0, y_);
      CVodeSetUserData(mem_, &rhs_);
      CVodeSStolerances(mem_, o_.rtol, o_.atol);
      CVodeSetLinearSolver(mem_, ls_, A_);
      if (!o_.jacobian_col_ptr.empty()) CVodeSetJacFn(mem_, &CvodeIntegrator::ColouredJacobian);
      CVodeSetMaxNumSteps(mem_, o_.max_internal_steps);
      CVodeSetErrHandlerFn(mem_, KeepMessage, &message_);
      if (o_.max_step > 0) CVodeSetMaxStep(mem_, o_.max_step);
      if (o_.max_order > 0) CVodeSetMaxOrd(mem_, o_.max_order);
      if (o_.events && o_.events->n_indicators > 0) CVodeRootInit(mem_, o_.events->n_indicators, SundialsRoots);
      started_ = true;
    } else {
      CVodeReInit(mem_, t0, y_);
    }
    if (o_.events) StartEvents();
  }
  void Restart(double t0, const double* x0) override {
    carried_ = statistics();  // CVodeReInit zeroes CVODE's counters; the run's go on
    if (o_.events) RestartWithEvents(t0, x0, [this](double t, const double* x) { Start(t, x); });
    else Start(t0, x0);
    carried_run_ = true;
  }
  IntegratorStatistics statistics() const override {
    IntegratorStatistics s = Segment();
    if (!carried_run_) return s;
    s.steps += carried_.steps, s.rhs += carried_.rhs, s.jacobians += carried_.jacobians, s.setups += carried_.setups;
    s.newton_iterations += carried_.newton_iterations, s.convergence_failures += carried_.convergence_failures;
    s.error_test_failures += carried_.error_test_failures;
    return s;
  }
  // CVODE's counters since its last (re)initialisation.
  IntegratorStatistics Segment() const {
    IntegratorStatistics s;
    long v = 0;
    CVodeGetNumSteps(mem_, &s.steps);
    CVodeGetNumRhsEvals(mem_, &s.rhs);
    CVodeGetNumLinRhsEvals(mem_, &v);
    s.rhs += v + jacobian_rhs_;
    CVodeGetNumJacEvals(mem_, &s.jacobians);
    CVodeGetNumLinSolvSetups(mem_, &s.setups);
    CVodeGetNumNonlinSolvIters(mem_, &s.newton_iterations);
    CVodeGetNumNonlinSolvConvFails(mem_, &s.convergence_failures);
    CVodeGetNumErrTestFails(mem_, &s.error_test_failures);
    return s;
  }
  int Advance(double t1, double* x) override {
    if (rhs_.events) return AdvanceWithEvents(t1, x);
    realtype tret = 0;
    CVodeSetStopTime(mem_, t1);
    int flag = CVode(mem_, t1, y_, &tret, CV_NORMAL);
    if (flag < 0) {
      if (message_.empty()) message_ = std::string("CVODE failed: ") + CVodeGetReturnFlagName(flag);
      return -1;
    }
    std::memcpy(x, N_VGetArrayPointer(y_), sizeof(double) * n_);
    return 0;
  }

 protected:
  Reached SolveTo(double stop, bool one_step, double* tret) override {
    CVodeSetStopTime(mem_, stop);
    const int flag = CVode(mem_, stop, y_, tret, one_step ? CV_ONE_STEP : CV_NORMAL);
    if (flag < 0) {
      if (message_.empty()) message_ = std::string("CVODE failed: ") + CVodeGetReturnFlagName(flag);
      return kFailed;
    }
    if (flag == CV_ROOT_RETURN) return kRoot;
    return *tret >= stop ? kStop : kStep;
  }
  void RootInfo(int* roots) override { CVodeGetRootInfo(mem_, roots); }
  void ReInitAt(double t, const double* x) override {
    carried_ = statistics();  // as Restart: the run's counters go on
    std::memcpy(N_VGetArrayPointer(y_), x, sizeof(double) * n_);
    CVodeReInit(mem_, t, y_);
    carried_run_ = true;
  }

 private:
  // Greedy colouring of the columns: a column joins the first colour none of whose columns shares
  // a row with it, so that one RHS evaluation per colour gives all of that colour's columns.
  void ColourColumns() {
    const std::vector<int>& cp = o_.jacobian_col_ptr;
    const std::vector<int>& rows = o_.jacobian_rows;
    std::vector<std::vector<bool>> used;  // used[c][row]: a column of colour c has that row
    colour_.assign(n_, -1);
    for (int j = 0; j < n_; ++j) {
      int c = 0;
      for (;; ++c) {
        if (c == (int)used.size()) used.emplace_back(n_, false);
        bool clash = false;
        for (int k = cp[j]; k < cp[j + 1] && !clash; ++k) clash = used[c][rows[k]];
        if (!clash) break;
      }
      for (int k = cp[j]; k < cp[j + 1]; ++k) used[c][rows[k]] = true;
      colour_[j] = c;
    }
    colours_ = (int)used.size();
    f1_.assign(n_, 0.0);
    h_.assign(n_, 0.0);
    keep_.assign(n_, 0.0);
  }

  // J by difference quotients, one RHS per colour, with CVODE's increments
  // sqrt(unit roundoff) max(|y_j|, 1/w_j) (w: the error weights).
  static int ColouredJacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector ewt,
                              N_Vector, N_Vector) {
    auto* self = static_cast<CvodeIntegrator*>(static_cast<SundialsBase*>(static_cast<Rhs*>(user)->owner));
    const std::vector<int>& cp = self->o_.jacobian_col_ptr;
    const std::vector<int>& rows = self->o_.jacobian_rows;
    const int n = self->n_;
    std::copy(cp.begin(), cp.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(rows.begin(), rows.end(), SUNSparseMatrix_IndexValues(J));
    realtype* data = SUNSparseMatrix_Data(J);
    realtype* x = N_VGetArrayPointer(y);
    const realtype* f0 = N_VGetArrayPointer(fy);
    CVodeGetErrWeights(self->mem_, ewt);
    const realtype* w = N_VGetArrayPointer(ewt);
    const double srur = std::sqrt(UNIT_ROUNDOFF);
    for (int c = 0; c < self->colours_; ++c) {
      for (int j = 0; j < n; ++j)
        if (self->colour_[j] == c) {
          self->keep_[j] = x[j];
          x[j] += srur * std::max(std::abs(x[j]), 1.0 / w[j]);
          self->h_[j] = x[j] - self->keep_[j];
        }
      const int r = self->rhs_.fn(self->rhs_.ctx, t, x, self->f1_.data());
      ++self->jacobian_rhs_;
      for (int j = 0; j < n; ++j)
        if (self->colour_[j] == c) x[j] = self->keep_[j];
      if (r != 0) return r;
      for (int j = 0; j < n; ++j)
        if (self->colour_[j] == c)
          for (int k = cp[j]; k < cp[j + 1]; ++k) data[k] = (self->f1_[rows[k]] - f0[rows[k]]) / self->h_[j];
    }
    return 0;
  }

  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  std::vector<int> colour_;
  int colours_ = 0;
  std::vector<double> f1_, h_, keep_;
  long jacobian_rhs_ = 0;  // RHS calls of ColouredJacobian, which CVODE does not count
  IntegratorStatistics carried_;  // the run's counters before its last restart
  bool carried_run_ = false;       // a restart happened in this run
};

class ArkodeIntegrator : public SundialsBase {
 public:
  using SundialsBase::SundialsBase;
  ~ArkodeIntegrator() override {
    if (mem_) ERKStepFree(&mem_);
  }
  void Start(double t0, const double* x0) override {
    std::memcpy(N_VGetArrayPointer(y_), x0, sizeof(double) * n_);
    if (!started_) {
      mem_ = ERKStepCreate(SundialsRhs, t0, y_, sunctx_);
      ERKStepSetUserData(mem_, &rhs_);
      ERKStepSStolerances(mem_, o_.rtol, o_.atol);
      ERKStepSetMaxNumSteps(mem_, o_.max_internal_steps);
      ERKStepSetErrHandlerFn(mem_, KeepMessage, &message_);
      if (o_.max_step > 0) ERKStepSetMaxStep(mem_, o_.max_step);
      if (o_.events && o_.events->n_indicators > 0) ERKStepRootInit(mem_, o_.events->n_indicators, SundialsRoots);
      started_ = true;
    } else {
      ERKStepReInit(mem_, SundialsRhs, t0, y_);
    }
    if (o_.events) StartEvents();
  }
  void Restart(double t0, const double* x0) override {
    if (o_.events) RestartWithEvents(t0, x0, [this](double t, const double* x) { Start(t, x); });
    else Start(t0, x0);
  }
  int Advance(double t1, double* x) override {
    if (rhs_.events) return AdvanceWithEvents(t1, x);
    realtype tret = 0;
    ERKStepSetStopTime(mem_, t1);
    int flag = ERKStepEvolve(mem_, t1, y_, &tret, ARK_NORMAL);
    if (flag < 0) {
      if (message_.empty()) message_ = std::string("ARKODE failed: ") + ERKStepGetReturnFlagName(flag);
      return -1;
    }
    std::memcpy(x, N_VGetArrayPointer(y_), sizeof(double) * n_);
    return 0;
  }

 protected:
  Reached SolveTo(double stop, bool one_step, double* tret) override {
    ERKStepSetStopTime(mem_, stop);
    const int flag = ERKStepEvolve(mem_, stop, y_, tret, one_step ? ARK_ONE_STEP : ARK_NORMAL);
    if (flag < 0) {
      if (message_.empty()) message_ = std::string("ARKODE failed: ") + ERKStepGetReturnFlagName(flag);
      return kFailed;
    }
    if (flag == ARK_ROOT_RETURN) return kRoot;
    return *tret >= stop ? kStop : kStep;
  }
  void RootInfo(int* roots) override { ERKStepGetRootInfo(mem_, roots); }
  // ERKStepReInit re-runs root finding's start from t, as CVodeReInit does.
  void ReInitAt(double t, const double* x) override {
    std::memcpy(N_VGetArrayPointer(y_), x, sizeof(double) * n_);
    ERKStepReInit(mem_, SundialsRhs, t, y_);
  }

 private:
  void* mem_ = nullptr;
};

}  // namespace

std::unique_ptr<Integrator> MakeCvode(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o) {
  return std::make_unique<CvodeIntegrator>(n, rhs, ctx, o);
}
std::unique_ptr<Integrator> MakeArkode(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o) {
  return std::make_unique<ArkodeIntegrator>(n, rhs, ctx, o);
}

}  // namespace cicada::runtime
