#include "cicada/numerics/control/backstepping_law.hpp"

#include <algorithm>
#include <cmath>

namespace cicada::numerics::backstepping {

namespace q = cicada::numerics::quadrotor;

namespace {

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

double WrapPi(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

double CommandedAcceleration(double e, double r_d, double r_dd, double x_d, double ka, double kb,
                             double h) {
  const double e_d = r_d - x_d;          // z_a'
  const double zb = r_d + ka * e - x_d;  // z_b = v - x'
  return r_dd + e + ka * e_d + kb * zb - h;
}

void Law(const Settings& s, const double* in, const q::Vector6& h, const Memory& mem, double* U,
         Memory* next) {
  const double* k = s.k;
  const double m = s.model.m;
  q::Vector6 X, Xd;
  X << in[kPos], in[kPos + 1], in[kPos + 2], in[kAtt], in[kAtt + 1], in[kAtt + 2];
  Xd << in[kVel], in[kVel + 1], in[kVel + 2], in[kRates], in[kRates + 1], in[kRates + 2];
  const q::Vector6 f = q::CrmF(s.model, X, Xd, mem.omega_r);
  const q::Matrix64 a = q::CrmA(s.model, X);

  // Altitude: zdd = f_z + (cphi cth / m) U1 + h_z  ->  U1.
  const double nu_z = CommandedAcceleration(in[kPosRef + 2] - X[2], in[kVelRef + 2],
                                            in[kAccRef + 2], Xd[2], k[4], k[5], h[2]);
  const double a_z = std::max(a(2, 0) * m, s.min_tilt_cos) / m;
  const double U1 = Clamp((nu_z - f[2]) / a_z, s.u1_min, s.u1_max);

  // Position: xdd = U1 Ux / m + h_x (eq. 84 with B3)  ->  Ux, Uy (eq. 96 corrected).
  const double nu_x = CommandedAcceleration(in[kPosRef] - X[0], in[kVelRef], in[kAccRef], Xd[0],
                                            k[0], k[1], h[0]);
  const double nu_y = CommandedAcceleration(in[kPosRef + 1] - X[1], in[kVelRef + 1],
                                            in[kAccRef + 1], Xd[1], k[2], k[3], h[1]);
  const double U1_safe = std::max(U1, 1e-6);
  const double Ux = m * nu_x / U1_safe, Uy = m * nu_y / U1_safe;

  // Desired angles, eq. (83), clamped to the tilt limit.
  const double psi_d = in[kYawRef];
  const double sp = std::sin(psi_d), cp = std::cos(psi_d);
  const double phi_d =
      Clamp(std::asin(Clamp(Ux * sp - Uy * cp, -1.0, 1.0)), -s.max_tilt, s.max_tilt);
  const double theta_d = Clamp(std::asin(Clamp((Ux * cp + Uy * sp) / std::cos(phi_d), -1.0, 1.0)),
                               -s.max_tilt, s.max_tilt);
  const double ang[3] = {phi_d, theta_d, psi_d};

  // Their derivatives at the controller rate (backward differences) or zero.
  const int mode = static_cast<int>(s.derivatives);
  double rate[3] = {0, 0, 0}, acc[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    if (mode >= 1 && mem.samples >= 1) {
      const double dang = i == 2 ? WrapPi(ang[i] - mem.ang[i]) : ang[i] - mem.ang[i];
      rate[i] = dang / s.dt;
    }
    if (mode >= 2 && mem.samples >= 2) acc[i] = (rate[i] - mem.rate[i]) / s.dt;
  }

  // Attitude and heading: eta_dd = f + U / I + h (Q8: torques; B2: h_theta in U3)  ->  U2..U4.
  double tau[3];
  for (int i = 0; i < 3; ++i) {
    double e = ang[i] - X[3 + i];
    if (i == 2) e = WrapPi(e);
    const double nu = CommandedAcceleration(e, rate[i], acc[i], Xd[3 + i], k[6 + 2 * i],
                                            k[7 + 2 * i], h[3 + i]);
    tau[i] = (nu - f[3 + i]) / a(3 + i, 1 + i);
  }
  U[0] = U1;
  U[1] = Clamp(tau[0], -s.torque_max, s.torque_max);
  U[2] = Clamp(tau[1], -s.torque_max, s.torque_max);
  U[3] = Clamp(tau[2], -s.yaw_torque_max, s.yaw_torque_max);

  for (int i = 0; i < 3; ++i) {
    next->ang[i] = ang[i];
    next->rate[i] = rate[i];
  }
  next->samples = mem.samples + 1;
  const q::RotorSpeeds w = q::RotorSpeedsFromInputs(s.model, {U[0], U[1], U[2], U[3]});
  next->omega_r = q::ResidualRotorSpeed(w);
}

}  // namespace cicada::numerics::backstepping
