// Quadrotor reference trajectories (thesis eqs. 100/134, 101, 135, 136): analytic derivatives
// against central finite differences, printed values, the composite's breakpoints (ERRATA T1/T2)
// and the documented durations.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "cicada/numerics/systems/quadrotor/trajectories.hpp"

namespace nm = cicada::numerics;
using nm::CompositeYOffset;
using nm::QuadrotorTrajectory;

namespace {

const QuadrotorTrajectory kAll[] = {QuadrotorTrajectory::Spiral, QuadrotorTrajectory::Complex,
                                    QuadrotorTrajectory::Composite, QuadrotorTrajectory::ComplexHelical};

const char* Name(QuadrotorTrajectory q) {
  switch (q) {
    case QuadrotorTrajectory::Spiral: return "spiral";
    case QuadrotorTrajectory::Complex: return "complex";
    case QuadrotorTrajectory::Composite: return "composite";
    case QuadrotorTrajectory::ComplexHelical: return "complex_helical";
  }
  return "?";
}

bool NearBreakpoint(double t, double margin) {
  for (double b : nm::kCompositeBreakpoints)
    if (std::fabs(t - b) < margin) return true;
  return false;
}

// Times on [0, 85] (a little past the end, where the composite continues its last segment),
// deliberately not on a round grid.
std::vector<double> Times() {
  std::vector<double> ts;
  for (int i = 0; i <= 400; ++i) ts.push_back(0.05 + i * 0.2123);
  return ts;
}

}  // namespace

TEST_CASE("trajectories: velocity and acceleration agree with central finite differences") {
  for (CompositeYOffset off : {CompositeYOffset::Corrected, CompositeYOffset::Printed}) {
    for (QuadrotorTrajectory q : kAll) {
      if (q != QuadrotorTrajectory::Composite && off == CompositeYOffset::Printed) continue;
      CAPTURE(Name(q));
      int checked = 0;
      for (double t : Times()) {
        if (q == QuadrotorTrajectory::Composite && NearBreakpoint(t, 0.01)) continue;
        CAPTURE(t);
        const double h = 1e-4, h2 = 1e-3;
        const auto s = nm::EvaluateReference(q, t, off);
        const auto p = nm::EvaluateReference(q, t + h, off), m = nm::EvaluateReference(q, t - h, off);
        const auto p2 = nm::EvaluateReference(q, t + h2, off), m2 = nm::EvaluateReference(q, t - h2, off);
        for (int i = 0; i < 3; ++i) {
          CAPTURE(i);
          const double fd_v = (p.position[i] - m.position[i]) / (2 * h);
          const double fd_a = (p.velocity[i] - m.velocity[i]) / (2 * h);
          const double fd_a2 = (p2.position[i] - 2 * s.position[i] + m2.position[i]) / (h2 * h2);
          CHECK(std::fabs(s.velocity[i] - fd_v) < 1e-7);
          CHECK(std::fabs(s.acceleration[i] - fd_a) < 1e-7);
          CHECK(std::fabs(s.acceleration[i] - fd_a2) < 1e-5);
        }
        CHECK(s.yaw == 0.0);
        ++checked;
      }
      CHECK(checked > 390);
    }
  }
}

