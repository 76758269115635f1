// Sinusoidal reference with its first two derivatives, for trackers that need feedforward:
//   r(t) = offset + amplitude sin(2 pi t / period + phase).
// The defaults give thesis eq. (177), r(k) = sin(k pi / 100), when sampled at 1 s.
#include <cmath>
#include <cstdint>
#include <cstring>

#include <cicada/plugin.hpp>

namespace {
constexpr double kPi = 3.14159265358979323846;
}

class Sine final : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "sine";

  static void Declare(cicada::Spec<Sine>& s) {
    s.Summary("Sine reference r = offset + amplitude sin(2 pi t/period + phase), with rd and rdd");
    s.Output("r").Doc("reference r(t)");
    s.Output("rd").Doc("first derivative dr/dt, in units of r per second");
    s.Output("rdd").Doc("second derivative d2r/dt2, in units of r per second squared");
    s.Real("amplitude", &Sine::amplitude_, 1.0)
        .Doc("peak deviation from the offset, in the units of r");
    s.Real("period", &Sine::period_, 200.0).Bounds(1e-9, 1e12).Unit("s").Doc("period (> 0)");
    s.Real("phase", &Sine::phase_, 0.0).Unit("rad").Doc("phase at t = 0");
    s.Real("offset", &Sine::offset_, 0.0).Doc("mean value, in the units of r");
    s.Integer("preview", &Sine::preview_, 1).Bounds(1, 100000).Structural()
        .Doc("size of output 'ahead': the reference that many steps ahead, for a predictive controller");
    s.Real("preview_step", &Sine::preview_step_, 1.0).Bounds(1e-12, 1e12).Unit("s").Doc("time between entries of 'ahead'");
    s.Output("ahead", "preview").Doc("r(t + i preview_step), i = 1..preview (an NMPC's r(k+1..k+Hp))");
    s.SampleTime(0.0);
  }

  void DoInit(double, double*) override {
    w_ = 2.0 * kPi / period_;
    held_ = false;
    keep_ = true;
  }

  [[gnu::always_inline]] void DoOutput(double t, const double*, const double*, double* out) override {
    const double angle = w_ * t + phase_;
    double sin_a, cos_a;
    if (held_ && Bits(angle) == held_bits_) {
      sin_a = held_sin_, cos_a = held_cos_;
    } else {
      keep_ = !held_;  // a miss: the times do not line up, stop keeping
      ::sincos(angle, &sin_a, &cos_a);  // glibc's sin and cos to the bit, in one call
    }
    const double a = amplitude_ * sin_a;
    out[0] = offset_ + a;
    out[1] = amplitude_ * w_ * cos_a;
    out[2] = -w_ * w_ * a;
    // ahead[0]'s angle is usually the next step's (preview_step = dt and exact times): its sine and
    // cosine are kept for that step, which then recalls them when its angle is the same to the
    // bit. So a run pays one sincos a step, as before 'ahead' existed, and every output is still
    // sin and cos of its own angle.
    const double next = w_ * (t + 1 * preview_step_) + phase_;
    if (keep_) {
      double sin_n, cos_n;
      ::sincos(next, &sin_n, &cos_n);
      held_sin_ = sin_n, held_cos_ = cos_n, held_bits_ = Bits(next), held_ = true;
      out[3] = offset_ + amplitude_ * sin_n;
    } else {
      held_ = false;
      out[3] = offset_ + amplitude_ * std::sin(next);
    }
    if (preview_ > 1) FurtherAhead(t, out + 3);
  }

 private:
  static uint64_t Bits(double x) {
    uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  }
  [[gnu::noinline]] void FurtherAhead(double t, double* ahead) const {
    for (int i = 2; i <= preview_; ++i) ahead[i - 1] = offset_ + amplitude_ * std::sin(w_ * (t + i * preview_step_) + phase_);
  }

  double amplitude_, period_, phase_, offset_, preview_step_;
  int preview_ = 1;
  double w_ = 0;  // angular frequency [rad/s], derived in DoInit
  // The sine and cosine kept for the next step's angle (its bits), while the times line up.
  double held_sin_ = 0, held_cos_ = 0;
  uint64_t held_bits_ = 0;
  bool held_ = false, keep_ = true;
};

CICADA_PLUGIN("sine", Sine)
