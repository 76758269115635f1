// Discrete PID in velocity form with a filtered derivative: the continuous controller
//   C(s) = kp + ki/s + kd*n*s/(s + n)
// discretised by forward Euler, s = (z - 1)/dt, which gives the recursion of thesis eq. (125)
// (with the b2 typo fixed, ERRATA P1):
//   u(k) = b0 e(k) + b1 e(k-1) + b2 e(k-2) - a1 u(k-1) - a2 u(k-2).
// The derivation, the coefficient table and the anti-windup rule are in docs/pid-velocity-form.md.
#pragma once

#include <limits>

namespace cicada::numerics {

// The continuous PID and the sample period it is discretised with.
struct PidGains {
  double kp = 0.0;  // proportional gain
  double ki = 0.0;  // integral gain [1/s]
  double kd = 0.0;  // derivative gain [s]
  double n = 0.0;   // derivative filter coefficient (filter pole at s = -n) [1/s]
  double dt = 1.0;  // sample period [s], > 0
};

// Coefficients of eq. (125) for the given gains, b2 as in ERRATA P1. The a's carry the sign
// convention u(k) = ... - a1 u(k-1) - a2 u(k-2).
struct PidVelocityCoefficients {
  double b0, b1, b2;  // of e(k), e(k-1), e(k-2)
  double a1, a2;      // of u(k-1), u(k-2)

  static PidVelocityCoefficients FromGains(const PidGains& g);
};

// True when the derivative term contributes at all (kd*n != 0). When it does not, C(s) has no
// filter, and PidVelocity drops the filter pole from the recursion (see PidVelocity).
bool HasDerivativeFilter(const PidGains& g);

// Pole of the forward-Euler derivative filter in the z-plane: 1 - n*dt.
double DerivativeFilterPole(const PidGains& g);

// Forward Euler maps the filter pole s = -n to z = 1 - n*dt, inside the unit circle only for
// 0 < n*dt < 2. Returns false when an active filter is outside that range (the recursion would
// grow without bound); true when the filter is stable or absent.
bool PidDiscretisationIsStable(const PidGains& g);

// u(k) before and after clamping to [u_min, u_max].
struct PidVelocityOutput {
  double unsaturated;
  double saturated;
};

// The recursion's memory. Eq. (125) reads u(k-2) only through u(k-1) - u(k-2), because
// -a1 - a2 = 1: u(k) = u(k-1) + a2 (u(k-1) - u(k-2)) + b0 e(k) + b1 e(k-1) + b2 e(k-2).
// So the state keeps that difference, the controller's last increment, instead of u(k-2). This
// avoids the cancellation in (1 + a2) u(k-1) - a2 u(k-2) when the output is large against its
// increments, and it is the quantity anti-windup must preserve (see PidVelocity).
struct PidVelocityState {
  double e1 = 0.0, e2 = 0.0;  // e(k-1), e(k-2)
  double u1 = 0.0;            // u(k-1): the applied, saturated output
  double du1 = 0.0;           // du(k-1): the unclamped increment u(k-1) - u(k-2)
};

// One PID channel. Evaluate() is const, so a host may ask for u(k) several times; Step() commits.
//
// Anti-windup (velocity form): the output is u(k) = sat(u(k-1) + du(k)), where u(k-1) is the
// SATURATED value actually applied and du(k) = a2 du(k-1) + b0 e(k) + b1 e(k-1) + b2 e(k-2) is the
// increment of the linear controller, computed from the errors and its own past increments only.
// Increments that would push further into a limit are discarded rather than accumulated, so the
// output leaves the limit on the first step whose increment points back inside. Storing the
// saturated value also as u(k-2) would instead zero the filter's memory du(k-1) at each saturated
// step; with a slow filter (n*dt near 0) that freezes the integral action and leaves a
// steady-state error. Without saturation this is eq. (125) exactly.
//
// When the derivative term is absent (kd*n == 0) the filter pole cancels against a zero of the
// numerator, for any n. The recursion then uses n = 1/dt (filter pole 0), which gives the same
// controller without a hidden mode: the classic PI velocity form
//   u(k) = u(k-1) + kp (e(k) - e(k-1)) + ki dt e(k-1).
class PidVelocity {
 public:
  PidVelocity() : PidVelocity(PidGains{}) {}
  // Throws std::invalid_argument for dt <= 0, non-finite gains, or u_min > u_max. An unstable
  // discretisation is accepted (to study it) but reported by IsStable().
  explicit PidVelocity(const PidGains& gains,
                       double u_min = -std::numeric_limits<double>::infinity(),
                       double u_max = std::numeric_limits<double>::infinity());

  // At rest at output u0: zero past errors, u(k-1) = u(k-2) = u0.
  void Reset(double u0 = 0.0);

  // u(k) for the error e(k) = r(k) - y(k); the state is unchanged.
  PidVelocityOutput Evaluate(double e) const;
  // Evaluate, then shift the histories: e(k) becomes e(k-1), the saturated u(k) becomes u(k-1),
  // and the unclamped increment du(k) becomes du(k-1).
  PidVelocityOutput Step(double e);

  bool IsStable() const { return PidDiscretisationIsStable(gains_); }
  const PidGains& gains() const { return gains_; }
  // The coefficients in use: eq. (125) for the gains, or for n = 1/dt without a derivative term.
  const PidVelocityCoefficients& coefficients() const { return c_; }
  const PidVelocityState& state() const { return s_; }
  double u_min() const { return u_min_; }
  double u_max() const { return u_max_; }

 private:
  double Increment(double e) const;         // du(k) of the linear controller
  PidVelocityOutput Clamp(double v) const;  // v and sat(v)

  PidGains gains_;
  PidVelocityCoefficients c_;
  double u_min_, u_max_;
  PidVelocityState s_;
};

}  // namespace cicada::numerics
