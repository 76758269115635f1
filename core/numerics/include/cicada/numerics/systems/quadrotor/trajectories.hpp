// Reference trajectories of the quadrotor experiments (thesis sections 5.1.3.3 and 5.2.5), as pure
// functions of time with analytic first and second derivatives:
//   spiral           eq. (100) = eq. (134) (printed identically; one function serves both)
//   complex          eq. (101)
//   composite        eq. (135), piecewise on [0,22], (22,38], (38,65], (65,80]; ERRATA T1/T2
//   complex helical  eq. (136)
// The yaw reference is psi_ref = 0 for all four (section 5.2.2.1 sets psi_ref = 0; section 5.1
// prints no yaw reference). Formulas, durations and errata: docs/trajectories.md.
#pragma once

#include <array>

namespace cicada::numerics {

using Vec3 = std::array<double, 3>;

// Position [m], velocity [m/s], acceleration [m/s^2] and yaw reference [rad] at one time.
struct TrajectorySample {
  Vec3 position{};
  Vec3 velocity{};
  Vec3 acceleration{};
  double yaw = 0.0;
};

// Durations [s]. The thesis prints only the composite one (its last segment ends at 80 s). The
// others are a documented choice (docs/trajectories.md): 80 s as well, so that every quadrotor
// experiment sums its tracking error over the same flight time.
inline constexpr double kSpiralDuration = 80.0;
inline constexpr double kComplexDuration = 80.0;
inline constexpr double kCompositeDuration = 80.0;
inline constexpr double kComplexHelicalDuration = 80.0;

// Breakpoints of eq. (135). Segments are closed on the right: [0,22], (22,38], (38,65], (65,inf).
inline constexpr std::array<double, 3> kCompositeBreakpoints{22.0, 38.0, 65.0};

// The y offset of eq. (135) on (38, 65]: +6 (ERRATA T1, the default) or -6 as printed.
enum class CompositeYOffset { Corrected, Printed };

// Eq. (100)/(134): x = 0.5 cos(0.5 t), y = 0.5 sin(0.5 t), z = 1 + t/10.
TrajectorySample SpiralReference(double t);

// Eq. (101): x = cos(0.15 t) - cos^3(0.15 t), y = sin(0.15 t) - sin^3(0.15 t), z = 0.3 t.
TrajectorySample ComplexReference(double t);

// Eq. (135) with the chosen y offset on (38, 65]. t < 0 extends the first segment and t > 80 the
// last one. At a breakpoint the value and the derivatives are those of the segment on its left.
TrajectorySample CompositeReference(double t, CompositeYOffset y_offset = CompositeYOffset::Corrected);

// Index 0..3 of the segment of eq. (135) that holds t (right-closed, as above).
int CompositeSegment(double t);

// Eq. (136): x = cos(0.5 t) - cos^3(0.4 t), y = sin(0.2 t) - sin^3(0.4 t), z = 0.3 t.
TrajectorySample ComplexHelicalReference(double t);

// All four by name, for tables and tests.
enum class QuadrotorTrajectory { Spiral, Complex, Composite, ComplexHelical };
TrajectorySample EvaluateReference(QuadrotorTrajectory which, double t,
                                   CompositeYOffset y_offset = CompositeYOffset::Corrected);
double ReferenceDuration(QuadrotorTrajectory which);

}  // namespace cicada::numerics
