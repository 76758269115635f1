// The quadrotor reference trajectories of thesis sections 5.1.3.3 and 5.2.5, as four continuous,
// stateless trajectory components with analytic derivatives (for feedforward):
//   spiral           eq. (100) = (134)
//   complex          eq. (101)
//   composite        eq. (135), piecewise; y offset on (38, 65] per ERRATA T1 (selectable)
//   complex_helical  eq. (136)
// The formulas live in cicada::numerics (trajectories.hpp); formulas, durations and errata are
// documented in docs/trajectories.md. All four are defined for every t: the composite extends its
// first segment below 0 and its last one beyond 80 s; the others are closed-form.
#include <stdexcept>
#include <string>

#include <cicada/plugin.hpp>

#include "cicada/numerics/systems/quadrotor/trajectories.hpp"

namespace {

namespace nm = cicada::numerics;

void WriteSample(const nm::TrajectorySample& s, double* out) {
  for (int i = 0; i < 3; ++i) {
    out[i] = s.position[i];
    out[3 + i] = s.velocity[i];
    out[6 + i] = s.acceleration[i];
  }
  out[9] = s.yaw;
}

template <class T>
void DeclarePorts(cicada::Spec<T>& s) {
  s.Output("position", 3, "m").Doc("reference position [x_ref, y_ref, z_ref] in the inertial frame (z up)");
  s.Output("velocity", 3, "m/s").Doc("analytic first time derivative of position");
  s.Output("acceleration", 3, "m/s^2").Doc("analytic second time derivative of position");
  s.Output("yaw", 1, "rad").Doc("yaw reference psi_ref = 0 (section 5.2.2.1)");
  s.SampleTime(0.0);
}

}  // namespace

class Spiral : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "spiral";
  static void Declare(cicada::Spec<Spiral>& s) {
    s.Summary("Spiral, thesis eq. (100) = (134): x = 0.5 cos(0.5 t), y = 0.5 sin(0.5 t), z = 1 + t/10; "
              "psi_ref = 0. Documented duration 80 s (docs/trajectories.md).");
    DeclarePorts(s);
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    WriteSample(nm::SpiralReference(t), y);
  }
};

class Complex : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "complex";
  static void Declare(cicada::Spec<Complex>& s) {
    s.Summary("Complex, thesis eq. (101): x = cos(0.15 t) - cos^3(0.15 t), y = sin(0.15 t) - sin^3(0.15 t), "
              "z = 0.3 t; psi_ref = 0. Documented duration 80 s (docs/trajectories.md).");
    DeclarePorts(s);
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    WriteSample(nm::ComplexReference(t), y);
  }
};

class Composite : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "composite";
  static void Declare(cicada::Spec<Composite>& s) {
    s.Summary("Composite, thesis eq. (135): spiral on [0,22], line on (22,38], helical cone on (38,65], "
              "descent on (65,80] (t > 80 continues it); psi_ref = 0. Duration 80 s. Piecewise smooth: "
              "position and velocity jump slightly at t = 22, 38, 65 (ERRATA T2).");
    DeclarePorts(s);
    s.String("y_offset_variant", &Composite::variant_, "corrected")
        .Choices({"corrected", "printed"})
        .Doc("offset of y on (38, 65]: \"corrected\" = +6 (ERRATA T1; y is continuous to 0.04 m at "
             "t = 38 and 65) or \"printed\" = -6 as printed (jumps of -11.97 m and +12.00 m)");
  }
  void DoConfigure() override {
    if (variant_ == "corrected") offset_ = nm::CompositeYOffset::Corrected;
    else if (variant_ == "printed") offset_ = nm::CompositeYOffset::Printed;
    else throw std::invalid_argument("y_offset_variant must be \"corrected\" or \"printed\", not \"" + variant_ + "\"");
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    WriteSample(nm::CompositeReference(t, offset_), y);
  }

 private:
  std::string variant_;
  nm::CompositeYOffset offset_ = nm::CompositeYOffset::Corrected;
};

class ComplexHelical : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "complex_helical";
  static void Declare(cicada::Spec<ComplexHelical>& s) {
    s.Summary("Complex helical, thesis eq. (136): x = cos(0.5 t) - cos^3(0.4 t), y = sin(0.2 t) - sin^3(0.4 t), "
              "z = 0.3 t; psi_ref = 0. Documented duration 80 s (docs/trajectories.md).");
    DeclarePorts(s);
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    WriteSample(nm::ComplexHelicalReference(t), y);
  }
};

CICADA_PLUGIN("quadrotor_references", Spiral, Complex, Composite, ComplexHelical)
