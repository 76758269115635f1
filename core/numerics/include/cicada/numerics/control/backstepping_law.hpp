// Backstepping trajectory-tracking law for the quadrotor on the core reduced model (CRM, thesis
// eqs. 73-75 with ERRATA Q8/Q14): thesis section 5.1.2, eqs. (80)-(97), with the laws of eq. (97)
// corrected per ERRATA B1 (+k_{2i} z_{2i}), B2 (h_theta in U3) and B3 (h is an acceleration), and
// U2, U3 torque-valued (Q8). Desired roll and pitch come from the virtual controls Ux, Uy by
// eq. (83). Shared by the `backstepping` (h = 0) and `rbf_backstepping` (h from six RBF networks)
// controllers; the laws as implemented and every choice: docs/backstepping.md,
// docs/rbf-backstepping.md.
//
// Per channel i with reference r, measured x and gains (ka, kb) (eqs. 86-96, corrected):
//   z_a = r - x,  z_a' = r' - x',  v = r' + ka z_a,  z_b = v - x'
//   nu  = r'' + z_a + ka z_a' + kb z_b - h_i        (the commanded acceleration)
//   and the input solves nu = f_i + a_i U (CRM), i.e. U = (nu - f_i) / a_i,
// which gives the closed loop z_a' = -ka z_a + z_b, z_b' = -z_a - kb z_b and
// V' = -ka z_a^2 - kb z_b^2 when h_i is exact.
//
// Pure functions of their arguments: the discrete state (Memory) is passed in and out.
#pragma once

#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"

namespace cicada::numerics::backstepping {

// Layout of the law's input vector: the controller's input ports concatenated in declaration
// order (position_ref 3, velocity_ref 3, acceleration_ref 3, yaw_ref 1, position 3, attitude 3,
// velocity 3, rates 3).
enum InputIndex : int {
  kPosRef = 0, kVelRef = 3, kAccRef = 6, kYawRef = 9,
  kPos = 10, kAtt = 13, kVel = 16, kRates = 19, kNumInputs = 22,
};

// How the attitude laws get the derivatives of the desired angles phi_d, theta_d, psi_d.
enum class AngleDerivatives : int {
  kZero = 0,                 // both zero
  kRate = 1,                 // backward difference of the angle at the controller rate; acceleration 0
  kRateAndAcceleration = 2,  // both by backward differences
};

struct Settings {
  double k[12] = {3.0, 3.0, 3.0, 3.0, 5.0, 5.0, 4.0, 4.0, 4.0, 4.0, 2.0, 2.0};  // k1..k12
  double dt = 0.1;                                       // sample period [s]
  AngleDerivatives derivatives = AngleDerivatives::kRate;
  // Model parameters (m, g, l, Ix, Iy, Iz, Jr, b, d; drag unused). For the Omega_r estimate from
  // the last U the caller sets w_min = 0 and w_max large (no clamp).
  quadrotor::Params model;
  double u1_min = 0.0, u1_max = 34.7;  // thrust limits [N]
  double torque_max = 2.08;            // |U2|, |U3| [N m]
  double yaw_torque_max = 0.35;        // |U4| [N m]
  double max_tilt = 0.5;               // desired roll and pitch clamp [rad]
  double min_tilt_cos = 0.2;           // floor of cos(phi) cos(theta) in the U1 law
};

// Discrete state: the last desired angles and their differenced rates, and Omega_r of the last U.
struct Memory {
  double ang[3] = {0, 0, 0};
  double rate[3] = {0, 0, 0};
  int samples = 0;
  double omega_r = 0.0;
};

// Commanded acceleration of one channel (eqs. 86-96, ERRATA B1/B3), error e = r - x.
double CommandedAcceleration(double e, double r_d, double r_dd, double x_d, double ka, double kb,
                             double h);

// One sample of the six laws of eq. (97), corrected. in: kNumInputs values (InputIndex);
// h = [h_x h_y h_z h_phi h_theta h_psi], the uncertainty estimate as accelerations (m/s^2,
// rad/s^2; zero for standard backstepping); mem: the state after the previous sample. Writes
// U = [U1 N, U2, U3, U4 N m] (each clamped to its limit) and the state after this sample.
void Law(const Settings& s, const double* in, const quadrotor::Vector6& h, const Memory& mem,
         double* U, Memory* next);

}  // namespace cicada::numerics::backstepping
