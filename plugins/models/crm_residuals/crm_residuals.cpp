// Targets of the RBF-backstepping uncertainty networks, thesis eq. (98) in the convention of
// thesis/ERRATA.md B3 (h is an acceleration): h = Xdd - f(X, Xd) - a(X) U, per axis
// x, y, z, phi, theta, psi, with f and a of the CRM (eqs. 74-75 corrected, ERRATA Q14).
//
// How Xdd is obtained: the plant does not output accelerations, so this block evaluates them from
// the plant's state and input with the full model (eqs. 72 + 76, cicada::numerics::quadrotor::
// Derivatives) and the plant's parameters. Xdd is then the exact acceleration of the simulated
// plant at the sampled instant, not a differentiated measurement, and h = Xdd_full - f - a U is
// eq. (98) without differentiation noise and without delay (for the quadrotor plant in torques
// mode without saturation it equals the drag terms, DragAccelerations). The parameters must be the
// plant's. Omega_r comes from U through the inverse mixing clamped to [w_min, w_max], as in the
// plant. Protocol: docs/rbf-backstepping-data.md.
#include <cicada/plugin.hpp>

#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"

namespace q = cicada::numerics::quadrotor;

class CrmResiduals : public cicada::Model {
 public:
  static constexpr const char* kName = "crm_residuals";

  static void Declare(cicada::Spec<CrmResiduals>& s) {
    s.Summary(
        "Eq. (98) targets h = Xdd - f - aU (ERRATA B3, Q14) from the quadrotor's state and input, Xdd by "
        "the full model; plus the two states of each axis as network inputs");
    s.Input("position", 3, "m").Doc("[x, y, z] from the plant");
    s.Input("attitude", 3, "rad").Doc("[phi, theta, psi] from the plant");
    s.Input("velocity", 3, "m/s").Doc("[xd, yd, zd] from the plant");
    s.Input("rates", 3, "rad/s").Doc("[phid, thetad, psid] from the plant");
    s.Input("U", 4, "N|N m").Doc("the plant's input [U1 N, U2..U4 N m] (torques mode)");
    s.Output("h", 6, "m/s^2|rad/s^2")
        .Doc("[h_x, h_y, h_z] m/s^2 and [h_phi, h_theta, h_psi] rad/s^2: full-model acceleration minus "
             "the CRM's f + a U");
    s.Output("axis_states", 12, "m|m/s|rad|rad/s")
        .Doc("each axis's two states: [x, xd, y, yd, z, zd, phi, phid, theta, thetad, psi, psid] "
             "(the state order of eq. 79); the inputs of h_x are entries 0 and 1, and so on");

    s.Real("m", &CrmResiduals::m_, 1.0).Bounds(1e-6, 1e6).Unit("kg").Doc("mass (Table 11)");
    s.Real("g", &CrmResiduals::g_, 9.81).Bounds(0, 100).Unit("m/s^2").Doc("gravity (Table 11)");
    s.Real("l", &CrmResiduals::l_, 0.24).Bounds(1e-6, 100).Unit("m").Doc("arm length (Table 11)");
    s.Real("Ix", &CrmResiduals::Ix_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("Table 11");
    s.Real("Iy", &CrmResiduals::Iy_, 8e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("Table 11");
    s.Real("Iz", &CrmResiduals::Iz_, 14.2e-3).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("Table 11");
    s.Real("Jr", &CrmResiduals::Jr_, 1.08e-6).Bounds(0, 1e3).Unit("kg m^2").Doc("rotor inertia (Table 11)");
    s.Real("b", &CrmResiduals::b_, 54.2e-6).Bounds(1e-12, 1e3).Unit("N s^2").Doc("thrust coefficient");
    s.Real("d", &CrmResiduals::d_, 1.1e-6).Bounds(1e-12, 1e3).Unit("N m s^2").Doc("reaction-torque coefficient");
    s.Real("Kx", &CrmResiduals::Kx_, 0.096).Bounds(0, 1e3).Unit("N s/m").Doc("plant drag (default Table 7 magnitude)");
    s.Real("Ky", &CrmResiduals::Ky_, 0.222).Bounds(0, 1e3).Unit("N s/m").Doc("plant drag (Table 7 magnitude)");
    s.Real("Kz", &CrmResiduals::Kz_, 0.092).Bounds(0, 1e3).Unit("N s/m").Doc("plant drag (Table 7 magnitude)");
    s.Real("Kphi", &CrmResiduals::Kphi_, 0.06).Bounds(0, 1e3).Unit("N m s/rad").Doc("plant drag (Table 7 magnitude)");
    s.Real("Ktheta", &CrmResiduals::Ktheta_, 0.06).Bounds(0, 1e3).Unit("N m s/rad").Doc("plant drag (Table 7 magnitude)");
    s.Real("Kpsi", &CrmResiduals::Kpsi_, 0.02).Bounds(0, 1e3).Unit("N m s/rad").Doc("plant drag (Table 7 magnitude)");
    s.Real("w_min", &CrmResiduals::w_min_, 0.0).Bounds(0, 1e5).Unit("rad/s").Doc("as the plant");
    s.Real("w_max", &CrmResiduals::w_max_, 400.0).Bounds(0, 1e5).Unit("rad/s").Doc("as the plant");
    s.SampleTime(0.0);
  }

  void DoInit(double, double*) override {
    p_ = q::Params{};
    p_.m = m_;
    p_.g = g_;
    p_.l = l_;
    p_.Ix = Ix_;
    p_.Iy = Iy_;
    p_.Iz = Iz_;
    p_.Jr = Jr_;
    p_.b = b_;
    p_.d = d_;
    p_.Kx = Kx_;
    p_.Ky = Ky_;
    p_.Kz = Kz_;
    p_.Kphi = Kphi_;
    p_.Ktheta = Ktheta_;
    p_.Kpsi = Kpsi_;
    p_.w_min = w_min_;
    p_.w_max = w_max_;
  }

  void DoOutput(double, const double*, const double* in, double* y) override {
    // in = [x y z | phi theta psi | xd yd zd | phid thetad psid | U1..U4]
    const double* pos = in;
    const double* att = in + 3;
    const double* vel = in + 6;
    const double* rat = in + 9;
    const q::Input U = {in[12], in[13], in[14], in[15]};
    q::Vector6 X, Xd;
    for (int i = 0; i < 3; ++i) {
      X(i) = pos[i]; X(3 + i) = att[i];
      Xd(i) = vel[i]; Xd(3 + i) = rat[i];
    }
    const q::State x = q::JoinState(X, Xd);
    const double omega_r = q::ResidualRotorSpeed(q::RotorSpeedsFromInputs(p_, U));
    const q::State xdot = q::Derivatives(p_, x, U, omega_r);
    Eigen::Matrix<double, 4, 1> u;
    u << U[0], U[1], U[2], U[3];
    const q::Vector6 crm = q::CrmF(p_, X, Xd, omega_r) + q::CrmA(p_, X) * u;
    for (int i = 0; i < 6; ++i) {
      y[i] = xdot[2 * i + 1] - crm(i);   // Xdd of axis i sits at odd state-derivative indices
      y[6 + 2 * i] = X(i);
      y[7 + 2 * i] = Xd(i);
    }
  }

 private:
  double m_, g_, l_, Ix_, Iy_, Iz_, Jr_, b_, d_, Kx_, Ky_, Kz_, Kphi_, Ktheta_, Kpsi_, w_min_, w_max_;
  q::Params p_;
};

CICADA_PLUGIN("crm_residuals", CrmResiduals)