TEST_CASE("trajectories: values at printed and known points") {
  auto near3 = [](const nm::Vec3& a, nm::Vec3 b, double tol) {
    for (int i = 0; i < 3; ++i) CHECK(std::fabs(a[i] - b[i]) <= tol);
  };
  // Spiral (100)/(134): starts at (0.5, 0, 1), quarter turn at t = pi, radius 0.5, climbs 0.1 m/s.
  near3(nm::SpiralReference(0).position, {0.5, 0.0, 1.0}, 1e-15);
  near3(nm::SpiralReference(0).velocity, {0.0, 0.25, 0.1}, 1e-15);
  near3(nm::SpiralReference(M_PI).position, {0.0, 0.5, 1.0 + M_PI / 10}, 1e-15);
  near3(nm::SpiralReference(0).acceleration, {-0.125, 0.0, 0.0}, 1e-15);
  for (double t : {3.0, 17.0, 61.0}) {
    const auto p = nm::SpiralReference(t).position;
    CHECK(std::hypot(p[0], p[1]) == doctest::Approx(0.5));
  }
  // Complex (101): x = cos sin^2, y = sin cos^2 of 0.15 t; starts at the origin.
  near3(nm::ComplexReference(0).position, {0.0, 0.0, 0.0}, 1e-15);
  {
    const double t = 7.0, u = 0.15 * t;
    near3(nm::ComplexReference(t).position,
          {std::cos(u) * std::sin(u) * std::sin(u), std::sin(u) * std::cos(u) * std::cos(u), 2.1}, 1e-14);
  }
  // Complex helical (136): origin at t = 0, z = 0.3 t.
  near3(nm::ComplexHelicalReference(0).position, {0.0, 0.0, 0.0}, 1e-15);
  near3(nm::ComplexHelicalReference(0).velocity, {0.0, 0.2, 0.3}, 1e-15);
  CHECK(nm::ComplexHelicalReference(50).position[2] == doctest::Approx(15.0));
  // Composite (135), each segment's printed constants.
  near3(nm::CompositeReference(0).position, {0.8, 0.0, 2.0}, 1e-15);
  near3(nm::CompositeReference(30).position, {6.52 - 7.8, 0.367 * 30 - 7.62, 0.22 * 30 - 0.68}, 1e-12);
  near3(nm::CompositeReference(30).velocity, {-0.26, 0.367, 0.22}, 1e-15);
  near3(nm::CompositeReference(70).position, {-6.166, 5.73, 8.7 - 0.066 * 70}, 1e-12);
  near3(nm::CompositeReference(80).position, {-6.166, 5.73, 8.7 - 0.066 * 80}, 1e-12);
  near3(nm::CompositeReference(80).velocity, {0.0, 0.0, -0.066}, 1e-15);
  {
    const double t = 50, r = 6.2 - 0.1 * t;
    near3(nm::CompositeReference(t).position, {-6 + r * std::cos(0.5 * t), 6 + r * std::sin(0.5 * t), 6.25}, 1e-12);
    near3(nm::CompositeReference(t, CompositeYOffset::Printed).position,
          {-6 + r * std::cos(0.5 * t), -6 + r * std::sin(0.5 * t), 6.25}, 1e-12);
  }
  // The variant changes only y on (38, 65].
  for (double t : {5.0, 30.0, 38.0, 65.0 + 1e-9, 70.0}) {
    const auto a = nm::CompositeReference(t), b = nm::CompositeReference(t, CompositeYOffset::Printed);
    near3(a.position, b.position, 0.0);
  }
  // t > 80 continues the last segment; t < 0 the first.
  near3(nm::CompositeReference(90).position, {-6.166, 5.73, 8.7 - 0.066 * 90}, 1e-12);
  near3(nm::CompositeReference(-1).position, {0.8 * std::cos(-0.6), 0.8 * std::sin(-0.6), 1.9}, 1e-15);
}

TEST_CASE("trajectories: composite segments are closed on the right") {
  CHECK(nm::CompositeSegment(-1) == 0);
  CHECK(nm::CompositeSegment(0) == 0);
  CHECK(nm::CompositeSegment(22) == 0);
  CHECK(nm::CompositeSegment(std::nextafter(22.0, 100.0)) == 1);
  CHECK(nm::CompositeSegment(38) == 1);
  CHECK(nm::CompositeSegment(std::nextafter(38.0, 100.0)) == 2);
  CHECK(nm::CompositeSegment(65) == 2);
  CHECK(nm::CompositeSegment(std::nextafter(65.0, 100.0)) == 3);
  CHECK(nm::CompositeSegment(80) == 3);
  CHECK(nm::CompositeSegment(1e6) == 3);
  // At t = 22 the value is the first segment's.
  const auto at = nm::CompositeReference(22.0);
  CHECK(at.position[0] == doctest::Approx(0.8 * std::cos(13.2)));
  CHECK(at.position[2] == doctest::Approx(4.2));
}

