// Discrete PID controller in velocity form with a filtered derivative, thesis eq. (125) with the
// b2 typo fixed (ERRATA P1) and e = r - y (ERRATA P2); `direction` "reverse" takes e = y - r
// for a plant whose output falls as u rises (docs/pid-velocity-form.md, "Direction"). The arithmetic, including the anti-windup
// rule for the output limits, is cicada::numerics::PidVelocity (derived in
// docs/pid-velocity-form.md).
#include <cstdio>
#include <stdexcept>
#include <string>

#include <cicada/numerics/control/pid_velocity.hpp>
#include <cicada/plugin.hpp>

namespace {
std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
}  // namespace

class Pid : public cicada::Controller {
 public:
  static constexpr const char* kName = "pid";

  static void Declare(cicada::Spec<Pid>& s) {
    s.Summary(
        "Discrete PID, C(s) = kp + ki/s + kd n s/(s+n) by forward Euler, velocity form with "
        "output limits and anti-windup (thesis eq. (125))");
    s.Input("r").Doc("reference r(k)");
    s.Input("y").Doc("measurement y(k), in the units of r");
    s.Output("u")
        .DependsOn({"r", "y"})
        .Doc("control u(k) from e(k) = r(k) - y(k) (reverse: y(k) - r(k)), clamped to [u_min, u_max]");
    s.Real("kp", &Pid::kp_, 1.0)
        .Bounds(0, 1e3)
        .Tunable("pid")
        .Doc("proportional gain, in units of u per unit of e");
    s.Real("ki", &Pid::ki_, 0.0)
        .Bounds(0, 1e3)
        .Unit("1/s")
        .Tunable("pid")
        .Doc("integral gain, in units of u per unit of e, per second");
    s.Real("kd", &Pid::kd_, 0.0)
        .Bounds(0, 1e3)
        .Unit("s")
        .Tunable("pid")
        .Doc("derivative gain, in units of u per unit of e, times seconds");
    s.Real("n", &Pid::n_, 20.0)
        .Bounds(0, 1e4)
        .Unit("1/s")
        .Tunable("pid")
        .Doc("derivative filter coefficient, filter pole at s = -n; with kd > 0 needs n*dt < 2");
    s.Real("dt", &Pid::dt_, 0.01).Bounds(1e-6, 1e6).Unit("s").Doc("sample period");
    s.Real("u_min", &Pid::u_min_, -1e9)
        .Doc("lower output limit (large finite default: JSON has no infinity)");
    s.Real("u_max", &Pid::u_max_, 1e9)
        .Doc("upper output limit (large finite default: JSON has no infinity)");
    s.Real("u0", &Pid::u0_, 0.0)
        .Doc("initial output u(-1) = u(-2), the output at rest; within the limits");
    s.String("direction", &Pid::direction_, "direct")
        .Choices({"direct", "reverse"})
        .Doc("direct: e = r - y, for a plant whose y rises with u; reverse: e = y - r, for one whose y "
             "falls as u rises (the CSTR's cA against Tj); the gains stay non-negative either way");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override {
    if (!(u_min_ <= u_max_))
      throw std::invalid_argument("u_min = " + Num(u_min_) + " exceeds u_max = " + Num(u_max_));
    if (!(u0_ >= u_min_ && u0_ <= u_max_))
      throw std::invalid_argument("u0 = " + Num(u0_) + " is outside [u_min, u_max] = [" +
                                  Num(u_min_) + ", " + Num(u_max_) + "]");
    const cicada::numerics::PidGains gains{kp_, ki_, kd_, n_, dt_};
    // Tunable gains can land here: Discard marks this candidate infeasible (penalised as a
    // diverged run) instead of failing the whole tuning run.
    if (!cicada::numerics::PidDiscretisationIsStable(gains))
      throw cicada::Discard(
          "n*dt = " + Num(n_ * dt_) + " with kd > 0: forward Euler puts the derivative filter " +
          "pole at 1 - n*dt = " + Num(1.0 - n_ * dt_) + ", outside the unit circle; keep " +
          "n < 2/dt = " + Num(2.0 / dt_) + " (or shorten dt)");
    reverse_ = direction_ == "reverse";
    pid_ = cicada::numerics::PidVelocity(gains, u_min_, u_max_);
    pid_.Reset(u0_);
  }

  void DoReset() override { pid_.Reset(u0_); }

  // u(k) from e(k) and the committed history; the host may call this several times per sample.
  void DoOutput(double, const double*, const double* in, double* out) override {
    out[0] = pid_.Evaluate(Error(in)).saturated;
  }

  // At the sample hit, after DoOutput: commit e(k) and the applied u(k) to the history.
  void DoUpdate(double, const double* in) override { pid_.Step(Error(in)); }

 private:
  // e(k) from in = {r, y}: r - y, or y - r acting in reverse (the same subtraction, so a direct
  // PID's arithmetic is the one it always had).
  double Error(const double* in) const { return reverse_ ? in[1] - in[0] : in[0] - in[1]; }

  double kp_, ki_, kd_, n_, dt_, u_min_, u_max_, u0_;
  std::string direction_;
  bool reverse_ = false;
  cicada::numerics::PidVelocity pid_;
};

CICADA_PLUGIN("pid", Pid)
