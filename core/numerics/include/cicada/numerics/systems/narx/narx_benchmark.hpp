// The NARX benchmark of thesis section 6.3.4.1, eq. (176), as a one-step map over the regressor
// of eq. (178), r = [y(k-1), y(k-2), u(k-1), u(k-2), u(k-3)]:
//   y(k) = a1 y(k-1) + a2 y(k-2) u(k-1) + a3 u(k-2)^2 + a4 u(k-3)
// Shared by the narx plant and the narx_model service (the "true model" baseline of the NMPC).
#pragma once

namespace cicada::numerics {

struct NarxCoefficients {
  double a1 = 0.72, a2 = 0.025, a3 = 0.01, a4 = 0.2;  // as printed
};

constexpr int kNarxRegressors = 5;

inline double NarxStep(const NarxCoefficients& c, double y1, double y2, double u1, double u2, double u3) {
  return c.a1 * y1 + c.a2 * y2 * u1 + c.a3 * u2 * u2 + c.a4 * u3;
}

// dy(k)/dr for the regressor r of eq. (178), into g[0..5).
inline void NarxGradient(const NarxCoefficients& c, const double* r, double* g) {
  g[0] = c.a1;
  g[1] = c.a2 * r[2];
  g[2] = c.a2 * r[1];
  g[3] = 2.0 * c.a3 * r[3];
  g[4] = c.a4;
}

}  // namespace cicada::numerics
