#include "cicada/numerics/control/pid_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cicada::numerics {

PidVelocityCoefficients PidVelocityCoefficients::FromGains(const PidGains& g) {
  const double kp = g.kp, ki = g.ki, kd = g.kd, n = g.n, dt = g.dt;
  PidVelocityCoefficients c;
  c.b0 = kp + kd * n;
  c.b1 = kp * n * dt + ki * dt - 2.0 * kd * n - 2.0 * kp;
  c.b2 =
      kp - kp * n * dt - ki * dt + ki * n * dt * dt + kd * n;  // ERRATA P1: "+ kd n", not "* kd n"
  c.a1 = n * dt - 2.0;
  c.a2 = 1.0 - n * dt;
  return c;
}

bool HasDerivativeFilter(const PidGains& g) { return g.kd * g.n != 0.0; }

double DerivativeFilterPole(const PidGains& g) { return 1.0 - g.n * g.dt; }

bool PidDiscretisationIsStable(const PidGains& g) {
  if (!HasDerivativeFilter(g)) return true;
  const double ndt = g.n * g.dt;
  return ndt > 0.0 && ndt < 2.0;
}

PidVelocity::PidVelocity(const PidGains& gains, double u_min, double u_max)
    : gains_(gains), u_min_(u_min), u_max_(u_max) {
  if (!(gains.dt > 0.0) || !std::isfinite(gains.dt))
    throw std::invalid_argument("PID sample period dt = " + std::to_string(gains.dt) +
                                " must be finite and > 0");
  if (!std::isfinite(gains.kp) || !std::isfinite(gains.ki) || !std::isfinite(gains.kd) ||
      !std::isfinite(gains.n))
    throw std::invalid_argument("PID gains kp, ki, kd and n must be finite");
  if (!(u_min <= u_max))
    throw std::invalid_argument("PID output limits: u_min = " + std::to_string(u_min) +
                                " exceeds u_max = " + std::to_string(u_max));
  PidGains used = gains;
  if (!HasDerivativeFilter(gains)) {
    // No derivative term: any n gives the same controller, and n = 1/dt puts the (cancelled)
    // filter pole at z = 0, so no hidden mode can grow or drift.
    used.kd = 0.0;
    used.n = 1.0 / gains.dt;
  }
  c_ = PidVelocityCoefficients::FromGains(used);
  Reset(0.0);
}

void PidVelocity::Reset(double u0) { s_ = PidVelocityState{0.0, 0.0, u0, 0.0}; }

double PidVelocity::Increment(double e) const {
  // Eq. (125) minus u(k-1), using -a1 - a2 = 1.
  return c_.a2 * s_.du1 + c_.b0 * e + c_.b1 * s_.e1 + c_.b2 * s_.e2;
}

PidVelocityOutput PidVelocity::Clamp(double v) const {
  // std::min/max keep a NaN, so a non-finite error stays visible to the host.
  return {v, std::min(std::max(v, u_min_), u_max_)};
}

PidVelocityOutput PidVelocity::Evaluate(double e) const { return Clamp(s_.u1 + Increment(e)); }

PidVelocityOutput PidVelocity::Step(double e) {
  const double du = Increment(e);
  const PidVelocityOutput out = Clamp(s_.u1 + du);
  s_.e2 = s_.e1;
  s_.e1 = e;
  s_.u1 = out.saturated;  // anti-windup: continue from what was applied ...
  s_.du1 = du;            // ... with the filter's memory of the unclamped increment
  return out;
}

}  // namespace cicada::numerics
