// PID cascade for quadrotor trajectory tracking, thesis sections 4.4-4.5 (Figure 13) with the
// attitude loop of section 5.2.2.2: the baseline "PID" of Tables 13-15.
//
//   outer (position) loop, per axis i in {x, y, z}, positional PID with acceleration feedforward:
//     a_d,i = a_ref,i + kp_i e_i + ki_i sum(e_i dt) + kd_i (v_ref,i - v_i),   e_i = p_ref,i - p_i
//   thrust (eq. 71 inverted for z):  U1 = m (g + a_d,z) / (cos phi cos theta)
//   desired roll/pitch (eq. 122 / eq. 83, ERRATA "checked and consistent"), from the unit
//   direction (ux, uy, uz) of the desired specific force (a_d,x, a_d,y, g + a_d,z):
//     phi_d   = asin(ux sin psi - uy cos psi)
//     theta_d = asin((ux cos psi + uy sin psi) / cos phi_d),  both clamped to +-max_tilt
//   inner (attitude) loop: three discrete PIDs in velocity form with a filtered derivative,
//     eq. (125) as corrected by ERRATA P1 (b2) and P2 (e = r - eta, j over phi, theta, psi),
//     giving angular accelerations u_j; U2..U4 = I u (eq. 126).
//   saturation: U1..U4 each clamped to [U*_min, U*_max] (eight bounds, section 5.2.2.2).
//
// Every choice and the hand-tuned defaults are in docs/pid-cascade.md.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <cicada/numerics/control/pid_velocity.hpp>
#include <cicada/plugin.hpp>

#include "common/quadrotor_controller.hpp"

// The input ports and their layout (kPosRef, ..., kVel; the rates at kRates are not read: the
// attitude PIDs differentiate the error), Num, Clamp, Wrap.
using namespace cicada_quadrotor;

class PidCascade : public cicada::Controller {
 public:
  static constexpr const char* kName = "pid_cascade";

