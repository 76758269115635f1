// Quadrotor reference trajectories: see cicada/numerics/systems/quadrotor/trajectories.hpp and docs/trajectories.md.
#include "cicada/numerics/systems/quadrotor/trajectories.hpp"

#include <cmath>

namespace cicada::numerics {
namespace {

// One coordinate: value, first and second time derivative.
struct Scalar3 {
  double v = 0.0, d = 0.0, dd = 0.0;
};

Scalar3 operator+(Scalar3 a, Scalar3 b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
Scalar3 operator-(Scalar3 a, Scalar3 b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }

// a cos(w t), a sin(w t)
Scalar3 Cos(double a, double w, double t) {
  const double c = std::cos(w * t), s = std::sin(w * t);
  return {a * c, -a * w * s, -a * w * w * c};
}
Scalar3 Sin(double a, double w, double t) {
  const double c = std::cos(w * t), s = std::sin(w * t);
  return {a * s, a * w * c, -a * w * w * s};
}
// cos^3(w t): d = -3 w c^2 s, dd = w^2 (6 c s^2 - 3 c^3)
Scalar3 Cos3(double w, double t) {
  const double c = std::cos(w * t), s = std::sin(w * t);
  return {c * c * c, -3.0 * w * c * c * s, w * w * (6.0 * c * s * s - 3.0 * c * c * c)};
}
// sin^3(w t): d = 3 w s^2 c, dd = w^2 (6 s c^2 - 3 s^3)
Scalar3 Sin3(double w, double t) {
  const double c = std::cos(w * t), s = std::sin(w * t);
  return {s * s * s, 3.0 * w * s * s * c, w * w * (6.0 * s * c * c - 3.0 * s * s * s)};
}
// a + b t
Scalar3 Line(double a, double b, double t) { return {a + b * t, b, 0.0}; }
// (a + b t) * f(t)
Scalar3 Times(double a, double b, double t, Scalar3 f) {
  const double g = a + b * t;
  return {g * f.v, b * f.v + g * f.d, 2.0 * b * f.d + g * f.dd};
}

TrajectorySample Pack(Scalar3 x, Scalar3 y, Scalar3 z) {
  TrajectorySample s;
  s.position = {x.v, y.v, z.v};
  s.velocity = {x.d, y.d, z.d};
  s.acceleration = {x.dd, y.dd, z.dd};
  s.yaw = 0.0;  // psi_ref = 0 (section 5.2.2.1)
  return s;
}

}  // namespace

TrajectorySample SpiralReference(double t) {
  return Pack(Cos(0.5, 0.5, t), Sin(0.5, 0.5, t), Line(1.0, 0.1, t));
}

TrajectorySample ComplexReference(double t) {
  constexpr double w = 0.15;
  return Pack(Cos(1.0, w, t) - Cos3(w, t), Sin(1.0, w, t) - Sin3(w, t), Line(0.0, 0.3, t));
}

int CompositeSegment(double t) {
  if (t <= kCompositeBreakpoints[0]) return 0;
  if (t <= kCompositeBreakpoints[1]) return 1;
  if (t <= kCompositeBreakpoints[2]) return 2;
  return 3;
}

TrajectorySample CompositeReference(double t, CompositeYOffset y_offset) {
  switch (CompositeSegment(t)) {
    case 0:  // spiral
      return Pack(Cos(0.8, 0.6, t), Sin(0.8, 0.6, t), Line(2.0, 0.1, t));
    case 1:  // straight line
      return Pack(Line(6.52, -0.26, t), Line(-7.62, 0.367, t), Line(-0.68, 0.22, t));
    case 2: {  // helical cone, radius 6.2 - 0.1 t
      const double y0 = y_offset == CompositeYOffset::Corrected ? 6.0 : -6.0;  // ERRATA T1
      return Pack(Line(-6.0, 0.0, t) + Times(6.2, -0.1, t, Cos(1.0, 0.5, t)),
                  Line(y0, 0.0, t) + Times(6.2, -0.1, t, Sin(1.0, 0.5, t)),
                  Line(12.5, -0.125, t));
    }
    default:  // descent at a fixed (x, y)
      return Pack(Line(-6.166, 0.0, t), Line(5.73, 0.0, t), Line(8.7, -0.066, t));
  }
}

TrajectorySample ComplexHelicalReference(double t) {
  return Pack(Cos(1.0, 0.5, t) - Cos3(0.4, t), Sin(1.0, 0.2, t) - Sin3(0.4, t), Line(0.0, 0.3, t));
}

TrajectorySample EvaluateReference(QuadrotorTrajectory which, double t, CompositeYOffset y_offset) {
  switch (which) {
    case QuadrotorTrajectory::Spiral: return SpiralReference(t);
    case QuadrotorTrajectory::Complex: return ComplexReference(t);
    case QuadrotorTrajectory::Composite: return CompositeReference(t, y_offset);
    case QuadrotorTrajectory::ComplexHelical: return ComplexHelicalReference(t);
  }
  return SpiralReference(t);
}

double ReferenceDuration(QuadrotorTrajectory which) {
  switch (which) {
    case QuadrotorTrajectory::Spiral: return kSpiralDuration;
    case QuadrotorTrajectory::Complex: return kComplexDuration;
    case QuadrotorTrajectory::Composite: return kCompositeDuration;
    case QuadrotorTrajectory::ComplexHelical: return kComplexHelicalDuration;
  }
  return kSpiralDuration;
}

}  // namespace cicada::numerics
