// A bouncing ball with events through the SDK (ABI 1.6), for the runtime's event handling:
// h' = v, v' = -g; one indicator z = h (a state event where the ball reaches the floor), where the
// ball bounces, v -> -e v and h -> 0 (a reinitialised state); below v_min it comes to rest. A time
// event at `kick_at` (< 0: none) adds `kick` to v. Outputs h, v and the number of bounces.
#include <cmath>

#include <cicada/plugin.hpp>

class Bouncer : public cicada::Plant {
 public:
  static constexpr const char* kName = "test_bouncer";
  static void Declare(cicada::Spec<Bouncer>& s) {
    s.Summary("bouncing ball with a state event and a time event (test block, ABI 1.6)");
    s.Real("h0", &Bouncer::h0_, 1.0).Bounds(0, 100);
    s.Real("g", &Bouncer::g_, 9.81).Bounds(0, 100);
    s.Real("e", &Bouncer::e_, 0.7).Bounds(0, 1);
    s.Real("v_min", &Bouncer::v_min_, 0.1).Bounds(0, 10);
    s.Real("kick_at", &Bouncer::kick_at_, -1.0).Bounds(-1, 1e6);
    s.Real("kick", &Bouncer::kick_, 0.0).Bounds(-100, 100);
    s.Output("h").DependsOn({});
    s.Output("v").DependsOn({});
    s.Output("bounces").DependsOn({});
    s.States(2);
    s.Integrator("cvode");
  }
  void DoInit(double, double* x0) override {
    x0[0] = h0_, x0[1] = 0.0;
    bounces_ = 0, resting_ = false, kicked_ = kick_at_ < 0;
  }
  void DoOutput(double, const double* x, const double*, double* y) override {
    y[0] = x[0], y[1] = x[1], y[2] = bounces_;
  }
  void DoDerivatives(double, const double* x, const double*, double* xdot) override {
    xdot[0] = resting_ ? 0.0 : x[1];
    xdot[1] = resting_ ? 0.0 : -g_;
  }
  int DoEventIndicatorCount() const { return 1; }
  void DoEventIndicators(double, const double* x, const double*, double* z) const { z[0] = x[0]; }
  bool DoEvent(double, double* x, const double*, int kind, const int32_t* roots) {
    bool changed = false;
    if ((kind & CICADA_EVENT_TIME) && !kicked_) {
      kicked_ = true, resting_ = false;
      x[1] += kick_;
      changed = true;
    }
    if ((kind & CICADA_EVENT_STATE) && roots[0] < 0 && x[1] < 0) {
      ++bounces_;
      x[0] = 0.0, x[1] = -e_ * x[1];
      if (x[1] < v_min_) x[1] = 0.0, resting_ = true;
      changed = true;
    }
    return changed;
  }
  double DoTimeEvent() const { return kicked_ ? HUGE_VAL : kick_at_; }

 private:
  double h0_ = 1, g_ = 9.81, e_ = 0.7, v_min_ = 0.1, kick_at_ = -1, kick_ = 0;
  int bounces_ = 0;
  bool resting_ = false, kicked_ = true;
};

CICADA_PLUGIN("test_bouncer", Bouncer)