  static void Declare(cicada::Spec<PidCascade>& s) {
    s.Summary(
        "Quadrotor PID cascade (thesis 4.5, Fig. 13): position PIDs with acceleration feedforward -> "
        "thrust U1 and desired roll/pitch (eq. 122/83); attitude PIDs in velocity form (eq. 125, "
        "ERRATA P1/P2) -> U2..U4 = I u (eq. 126); eight saturation bounds");
    DeclareInputs(s, "accepted for a uniform wiring, not read (the attitude PIDs use a filtered "
                     "derivative of the error, eq. 125)");
    ReadsAllInputs(s.Output("U", 4, "N, N m"))
        .Doc("[U1 thrust N, U2 roll torque N m, U3 pitch torque N m, U4 yaw torque N m], each "
             "clamped to its [U*_min, U*_max]");

    // Outer loop: per-axis gains, group "position".
    DeclareAxis(s, "x", &PidCascade::kp_x_, &PidCascade::ki_x_, &PidCascade::kd_x_, 8.0, 2.0, 5.0);
    DeclareAxis(s, "y", &PidCascade::kp_y_, &PidCascade::ki_y_, &PidCascade::kd_y_, 8.0, 2.0, 5.0);
    DeclareAxis(s, "z", &PidCascade::kp_z_, &PidCascade::ki_z_, &PidCascade::kd_z_, 6.0, 1.0, 5.0);
    s.Real("i_max", &PidCascade::i_max_, 2.0)
        .Bounds(0, 1e3)
        .Unit("m/s^2")
        .Doc("anti-windup: |ki_i * integral of e_i| is clamped to i_max on each axis");

    // Inner loop: per-angle PID (eq. 125) gains and filter coefficient, group "attitude".
    DeclareAngle(s, "phi", &PidCascade::kp_phi_, &PidCascade::ki_phi_, &PidCascade::kd_phi_,
                 &PidCascade::n_phi_, {100.0, 5.0, 20.0, 50.0});
    DeclareAngle(s, "theta", &PidCascade::kp_theta_, &PidCascade::ki_theta_, &PidCascade::kd_theta_,
                 &PidCascade::n_theta_, {100.0, 5.0, 20.0, 50.0});
    DeclareAngle(s, "psi", &PidCascade::kp_psi_, &PidCascade::ki_psi_, &PidCascade::kd_psi_,
                 &PidCascade::n_psi_, {25.0, 1.0, 10.0, 50.0});

    s.Real("dt", &PidCascade::dt_, 0.01).Bounds(1e-6, 1e6).Unit("s").Doc("sample period of both loops");
    s.Real("m", &PidCascade::m_, 1.0).Bounds(1e-6, 1e6).Unit("kg").Doc("mass the controller assumes (Table 11)");
    s.Real("g", &PidCascade::g_, 9.81).Bounds(0, 100).Unit("m/s^2").Doc("gravity (Table 11)");
    s.Real("Ix", &PidCascade::Ix_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about x_B (Table 11), U2 = Ix u_phi");
    s.Real("Iy", &PidCascade::Iy_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about y_B (Table 11), U3 = Iy u_theta");
    s.Real("Iz", &PidCascade::Iz_, 14.2e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about z_B (Table 11), U4 = Iz u_psi");
    s.Real("max_tilt", &PidCascade::max_tilt_, 0.5)
        .Bounds(1e-3, 1.5)
        .Unit("rad")
        .Doc("desired roll and pitch are each clamped to [-max_tilt, max_tilt]");
    s.Real("U1_min", &PidCascade::U1_min_, 0.0).Unit("N").Doc("lower thrust bound");
    s.Real("U1_max", &PidCascade::U1_max_, 30.0).Unit("N")
        .Doc("upper thrust bound (4 b w_max^2 = 34.7 N for the plant's defaults)");
    s.Real("U2_min", &PidCascade::U2_min_, -1.0).Unit("N m").Doc("lower roll-torque bound");
    s.Real("U2_max", &PidCascade::U2_max_, 1.0).Unit("N m").Doc("upper roll-torque bound");
    s.Real("U3_min", &PidCascade::U3_min_, -1.0).Unit("N m").Doc("lower pitch-torque bound");
    s.Real("U3_max", &PidCascade::U3_max_, 1.0).Unit("N m").Doc("upper pitch-torque bound");
    s.Real("U4_min", &PidCascade::U4_min_, -0.2).Unit("N m").Doc("lower yaw-torque bound");
    s.Real("U4_max", &PidCascade::U4_max_, 0.2).Unit("N m").Doc("upper yaw-torque bound");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override {
    // Gather the bound scalars into the arrays the law indexes.
    const double kp[3] = {kp_x_, kp_y_, kp_z_}, ki[3] = {ki_x_, ki_y_, ki_z_}, kd[3] = {kd_x_, kd_y_, kd_z_};
    const AngleGains att[3] = {{kp_phi_, ki_phi_, kd_phi_, n_phi_},
                               {kp_theta_, ki_theta_, kd_theta_, n_theta_},
                               {kp_psi_, ki_psi_, kd_psi_, n_psi_}};
    const double I[3] = {Ix_, Iy_, Iz_}, lo[4] = {U1_min_, U2_min_, U3_min_, U4_min_},
                 hi[4] = {U1_max_, U2_max_, U3_max_, U4_max_};
    for (int i = 0; i < 3; ++i) kp_[i] = kp[i], ki_[i] = ki[i], kd_[i] = kd[i], att_[i] = att[i], I_[i] = I[i];
    for (int i = 0; i < 4; ++i) lo_[i] = lo[i], hi_[i] = hi[i];
    static const char* const kU[] = {"U1", "U2", "U3", "U4"};
    for (int i = 0; i < 4; ++i)
      if (!(lo_[i] <= hi_[i]))
        throw std::invalid_argument(std::string(kU[i]) + "_min = " + Num(lo_[i]) + " exceeds " +
                                    kU[i] + "_max = " + Num(hi_[i]));
    static const char* const kAngle[] = {"phi", "theta", "psi"};
    for (int j = 0; j < 3; ++j) {
      const cicada::numerics::PidGains g{att_[j].kp, att_[j].ki, att_[j].kd, att_[j].n, dt_};
      // Tunable gains can land here: Discard marks the candidate diverged instead of failing.
      if (!cicada::numerics::PidDiscretisationIsStable(g))
        throw cicada::Discard(std::string("attitude PID ") + kAngle[j] + ": n*dt = " +
                              Num(att_[j].n * dt_) + " with kd > 0 puts the forward-Euler filter " +
                              "pole outside the unit circle; keep n < 2/dt = " + Num(2.0 / dt_));
      // The kernel runs without limits; U2..U4 are clamped after U = I u. Giving the kernel the
      // torque bounds instead would use its velocity-form anti-windup, which discards the part of
      // an increment beyond a limit. A derivative kick (the composite's 0.8 m/s reference-velocity
      // step at t = 38 s moves phi_d by ~0.24 rad in one sample) then leaves the output biased by
      // the discarded amount once the kick decays: the roll PID lost its proportional action for
      // ~20 s and the vehicle crashed. See docs/pid-cascade.md, "Saturation".
      pid_[j] = cicada::numerics::PidVelocity(g);
    }
    Reset();
  }

  void DoReset() override { Reset(); }

  void DoOutput(double, const double*, const double* in, double* out) override { Write(Compute(in), out); }

  // At the sample hit, after DoOutput: commit the position integrals and the attitude histories.
  void DoUpdate(double, const double* in) override { Commit(Compute(in)); }

  // DoOutput then DoUpdate with one evaluation of the law (the host's step, every sample hit).
  void DoStep(double, const double* in, double* out) {
    const Law l = Compute(in);
    Write(l, out);
    Commit(l);
  }

 private:
  struct AngleGains {
    double kp, ki, kd, n;
  };
  struct Law {
    double e_pos[3];  // p_ref - p
    double e_att[3];  // eta_ref - eta (yaw wrapped)
    double U[4];
  };

  static void DeclareAxis(cicada::Spec<PidCascade>& s, const std::string& axis, double PidCascade::*kp,
                          double PidCascade::*ki, double PidCascade::*kd, double kp0, double ki0,
                          double kd0);
  static void DeclareAngle(cicada::Spec<PidCascade>& s, const std::string& angle,
                           double PidCascade::*kp, double PidCascade::*ki, double PidCascade::*kd,
                           double PidCascade::*n, AngleGains defaults);

  void Reset() {
    for (int i = 0; i < 3; ++i) integral_[i] = 0.0;
    for (int j = 0; j < 3; ++j) pid_[j].Reset(0.0);
  }

  static void Write(const Law& l, double* out) {
    for (int i = 0; i < 4; ++i) out[i] = l.U[i];
  }

  void Commit(const Law& l) {
    for (int i = 0; i < 3; ++i) {
      integral_[i] += l.e_pos[i] * dt_;
      if (ki_[i] > 0) {
        const double lim = i_max_ / ki_[i];
        integral_[i] = Clamp(integral_[i], -lim, lim);
      }
    }
    for (int j = 0; j < 3; ++j) pid_[j].Step(l.e_att[j]);
  }

  // The whole control law from this sample's inputs and the committed state; changes nothing.
  Law Compute(const double* in) const {
    Law l;
    double a[3];
    for (int i = 0; i < 3; ++i) {
      l.e_pos[i] = in[kPosRef + i] - in[kPos + i];
      const double ki_term = Clamp(ki_[i] * integral_[i], -i_max_, i_max_);
      a[i] = in[kAccRef + i] + kp_[i] * l.e_pos[i] + ki_term + kd_[i] * (in[kVelRef + i] - in[kVel + i]);
    }
    const double phi = in[kAtt], theta = in[kAtt + 1], psi = in[kAtt + 2];

    // Thrust: vertical component of U1 R e_z must give m (g + a_z). The tilt factor is floored at
    // cos^2(max tilt of 1.5 rad) so a large measured tilt cannot ask for unbounded thrust.
    const double tilt = std::max(std::cos(phi) * std::cos(theta), 0.005);
    l.U[0] = Clamp(m_ * (g_ + a[2]) / tilt, lo_[0], hi_[0]);

    // Desired roll/pitch: invert the thrust direction R e_z (eq. 122) for the desired specific
    // force. Its vertical part is floored at 0.1 g so the direction stays in the upper half-space.
    const double fz = std::max(g_ + a[2], 0.1 * g_);
    const double norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + fz * fz);
    const double ux = a[0] / norm, uy = a[1] / norm;
    const double sp = std::sin(psi), cp = std::cos(psi);
    double phi_d = std::asin(Clamp(ux * sp - uy * cp, -1.0, 1.0));
    double theta_d = std::asin(Clamp((ux * cp + uy * sp) / std::cos(phi_d), -1.0, 1.0));
    phi_d = Clamp(phi_d, -max_tilt_, max_tilt_);
    theta_d = Clamp(theta_d, -max_tilt_, max_tilt_);

    l.e_att[0] = phi_d - phi;
    l.e_att[1] = theta_d - theta;
    l.e_att[2] = Wrap(in[kYawRef] - psi);
    for (int j = 0; j < 3; ++j) l.U[j + 1] = Clamp(I_[j] * pid_[j].Evaluate(l.e_att[j]).saturated, lo_[j + 1], hi_[j + 1]);
    return l;
  }

  // Parameters, bound one by one (the SDK binds scalar members).
  double kp_x_, ki_x_, kd_x_, kp_y_, ki_y_, kd_y_, kp_z_, ki_z_, kd_z_, i_max_;
  double kp_phi_, ki_phi_, kd_phi_, n_phi_, kp_theta_, ki_theta_, kd_theta_, n_theta_;
  double kp_psi_, ki_psi_, kd_psi_, n_psi_;
  double dt_, m_, g_, Ix_, Iy_, Iz_, max_tilt_;
  double U1_min_, U1_max_, U2_min_, U2_max_, U3_min_, U3_max_, U4_min_, U4_max_;
  // The same, gathered in DoInit.
  double kp_[3], ki_[3], kd_[3], I_[3], lo_[4], hi_[4];
  AngleGains att_[3];
  double integral_[3] = {0, 0, 0};
  cicada::numerics::PidVelocity pid_[3];
};

void PidCascade::DeclareAxis(cicada::Spec<PidCascade>& s, const std::string& axis,
                             double PidCascade::*kp, double PidCascade::*ki, double PidCascade::*kd,
                             double kp0, double ki0, double kd0) {
  s.Real("kp_" + axis, kp, kp0).Bounds(0, 100).Unit("1/s^2").Tunable("position")
      .Doc("position loop, " + axis + ": proportional gain, desired acceleration per metre of error");
  s.Real("ki_" + axis, ki, ki0).Bounds(0, 100).Unit("1/s^3").Tunable("position")
      .Doc("position loop, " + axis + ": integral gain on the position error");
  s.Real("kd_" + axis, kd, kd0).Bounds(0, 100).Unit("1/s").Tunable("position")
      .Doc("position loop, " + axis + ": derivative gain on the velocity error v_ref - v (measured velocity)");
}

void PidCascade::DeclareAngle(cicada::Spec<PidCascade>& s, const std::string& angle,
                              double PidCascade::*kp, double PidCascade::*ki, double PidCascade::*kd,
                              double PidCascade::*n, AngleGains d) {
  s.Real("kp_" + angle, kp, d.kp).Bounds(0, 1e4).Unit("1/s^2").Tunable("attitude")
      .Doc("attitude loop, " + angle + ": proportional gain, angular acceleration per radian of error");
  s.Real("ki_" + angle, ki, d.ki).Bounds(0, 1e4).Unit("1/s^3").Tunable("attitude")
      .Doc("attitude loop, " + angle + ": integral gain");
  s.Real("kd_" + angle, kd, d.kd).Bounds(0, 1e3).Unit("1/s").Tunable("attitude")
      .Doc("attitude loop, " + angle + ": derivative gain (filtered derivative of the error)");
  s.Real("n_" + angle, n, d.n).Bounds(0, 1e4).Unit("1/s").Tunable("attitude")
      .Doc("attitude loop, " + angle + ": derivative filter coefficient, pole at s = -n; needs n*dt < 2");
}

CICADA_PLUGIN("pid_cascade", PidCascade)
