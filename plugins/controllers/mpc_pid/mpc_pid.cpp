// MPC-PID quadrotor trajectory tracking, thesis section 5.2.2 (Figure 19): an error-based linear
// time-varying MPC for the position and three PID controllers for the attitude.
//
//   altitude (eqs. 110-116): error x~z = [z - z_ref, zd - zd_ref], input gain
//     b_z = dt cos(theta) cos(phi) / m (eq. 111), feedforward U1_ref = m (g + zdd_ref) / (cos theta
//     cos phi), and U1 = U1_ref + u~z (eq. 116), u~z the first optimal move;
//   x-y plane (eqs. 117-121): per axis the same error model with b_xy = dt U1 / m (eq. 118),
//     feedforward u_x,ref = m xdd_ref / U1, and u_x = u_x,ref + u~x (eq. 121), likewise y;
//   desired roll and pitch: eq. (122) solved for (phi, theta) at psi = psi_ref;
//   attitude (eqs. 125-126): three PIDs in velocity form with a filtered derivative (ERRATA P1/P2),
//     U2 = Ix u_phi, U3 = Iy u_theta, U4 = Iz u_psi;
//   saturation: U1 in [0, U1B], U2..U4 in [-U*B, U*B] (the eight limits of section 5.2.2.2).
//
// Tunables in exactly two groups, as the two cooperative swarms of eqs. (127)-(128):
//   mpc: Qz1 Qz2 Rz Gz1 Gz2 Qxy1 Qxy2 Rxy Gxy1 Gxy2 Nc Np (the horizons integer)
//   pid: Kp_theta Ki_theta Kd_theta N_theta Kp_psi Ki_psi Kd_psi N_psi Kp_phi Ki_phi Kd_phi N_phi
//        U1B U2B U3B U4B
// The MPC arithmetic is cicada::numerics::ErrorMpc; every choice is in docs/mpc-pid.md.
#include <algorithm>
#include <cmath>
#include <string>

#include <cicada/numerics/control/error_mpc.hpp>
#include <cicada/numerics/control/pid_velocity.hpp>
#include <cicada/plugin.hpp>

#include "common/quadrotor_controller.hpp"

namespace num = cicada::numerics;

// The input ports and their layout (kPosRef, ..., kVel; the rates at kRates are not read), Num,
// Clamp, Wrap.
using namespace cicada_quadrotor;

class MpcPid : public cicada::Controller {
 public:
  static constexpr const char* kName = "mpc_pid";

