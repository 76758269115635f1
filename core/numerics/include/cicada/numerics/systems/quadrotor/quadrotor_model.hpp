// Quadrotor rigid-body model of thesis sections 4.3, 5.1.1 and 5.2.1, in the physically consistent
// form of thesis/ERRATA.md (Q1-Q14); the model as implemented, the conventions and every deviation
// are in docs/quadrotor-model.md.
//
// Conventions (ERRATA preamble):
//   * frames E and B right-handed, z up, gravity -g e_z; body x_B forward, y_B to port (Q1);
//   * Euler angles Z-Y-X, R = Rz(psi) Ry(theta) Rx(phi) maps body to inertial (Q2);
//   * "+" configuration: rotor 1 rear (-l x_B), 3 front (+l x_B), 4 left (+l y_B), 2 right
//     (-l y_B); rotors 1, 3 spin clockwise, 2, 4 counter-clockwise seen from above;
//   * U1 total thrust [N]; U2, U3, U4 body torques [N m] that already include the arm l (Q8).
//
// State vector (eq. 79), 12 entries:
//   x = [x, xd, y, yd, z, zd, phi, phid, theta, thetad, psi, psid]
//        0  1   2  3   4  5   6    7     8      9       10   11
//
// Full model (eqs. 72 + 76, with Q5-Q9; retained approximations: Euler-angle rates stand in for
// the body rates p, q, r, and translational drag acts on the inertial velocities):
//   xdd     = (cphi sth cpsi + sphi spsi) U1/m            - Kx xd/m
//   ydd     = (cphi sth spsi - sphi cpsi) U1/m            - Ky yd/m
//   zdd     =  cphi cth U1/m - g                          - Kz zd/m
//   phidd   = thd psid (Iy-Iz)/Ix + Jr thd Wr/Ix + U2/Ix  - Kphi phid/Ix
//   thdd    = phid psid (Iz-Ix)/Iy - Jr phid Wr/Iy + U3/Iy - Ktheta thd/Iy
//   psidd   = phid thd (Ix-Iy)/Iz + U4/Iz                 - Kpsi psid/Iz
// with Wr = Omega_r = W1 - W2 + W3 - W4 (Q10).
//
// Everything here is a pure function of its arguments: no state, thread-safe.
#pragma once

#include <array>

#include <Eigen/Core>

