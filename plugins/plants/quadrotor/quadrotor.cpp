// Quadrotor plant: the full Newton-Euler model of thesis eqs. (72) + (76) in the physically
// consistent form of thesis/ERRATA.md (Q1-Q14), 12 states as eq. (79), gyroscopic coupling
// through Omega_r. The physics lives in cicada::numerics::quadrotor (quadrotor_model.hpp); this
// file is the adapter. Model, conventions and deviations: docs/quadrotor-model.md.
#include <cicada/plugin.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"

namespace q = cicada::numerics::quadrotor;

class Quadrotor : public cicada::Plant {
 public:
  static constexpr const char* kName = "quadrotor";

  static void Declare(cicada::Spec<Quadrotor>& s) {
    s.Summary(
        "Quadrotor, full Newton-Euler model (thesis eqs. 72 + 76, ERRATA Q1-Q14), '+' configuration, "
        "Euler Z-Y-X, z up; 12 states [x xd y yd z zd phi phid theta thetad psi psid] (eq. 79)");
    s.Input("U", 4, "N, N m")
        .Doc("input_mode = \"torques\": [U1 thrust N, U2 roll torque N m, U3 pitch torque N m, U4 yaw "
             "torque N m] (eq. 66, torques include the arm l); input_mode = \"rotor_speeds\": "
             "[W1 rear, W2 right, W3 front, W4 left] rad/s, clamped to [w_min, w_max]");
    s.Output("position", 3, "m")
        .Elements({"x", "y", "z"})
        .Doc("[x, y, z] in the inertial frame E (z up); state only")
        .SafeRange(-1e3, 1e3);
    s.Output("attitude", 3, "rad")
        .Elements({"phi", "theta", "psi"})
        .Doc("Euler angles Z-Y-X [phi roll, theta pitch, psi yaw]; state only. Roll or pitch beyond "
             "max_tilt ends the run as diverged (a crash)")
        .SafeRange(-1e3, 1e3);
    s.Output("velocity", 3, "m/s")
        .Elements({"xd", "yd", "zd"})
        .Doc("[xd, yd, zd] in the inertial frame E; state only")
        .SafeRange(-1e3, 1e3);
    s.Output("rates", 3, "rad/s")
        .Elements({"phid", "thetad", "psid"})
        .Doc("Euler-angle rates [phid, thetad, psid] (the model uses them in place of the body rates "
             "p, q, r, a retained approximation of the thesis); state only")
        .SafeRange(-1e3, 1e3);

    s.String("input_mode", &Quadrotor::input_mode_, "torques")
        .Choices({"torques", "rotor_speeds"})
        .Doc("what U carries: body thrust/torques U1..U4, or the four rotor speeds W1..W4 (eq. 66)");
    s.Boolean("saturate", &Quadrotor::saturate_, false)
        .Doc("torques mode only: apply the U that the rotor speeds clamped to [w_min, w_max] "
             "produce (the inverse of eq. 66), instead of U as given. Omega_r always comes from "
             "the clamped speeds");

    s.Real("m", &Quadrotor::m_, 1.0).Bounds(1e-6, 1e6).Unit("kg").Doc("mass (Table 11)");
    s.Real("g", &Quadrotor::g_, 9.81).Bounds(0, 100).Unit("m/s^2").Doc("gravitational acceleration (Table 11)");
    s.Real("l", &Quadrotor::l_, 0.24).Bounds(1e-6, 100).Unit("m").Doc("arm length, centre to rotor axis (Table 11)");
    s.Real("Ix", &Quadrotor::Ix_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("body inertia about x_B (Table 11)");
    s.Real("Iy", &Quadrotor::Iy_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("body inertia about y_B (Table 11)");
    s.Real("Iz", &Quadrotor::Iz_, 14.2e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("body inertia about z_B (Table 11)");
    s.Real("Jr", &Quadrotor::Jr_, 1.08e-6).Bounds(0, 1e3).Unit("kg m^2")
        .Doc("rotor inertia about its axis (Table 11); 0 removes the gyroscopic coupling");
    s.Real("b", &Quadrotor::b_, 54.2e-6).Bounds(1e-12, 1e3).Unit("N s^2").Doc("thrust coefficient F_i = b W_i^2 (Table 11)");
    s.Real("d", &Quadrotor::d_, 1.1e-6).Bounds(1e-12, 1e3).Unit("N m s^2").Doc("reaction-torque coefficient M_i = d W_i^2 (Table 11)");
    s.Real("Kx", &Quadrotor::Kx_, 0.048).Bounds(0, 1e3).Unit("N s/m")
        .Doc("translational drag on xd (Table 11; section 5.1 / Table 7 magnitude: 0.096)");
    s.Real("Ky", &Quadrotor::Ky_, 0.11).Bounds(0, 1e3).Unit("N s/m")
        .Doc("translational drag on yd (Table 11; Table 7 magnitude: 0.222)");
    s.Real("Kz", &Quadrotor::Kz_, 0.046).Bounds(0, 1e3).Unit("N s/m")
        .Doc("translational drag on zd (Table 11; Table 7 magnitude: 0.092)");
    s.Real("Kphi", &Quadrotor::Kphi_, 0.03).Bounds(0, 1e3).Unit("N m s/rad")
        .Doc("rotational drag on phid (Table 11; Table 7 magnitude: 0.06)");
    s.Real("Ktheta", &Quadrotor::Ktheta_, 0.03).Bounds(0, 1e3).Unit("N m s/rad")
        .Doc("rotational drag on thetad (Table 11; Table 7 magnitude: 0.06)");
    s.Real("Kpsi", &Quadrotor::Kpsi_, 0.01).Bounds(0, 1e3).Unit("N m s/rad")
        .Doc("rotational drag on psid (Table 11; Table 7 magnitude: 0.02)");
    s.Real("w_min", &Quadrotor::w_min_, 0.0).Bounds(0, 1e5).Unit("rad/s").Doc("lowest rotor speed");
    s.Real("w_max", &Quadrotor::w_max_, 400.0).Bounds(0, 1e5).Unit("rad/s")
        .Doc("highest rotor speed (not in the thesis; 400 rad/s gives 3.5 x the hover thrust of Table 11)");
    s.Real("max_tilt", &Quadrotor::max_tilt_, M_PI / 2).Bounds(1e-3, 1e3).Unit("rad")
        .Doc("|roll| or |pitch| beyond this ends the run as diverged (a crash for trajectory tracking); "
             "set it large to let the model tumble");

    s.Real("x0", &Quadrotor::x0_, 0.0).Bounds(-1e3, 1e3).Unit("m").Doc("initial x");
    s.Real("y0", &Quadrotor::y0_, 0.0).Bounds(-1e3, 1e3).Unit("m").Doc("initial y");
    s.Real("z0", &Quadrotor::z0_, 0.0).Bounds(-1e3, 1e3).Unit("m").Doc("initial z (up)");
    s.Real("psi0", &Quadrotor::psi0_, 0.0).Bounds(-1e3, 1e3).Unit("rad").Doc("initial yaw; the vehicle starts level and at rest");

    s.States(q::kStateSize);
    s.SampleTime(0.0);
    s.Integrator("arkode");
  }

  void DoConfigure() override {
    if (w_min_ > w_max_)
      throw std::invalid_argument("w_min (" + std::to_string(w_min_) + ") exceeds w_max (" +
                                  std::to_string(w_max_) + ")");
  }

  void DoInit(double, double* x0) override {
    if (w_min_ > w_max_) throw std::invalid_argument("w_min exceeds w_max");
    p_.m = m_; p_.g = g_; p_.l = l_;
    p_.Ix = Ix_; p_.Iy = Iy_; p_.Iz = Iz_; p_.Jr = Jr_; p_.b = b_; p_.d = d_;
    p_.Kx = Kx_; p_.Ky = Ky_; p_.Kz = Kz_; p_.Kphi = Kphi_; p_.Ktheta = Ktheta_; p_.Kpsi = Kpsi_;
    p_.w_min = w_min_; p_.w_max = w_max_;
    rotor_mode_ = input_mode_ == "rotor_speeds";
    for (int i = 0; i < q::kStateSize; ++i) x0[i] = 0.0;
    x0[q::kX] = x0_;
    x0[q::kY] = y0_;
    x0[q::kZ] = z0_;
    x0[q::kPsi] = psi0_;
  }

  void DoOutput(double, const double* x, const double*, double* y) override {
    if (std::fabs(x[q::kPhi]) > max_tilt_ || std::fabs(x[q::kTheta]) > max_tilt_)
      throw cicada::Discard("tilt beyond max_tilt (roll " + std::to_string(x[q::kPhi]) + ", pitch " +
                            std::to_string(x[q::kTheta]) + " rad): crashed");
    y[0] = x[q::kX]; y[1] = x[q::kY]; y[2] = x[q::kZ];
    y[3] = x[q::kPhi]; y[4] = x[q::kTheta]; y[5] = x[q::kPsi];
    y[6] = x[q::kXd]; y[7] = x[q::kYd]; y[8] = x[q::kZd];
    y[9] = x[q::kPhid]; y[10] = x[q::kThetad]; y[11] = x[q::kPsid];
  }

  void DoDerivatives(double, const double* x, const double* u, double* xdot) override {
    q::Input U;
    double omega_r;
    if (rotor_mode_) {
      const q::RotorSpeeds w = q::ClampRotorSpeeds(p_, {u[0], u[1], u[2], u[3]});
      U = q::InputsFromRotorSpeeds(p_, w);
      omega_r = q::ResidualRotorSpeed(w);
    } else {
      const q::Input given = {u[0], u[1], u[2], u[3]};
      const q::RotorSpeeds w = q::RotorSpeedsFromInputs(p_, given);
      omega_r = q::ResidualRotorSpeed(w);
      U = saturate_ ? q::InputsFromRotorSpeeds(p_, w) : given;
    }
    q::Derivatives(p_, x, U.data(), omega_r, xdot);
  }

 private:
  std::string input_mode_;
  bool saturate_ = false, rotor_mode_ = false;
  double m_, g_, l_, Ix_, Iy_, Iz_, Jr_, b_, d_;
  double Kx_, Ky_, Kz_, Kphi_, Ktheta_, Kpsi_;
  double w_min_, w_max_, max_tilt_;
  double x0_, y0_, z0_, psi0_;
  q::Params p_;
};

CICADA_PLUGIN("quadrotor", Quadrotor)
