// RK4 with events (ABI 1.6): the same fixed substeps, cut at time events and at state events.
// A state event is a sign change of an indicator between the ends of a step (from > 0 to <= 0 or
// from < 0 to >= 0). It is located by bisection on the length of an RK4 step from the step's
// start: each trial is a whole RK4 step of that length, so the state at the located time is the
// RK4 solution there (local error O(h^5)), and the time is bracketed to a relative width of
// kLocateWidth (far below RK4's own error at any step that resolves the dynamics). The event is
// handled at the bracket's far end, where the indicator has already changed sign, as FMI asks.
// The substep then goes on from the event to its end, so the grid of major steps is kept.
// A restart at new held inputs compares the indicators under them with those at the end of the
// last Advance (under the old inputs): a sign change there is a state event at the restart time,
// handled before integrating on (FMI: after setting inputs, evaluate the indicators and enter
// event mode if one changed sign).
#include <algorithm>
#include <cmath>
#include <string>

#include "cicada/block.h"
#include "simulation/indicator_crossing.hpp"
#include "simulation/integrators.hpp"
#include "simulation/rk4_integrator.hpp"

namespace cicada::runtime {

namespace {

constexpr double kLocateWidth = 1e-13;  // bisection stops at this width, relative to max(1, |t|)
constexpr int kMaxBisections = 200;

class Rk4EventIntegrator : public Rk4Integrator {
 public:
  Rk4EventIntegrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o, double major_step)
      : Rk4Integrator(n, rhs, ctx, o, major_step), ev_(*o.events), z_(ev_.n_indicators), z_new_(ev_.n_indicators),
        z_try_(ev_.n_indicators), z_held_(ev_.n_indicators), roots_(ev_.n_indicators), x_new_(n), x_try_(n), max_pieces_(o.max_internal_steps) {}

  void Start(double t0, const double* x0) override {
    Rk4Integrator::Start(t0, x0);
    start_failed_ = ev_.next_time(ev_.ctx, &next_time_) < 0 || Indicators(t0, x_.data(), z_.data()) < 0;
  }

  // z_ holds the indicators at the end of the last Advance, under the inputs held then.
  void Restart(double t0, const double* x0) override {
    std::swap(z_held_, z_);
    Start(t0, x0);
    if (start_failed_ || !Crossings(z_held_, z_, roots_)) return;
    bool changed = false;
    start_failed_ = ev_.event(ev_.ctx, t0, x_.data(), CICADA_EVENT_STATE, roots_.data(), &changed) < 0 ||
                    ev_.next_time(ev_.ctx, &next_time_) < 0 || Indicators(t0, x_.data(), z_.data()) < 0;
  }

  int Advance(double t1, double* x) override {
    if (start_failed_) return -1;
    const double t_start = t_, h = (t1 - t_) / substeps_;
    for (long s = 0; s < substeps_; ++s) {
      const double end = s + 1 == substeps_ ? t1 : t_start + (s + 1) * h;
      for (long pieces = 0; t_ < end; ++pieces) {
        if (next_time_ < t_) return PastTimeEvent();
        if (pieces > max_pieces_) return TooManyEvents();
        if (Piece(std::min(end, next_time_)) < 0) return -1;
      }
    }
    for (int i = 0; i < n_; ++i) x[i] = x_[i];
    return 0;
  }

 private:
  int Indicators(double t, const double* x, double* z) {
    if (ev_.n_indicators == 0) return 0;
    const int r = ev_.indicators(ev_.ctx, t, x, z);
    if (r < 0) message_ = "the event indicators failed";
    return r;
  }

  // One step from t_ to `to` (a substep's end or a time event), cut short at a state event.
  int Piece(double to) {
    if (Step(t_, to - t_, x_.data(), x_new_.data()) || Indicators(to, x_new_.data(), z_new_.data()) < 0) return -1;
    double reached = to;
    int kind = to == next_time_ ? CICADA_EVENT_TIME : 0;
    if (AnyCrossed(z_new_)) {
      if (Locate(to, &reached) < 0) return -1;
      kind = CICADA_EVENT_STATE;  // the time event, if any, is after the located root
    }
    t_ = reached;
    std::copy(x_new_.begin(), x_new_.end(), x_.begin());
    Crossings(z_, z_new_, roots_);  // the step's roots and their directions
    bool enter = false;
    if (ev_.step_hooks && ev_.completed_step(ev_.ctx, t_, x_.data(), &enter) < 0) return -1;
    if (enter) kind |= CICADA_EVENT_STEP;
    if (kind == 0) {
      std::swap(z_, z_new_);
      return 0;
    }
    bool changed = false;
    if (ev_.event(ev_.ctx, t_, x_.data(), kind, roots_.data(), &changed) < 0 ||
        ev_.next_time(ev_.ctx, &next_time_) < 0)
      return -1;
    return Indicators(t_, x_.data(), z_.data());  // after the event: its new signs are the reference
  }

  bool AnyCrossed(const std::vector<double>& z) const {
    for (int i = 0; i < ev_.n_indicators; ++i)
      if (Crossed(z_[i], z[i])) return true;
    return false;
  }

  // Bisection on the step length in (0, to - t_]: x_new_ / z_new_ end at the shortest length
  // found where an indicator has crossed, *reached at t_ plus that length.
  int Locate(double to, double* reached) {
    const double h = to - t_;
    double lo = 0, hi = h;
    const double width = kLocateWidth * std::max(1.0, std::fabs(t_));
    for (int k = 0; k < kMaxBisections && hi - lo > width; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (Step(t_, mid, x_.data(), x_try_.data()) || Indicators(t_ + mid, x_try_.data(), z_try_.data()) < 0) return -1;
      if (AnyCrossed(z_try_)) {
        hi = mid;
        std::swap(x_new_, x_try_), std::swap(z_new_, z_try_);
      } else {
        lo = mid;
      }
    }
    *reached = hi == h ? to : t_ + hi;
    return 0;
  }

  int TooManyEvents() {
    message_ = "more than " + std::to_string(max_pieces_) + " events in one RK4 substep (at t = " + std::to_string(t_) +
               "): events that follow each other without end?";
    return -1;
  }

  int PastTimeEvent() {
    message_ = "a block asked for a time event at t = " + std::to_string(next_time_) + ", before the current time " +
               std::to_string(t_);
    return -1;
  }

  const EventHooks& ev_;
  std::vector<double> z_, z_new_, z_try_;  // the indicators at t_, at a step's end, at a trial
  std::vector<double> z_held_;  // at a restart: those at the end of the last Advance
  std::vector<int> roots_;
  std::vector<double> x_new_, x_try_;
  long max_pieces_;  // pieces of one substep (max_internal_steps): a guard against endless events
  double next_time_ = HUGE_VAL;
  bool start_failed_ = false;
};

}  // namespace

std::unique_ptr<Integrator> MakeRk4WithEvents(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o,
                                              double major_step) {
  return std::make_unique<Rk4EventIntegrator>(n, rhs, ctx, o, major_step);
}

}  // namespace cicada::runtime