namespace cicada::numerics::quadrotor {

// Indices into the 12-state vector of eq. (79).
enum StateIndex : int {
  kX = 0, kXd = 1, kY = 2, kYd = 3, kZ = 4, kZd = 5,
  kPhi = 6, kPhid = 7, kTheta = 8, kThetad = 9, kPsi = 10, kPsid = 11,
};
constexpr int kStateSize = 12;
constexpr int kInputSize = 4;

using State = std::array<double, kStateSize>;
using Input = std::array<double, kInputSize>;       // [U1 N, U2 N m, U3 N m, U4 N m]
using RotorSpeeds = std::array<double, 4>;          // [W1..W4] rad/s (magnitudes, >= 0)

// Physical parameters; defaults are thesis Table 11 (units corrected per ERRATA Q12).
// The section-5.1 experiments use Table 11's physical values with Table 7's drag magnitudes
// (ERRATA Q13): see Table7Drag(). The reference [153] the thesis cites for section 5.1 is not
// available.
struct Params {
  double m = 1.0;          // mass [kg]
  double g = 9.81;         // gravitational acceleration [m/s^2]
  double l = 0.24;         // arm length, centre of mass to rotor axis [m]
  double Ix = 8e-3;        // body inertia about x_B [kg m^2]
  double Iy = 8e-3;        // body inertia about y_B [kg m^2]
  double Iz = 14.2e-3;     // body inertia about z_B [kg m^2]
  double Jr = 1.08e-6;     // rotor inertia about its axis [kg m^2]
  double b = 54.2e-6;      // thrust coefficient, F_i = b W_i^2 [N s^2]
  double d = 1.1e-6;       // reaction-torque coefficient, M_i = d W_i^2 [N m s^2]
  double Kx = 0.048;       // translational drag [N s/m]
  double Ky = 0.11;
  double Kz = 0.046;
  double Kphi = 0.03;      // rotational drag [N m s/rad]
  double Ktheta = 0.03;
  double Kpsi = 0.01;
  double w_min = 0.0;      // rotor speed limits [rad/s], used by RotorSpeedsFromInputs
  double w_max = 400.0;
};

// Table 11 parameters with Table 7's drag coefficients taken as magnitudes (ERRATA Q13):
// Kx 0.096, Ky 0.222, Kz 0.092, Kphi = Ktheta 0.06, Kpsi 0.02.
Params Table7Drag();
// The same parameters with every drag coefficient set to zero (the CRM's plant, eq. 72).
Params WithoutDrag(Params p);

// --- Kinematics -------------------------------------------------------------------------------

// Body-to-inertial rotation R = Rz(psi) Ry(theta) Rx(phi), eq. (60) corrected (ERRATA Q2).
Eigen::Matrix3d RotationMatrix(double phi, double theta, double psi);
// Third column of R: the inertial direction of the thrust (unit vector), ERRATA Q2/Q7.
Eigen::Vector3d ThrustDirection(double phi, double theta, double psi);
// Z-Y-X rate kinematics eta_dot = Rr(eta) Omega_body, eq. (61) corrected (ERRATA Q3). Singular at
// cos(theta) = 0. Documentation only: the model uses the retained approximation (a).
Eigen::Matrix3d EulerRateMatrix(double phi, double theta);

// --- Rotor mixing (eq. 66, ERRATA Q8, Q10, Q11) --------------------------------------------------

// U1 = b sum W_i^2, U2 = l b (W4^2 - W2^2), U3 = l b (W1^2 - W3^2), U4 = d (W1^2 - W2^2 + W3^2 - W4^2).
Input InputsFromRotorSpeeds(const Params& p, const RotorSpeeds& w);
// Omega_r = W1 - W2 + W3 - W4 (the sign pattern of U4, ERRATA Q10).
double ResidualRotorSpeed(const RotorSpeeds& w);
// Inverse of eq. (66): the squared speeds solving it exactly, before any clamping (may be < 0
// for inputs no rotor set can produce).
std::array<double, 4> SquaredRotorSpeedsFromInputs(const Params& p, const Input& u);
// Rotor speeds for U: the exact inverse, with each squared speed clamped to [w_min^2, w_max^2].
// When no clamp is active, InputsFromRotorSpeeds(p, RotorSpeedsFromInputs(p, u)) == u.
RotorSpeeds RotorSpeedsFromInputs(const Params& p, const Input& u);
// Clamp each speed to [w_min, w_max].
RotorSpeeds ClampRotorSpeeds(const Params& p, const RotorSpeeds& w);

// --- Full model (eqs. 72 + 76) --------------------------------------------------------------------

// xdot = f(x, U, Omega_r) of the 12-state full model; drag as set in p (zero drag gives the CRM).
void Derivatives(const Params& p, const double* x, const double* u, double omega_r, double* xdot);
State Derivatives(const Params& p, const State& x, const Input& u, double omega_r);

// Hover equilibrium input: U = [m g, 0, 0, 0] (attitude level, rates zero); with it every
// derivative of a state at rest with phi = theta = 0 is zero, any heading and position.
Input HoverInput(const Params& p);

// Energy of the drag-free model: 0.5 m |v|^2 + m g z + 0.5 (Ix phid^2 + Iy thd^2 + Iz psid^2)
// (with the retained approximation (a), the rotational term uses the Euler-angle rates).
double TranslationalEnergy(const Params& p, const State& x);
double RotationalEnergy(const Params& p, const State& x);

// --- Core reduced model, CRM (eqs. 73-75 corrected, ERRATA Q14) -------------------------------------
//   Xdd = f(X, Xd) + a(X) U,   X = [x, y, z, phi, theta, psi]
// f of eq. (74) (gravity, Euler coupling, rotor gyroscopic term), a of eq. (75) with the
// torque-valued U2..U4 (ERRATA Q8: 1/Ix, 1/Iy, 1/Iz, not l/Ix, l/Iy).
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix64 = Eigen::Matrix<double, 6, 4>;

Vector6 CrmF(const Params& p, const Vector6& X, const Vector6& Xd, double omega_r);
Matrix64 CrmA(const Params& p, const Vector6& X);
// f_full of eq. (76) corrected (Q5): CrmF plus the linear drag terms -K Xd / (m or I).
Vector6 FullF(const Params& p, const Vector6& X, const Vector6& Xd, double omega_r);
// Drag terms alone, FullF - CrmF: the uncertainty h a CRM-based controller sees (eqs. 77, 98).
Vector6 DragAccelerations(const Params& p, const Vector6& Xd);

// Split a 12-state into X (positions and angles) and Xd (their rates), and back.
void SplitState(const State& x, Vector6* X, Vector6* Xd);
State JoinState(const Vector6& X, const Vector6& Xd);

}  // namespace cicada::numerics::quadrotor