TEST_CASE("trajectories: composite jumps at the breakpoints match ERRATA T1/T2") {
  auto jump = [](double b, CompositeYOffset off) {
    const auto l = nm::CompositeReference(b, off);
    const auto r = nm::CompositeReference(std::nextafter(b, 100.0), off);
    struct J { nm::Vec3 p, v; } j;
    for (int i = 0; i < 3; ++i) {
      j.p[i] = r.position[i] - l.position[i];
      j.v[i] = r.velocity[i] - l.velocity[i];
    }
    return j;
  };
  // ERRATA T2, corrected variant, quoted to 3 decimals.
  const nm::Vec3 expected[3] = {{0.155, -0.020, -0.040}, {-0.267, 0.034, 0.070}, {-0.026, -0.005, 0.035}};
  double max_v = 0;
  for (int k = 0; k < 3; ++k) {
    const auto j = jump(nm::kCompositeBreakpoints[k], CompositeYOffset::Corrected);
    CAPTURE(k);
    for (int i = 0; i < 3; ++i) {
      CAPTURE(i);
      CHECK(std::fabs(j.p[i] - expected[k][i]) < 1.5e-3);
      max_v = std::fmax(max_v, std::fabs(j.v[i]));
    }
  }
  // Velocity jumps reach 0.80 m/s (y at t = 38).
  CHECK(max_v == doctest::Approx(0.80).epsilon(0.01));
  CHECK(std::fabs(jump(38, CompositeYOffset::Corrected).v[1]) == doctest::Approx(max_v));
  // Corrected (+6): y continuous to within 0.04 m at 38 and 65 (6.360 vs 6.326; 5.735 vs 5.73).
  CHECK(std::fabs(jump(38, CompositeYOffset::Corrected).p[1]) < 0.04);
  CHECK(std::fabs(jump(65, CompositeYOffset::Corrected).p[1]) < 0.01);
  CHECK(nm::CompositeReference(std::nextafter(38.0, 100.0)).position[1] == doctest::Approx(6.360).epsilon(1e-3));
  CHECK(nm::CompositeReference(65.0).position[1] == doctest::Approx(5.735).epsilon(1e-3));
  // Printed (-6): jumps of -11.97 m at 38 and +12.00 m at 65; other coordinates/breakpoints as corrected.
  CHECK(jump(38, CompositeYOffset::Printed).p[1] == doctest::Approx(-11.966).epsilon(1e-3));
  CHECK(jump(65, CompositeYOffset::Printed).p[1] == doctest::Approx(11.995).epsilon(1e-3));
  const auto j22 = jump(22, CompositeYOffset::Printed);
  for (int i = 0; i < 3; ++i) CHECK(j22.p[i] == doctest::Approx(expected[0][i]).epsilon(0.01));
}

TEST_CASE("trajectories: durations") {
  CHECK(nm::kCompositeDuration == 80.0);  // eq. (135): last segment (65, 80]
  CHECK(nm::kSpiralDuration == 80.0);
  CHECK(nm::kComplexDuration == 80.0);
  CHECK(nm::kComplexHelicalDuration == 80.0);
  for (QuadrotorTrajectory q : kAll) CHECK(nm::ReferenceDuration(q) > nm::kCompositeBreakpoints[2]);
  CHECK(nm::ReferenceDuration(QuadrotorTrajectory::Composite) == nm::kCompositeDuration);
  CHECK(nm::ReferenceDuration(QuadrotorTrajectory::Spiral) == nm::kSpiralDuration);
  CHECK(nm::ReferenceDuration(QuadrotorTrajectory::Complex) == nm::kComplexDuration);
  CHECK(nm::ReferenceDuration(QuadrotorTrajectory::ComplexHelical) == nm::kComplexHelicalDuration);
}