  static void Declare(cicada::Spec<MpcPid>& s) {
    s.Summary(
        "Quadrotor MPC-PID (thesis 5.2.2): error-based LTV MPC for altitude (eqs. 110-116) and the "
        "x-y plane (117-121) -> U1 and desired roll/pitch (122); attitude PIDs in velocity form "
        "(125, ERRATA P1/P2) -> U2..U4 = I u (126); eight saturation limits. Tunables in the two "
        "groups of eqs. (127)-(128): mpc and pid");
    s.Version("1.0.0");
    DeclareInputs(s, "accepted for a uniform wiring, not read (the attitude PIDs differentiate the "
                     "error, eq. 125)");
    ReadsAllInputs(s.Output("U", 4, "N, N m"))
        .Doc("[U1 thrust N, U2 roll torque N m, U3 pitch torque N m, U4 yaw torque N m], saturated");
    ReadsAllInputs(s.Output("attitude_ref", 3, "rad"))
        .Doc("[phi_ref, theta_ref, psi_ref] handed from the position MPC to the attitude PIDs");

    // Swarm 1 (eq. 127): the position MPC.
    s.Real("Qz1", &MpcPid::Qz1_, 10.0).Bounds(0, 1e4).Tunable("mpc").Doc("altitude: stage weight on the position error [1/m^2]");
    s.Real("Qz2", &MpcPid::Qz2_, 1.0).Bounds(0, 1e4).Tunable("mpc").Doc("altitude: stage weight on the velocity error [s^2/m^2]");
    s.Real("Rz", &MpcPid::Rz_, 0.01).Bounds(1e-6, 1e4).Tunable("mpc").Doc("altitude: weight on the thrust deviation u~z [1/N^2], > 0");
    s.Real("Gz1", &MpcPid::Gz1_, 10.0).Bounds(0, 1e4).Tunable("mpc").Doc("altitude: terminal weight on the position error");
    s.Real("Gz2", &MpcPid::Gz2_, 1.0).Bounds(0, 1e4).Tunable("mpc").Doc("altitude: terminal weight on the velocity error");
    s.Real("Qxy1", &MpcPid::Qxy1_, 10.0).Bounds(0, 1e4).Tunable("mpc").Doc("x-y: stage weight on each position error");
    s.Real("Qxy2", &MpcPid::Qxy2_, 1.0).Bounds(0, 1e4).Tunable("mpc").Doc("x-y: stage weight on each velocity error");
    s.Real("Rxy", &MpcPid::Rxy_, 1.0).Bounds(1e-6, 1e4).Tunable("mpc").Doc("x-y: weight on the direction deviations u~x, u~y (dimensionless), > 0");
    s.Real("Gxy1", &MpcPid::Gxy1_, 10.0).Bounds(0, 1e4).Tunable("mpc").Doc("x-y: terminal weight on each position error");
    s.Real("Gxy2", &MpcPid::Gxy2_, 1.0).Bounds(0, 1e4).Tunable("mpc").Doc("x-y: terminal weight on each velocity error");
    s.Integer("Nc", &MpcPid::Nc_, 3).Bounds(1, 50).Tunable("mpc").Doc("control horizon: free moves (cut to Np when larger)");
    s.Integer("Np", &MpcPid::Np_, 20).Bounds(1, 200).Tunable("mpc").Doc("prediction horizon [samples]");

    // Swarm 2 (eq. 128): the attitude PIDs and the saturation bounds, in the thesis's order.
    DeclareAngle(s, "theta", &MpcPid::Kp_theta_, &MpcPid::Ki_theta_, &MpcPid::Kd_theta_, &MpcPid::N_theta_);
    DeclareAngle(s, "psi", &MpcPid::Kp_psi_, &MpcPid::Ki_psi_, &MpcPid::Kd_psi_, &MpcPid::N_psi_);
    DeclareAngle(s, "phi", &MpcPid::Kp_phi_, &MpcPid::Ki_phi_, &MpcPid::Kd_phi_, &MpcPid::N_phi_);
    s.Real("U1B", &MpcPid::U1B_, 30.0).Bounds(0, 1e3).Unit("N").Tunable("pid").Doc("thrust limit: U1 in [0, U1B]");
    s.Real("U2B", &MpcPid::U2B_, 1.0).Bounds(0, 1e3).Unit("N m").Tunable("pid").Doc("roll torque limit: U2 in [-U2B, U2B]");
    s.Real("U3B", &MpcPid::U3B_, 1.0).Bounds(0, 1e3).Unit("N m").Tunable("pid").Doc("pitch torque limit: U3 in [-U3B, U3B]");
    s.Real("U4B", &MpcPid::U4B_, 0.2).Bounds(0, 1e3).Unit("N m").Tunable("pid").Doc("yaw torque limit: U4 in [-U4B, U4B]");

    s.Real("dt", &MpcPid::dt_, 0.01).Bounds(1e-6, 1e6).Unit("s").Doc("sample period of the MPC and the PIDs (the Delta t of eqs. 111, 118, 125)");
    s.Real("m", &MpcPid::m_, 1.0).Bounds(1e-6, 1e6).Unit("kg").Doc("mass the controller assumes (Table 11)");
    s.Real("g", &MpcPid::g_, 9.81).Bounds(0, 100).Unit("m/s^2").Doc("gravity (Table 11)");
    s.Real("Ix", &MpcPid::Ix_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about x_B (Table 11)");
    s.Real("Iy", &MpcPid::Iy_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about y_B (Table 11)");
    s.Real("Iz", &MpcPid::Iz_, 14.2e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("inertia about z_B (Table 11)");
    s.Real("max_tilt", &MpcPid::max_tilt_, 0.5).Bounds(1e-3, 1.5).Unit("rad")
        .Doc("the desired roll and pitch are each clamped to [-max_tilt, max_tilt]");
    s.Real("min_tilt_cos", &MpcPid::min_cos_, 0.2).Bounds(1e-3, 1).Unit("1")
        .Doc("cos(phi) cos(theta) in b_z and U1_ref is floored at this value");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override {
    const num::ErrorMpcWeights wz{Qz1_, Qz2_, Rz_, Gz1_, Gz2_}, wxy{Qxy1_, Qxy2_, Rxy_, Gxy1_, Gxy2_};
    mpc_z_ = num::ErrorMpc(dt_, wz, Nc_, Np_);
    mpc_xy_ = num::ErrorMpc(dt_, wxy, Nc_, Np_);
    const double gains[3][4] = {{Kp_phi_, Ki_phi_, Kd_phi_, N_phi_},
                                {Kp_theta_, Ki_theta_, Kd_theta_, N_theta_},
                                {Kp_psi_, Ki_psi_, Kd_psi_, N_psi_}};
    static const char* const kAngle[] = {"phi", "theta", "psi"};
    for (int j = 0; j < 3; ++j) {
      const num::PidGains g{gains[j][0], gains[j][1], gains[j][2], gains[j][3], dt_};
      // Tunable gains can land here: Discard marks the candidate diverged instead of failing.
      if (!num::PidDiscretisationIsStable(g))
        throw cicada::Discard(std::string("attitude PID ") + kAngle[j] + ": N*dt = " + Num(g.n * dt_) +
                              " with Kd > 0 puts the forward-Euler filter pole outside the unit " +
                              "circle; keep N < 2/dt = " + Num(2.0 / dt_));
      // No limits in the kernel: U2..U4 are clamped after U = I u (docs/mpc-pid.md, as in
      // docs/pid-cascade.md "Saturation").
      pid_[j] = num::PidVelocity(g);
    }
    I_[0] = Ix_, I_[1] = Iy_, I_[2] = Iz_;
    bound_[0] = U1B_, bound_[1] = U2B_, bound_[2] = U3B_, bound_[3] = U4B_;
    Reset();
  }

  void DoReset() override { Reset(); }

  void DoOutput(double, const double*, const double* in, double* out) override { Write(Compute(in), out); }

  // At the sample hit, after DoOutput: commit the attitude PID histories.
  void DoUpdate(double, const double* in) override { Commit(Compute(in)); }

  // DoOutput then DoUpdate with one evaluation of the law (the host's step, every sample hit).
  void DoStep(double, const double* in, double* out) {
    const Law l = Compute(in);
    Write(l, out);
    Commit(l);
  }

 private:
  struct Law {
    double U[4];        // saturated
    double att_ref[3];  // phi_ref, theta_ref, psi_ref
    double e_att[3];    // att_ref - eta (yaw wrapped)
  };

  static void DeclareAngle(cicada::Spec<MpcPid>& s, const std::string& angle, double MpcPid::*kp,
                           double MpcPid::*ki, double MpcPid::*kd, double MpcPid::*n) {
    const bool yaw = angle == "psi";
    s.Real("Kp_" + angle, kp, yaw ? 25.0 : 100.0).Bounds(0, 1e4).Unit("1/s^2").Tunable("pid")
        .Doc(angle + " PID: proportional gain, angular acceleration per radian of error");
    s.Real("Ki_" + angle, ki, yaw ? 1.0 : 5.0).Bounds(0, 1e4).Unit("1/s^3").Tunable("pid")
        .Doc(angle + " PID: integral gain");
    s.Real("Kd_" + angle, kd, yaw ? 10.0 : 20.0).Bounds(0, 1e3).Unit("1/s").Tunable("pid")
        .Doc(angle + " PID: derivative gain (filtered derivative of the error)");
    s.Real("N_" + angle, n, 50.0).Bounds(0, 1e4).Unit("1/s").Tunable("pid")
        .Doc(angle + " PID: derivative filter coefficient, pole at s = -N; needs N*dt < 2");
  }

  void Reset() {
    for (auto& p : pid_) p.Reset(0.0);
  }

  // Outputs in port order: U, then attitude_ref.
  static void Write(const Law& l, double* out) {
    for (int i = 0; i < 4; ++i) out[i] = l.U[i];
    for (int j = 0; j < 3; ++j) out[4 + j] = l.att_ref[j];
  }

  void Commit(const Law& l) {
    for (int j = 0; j < 3; ++j) pid_[j].Step(l.e_att[j]);
  }

  // The whole law from this sample's inputs and the committed PID histories; changes nothing.
  Law Compute(const double* in) const {
    Law l;
    const double phi = in[kAtt], theta = in[kAtt + 1], psi = in[kAtt + 2];

    // Altitude: zdd = -g + cos(theta) cos(phi) U1 / m.
    const double tilt = std::max(std::cos(phi) * std::cos(theta), min_cos_);
    const double U1_ref = m_ * (g_ + in[kAccRef + 2]) / tilt;
    const double du_z = mpc_z_.FirstMove(in[kPos + 2] - in[kPosRef + 2],
                                         in[kVel + 2] - in[kVelRef + 2], dt_ * tilt / m_);
    l.U[0] = Clamp(U1_ref + du_z, 0.0, bound_[0]);

    // x-y plane: xdd = u_x U1 / m, ydd = u_y U1 / m, with this sample's (saturated) U1.
    const double U1 = std::max(l.U[0], 1e-6);
    const double b_xy = dt_ * U1 / m_;
    const double ux = m_ * in[kAccRef] / U1 + mpc_xy_.FirstMove(in[kPos] - in[kPosRef], in[kVel] - in[kVelRef], b_xy);
    const double uy = m_ * in[kAccRef + 1] / U1 +
                      mpc_xy_.FirstMove(in[kPos + 1] - in[kPosRef + 1], in[kVel + 1] - in[kVelRef + 1], b_xy);

    // Eq. (122) at psi = psi_ref solved for the roll and pitch that give (ux, uy).
    const double psi_ref = in[kYawRef];
    const double sp = std::sin(psi_ref), cp = std::cos(psi_ref);
    const double phi_ref = Clamp(std::asin(Clamp(ux * sp - uy * cp, -1.0, 1.0)), -max_tilt_, max_tilt_);
    const double theta_ref =
        Clamp(std::asin(Clamp((ux * cp + uy * sp) / std::cos(phi_ref), -1.0, 1.0)), -max_tilt_, max_tilt_);
    l.att_ref[0] = phi_ref, l.att_ref[1] = theta_ref, l.att_ref[2] = psi_ref;

    // Attitude: eq. (125) with e = r - eta (ERRATA P2), then eq. (126) and the torque limits.
    l.e_att[0] = phi_ref - phi;
    l.e_att[1] = theta_ref - theta;
    l.e_att[2] = Wrap(psi_ref - psi);
    for (int j = 0; j < 3; ++j)
      l.U[j + 1] = Clamp(I_[j] * pid_[j].Evaluate(l.e_att[j]).saturated, -bound_[j + 1], bound_[j + 1]);
    return l;
  }

  // Parameters, bound one by one (the SDK binds scalar members).
  double Qz1_, Qz2_, Rz_, Gz1_, Gz2_, Qxy1_, Qxy2_, Rxy_, Gxy1_, Gxy2_;
  int Nc_, Np_;
  double Kp_theta_, Ki_theta_, Kd_theta_, N_theta_, Kp_psi_, Ki_psi_, Kd_psi_, N_psi_;
  double Kp_phi_, Ki_phi_, Kd_phi_, N_phi_, U1B_, U2B_, U3B_, U4B_;
  double dt_, m_, g_, Ix_, Iy_, Iz_, max_tilt_, min_cos_;
  // Built in DoInit.
  num::ErrorMpc mpc_z_, mpc_xy_;
  num::PidVelocity pid_[3];  // phi, theta, psi
  double I_[3], bound_[4];
};

CICADA_PLUGIN("mpc_pid", MpcPid)
