// Quadrotor model (quadrotor_model.hpp) against references written independently of it: the
// rotation as a product of Eigen angle-axis rotations, Euler's equation in vector form with the
// rotor momentum as a cross product, the mixing of eq. (66) as a 4x4 linear solve, and a
// Dormand-Prince 5(4) adaptive integrator written here. See docs/quadrotor-model.md.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"

namespace q = cicada::numerics::quadrotor;

namespace {

using Vec12 = std::array<double, 12>;
using Rhs = std::function<void(const double* x, double* xdot)>;

// --- Independent reference model -------------------------------------------------------------

Eigen::Matrix3d ReferenceRotation(double phi, double theta, double psi) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return (AngleAxisd(psi, Vector3d::UnitZ()) * AngleAxisd(theta, Vector3d::UnitY()) *
          AngleAxisd(phi, Vector3d::UnitX()))
      .toRotationMatrix();
}

// Mixing matrix of eq. (66): U = M [W1^2 .. W4^2].
Eigen::Matrix4d MixingMatrix(const q::Params& p) {
  Eigen::Matrix4d M;
  M << p.b, p.b, p.b, p.b,
       0, -p.l * p.b, 0, p.l * p.b,
       p.l * p.b, 0, -p.l * p.b, 0,
       p.d, -p.d, p.d, -p.d;
  return M;
}

// Rotor speeds for U by a linear solve of eq. (66) (no clamping; U must be reachable).
std::array<double, 4> ReferenceSpeeds(const q::Params& p, const q::Input& u) {
  const Eigen::Vector4d s = MixingMatrix(p).fullPivLu().solve(Eigen::Vector4d(u[0], u[1], u[2], u[3]));
  return {std::sqrt(std::max(0.0, s[0])), std::sqrt(std::max(0.0, s[1])), std::sqrt(std::max(0.0, s[2])),
          std::sqrt(std::max(0.0, s[3]))};
}

// Newton-Euler in vector form, with the retained approximations (Euler-angle rates as omega,
// drag on inertial velocity). Rotors 1, 3 spin clockwise seen from above, so their momentum
// points along -z_B: h = -Jr Omega_r e_z, Omega_r = W1 - W2 + W3 - W4.
void ReferenceRhs(const q::Params& p, const q::Input& u, double omega_r, const double* x, double* xdot) {
  const Eigen::Vector3d v(x[1], x[3], x[5]);
  const Eigen::Vector3d w(x[7], x[9], x[11]);
  const Eigen::Matrix3d R = ReferenceRotation(x[6], x[8], x[10]);
  const Eigen::Vector3d Kt(p.Kx, p.Ky, p.Kz), Kr(p.Kphi, p.Ktheta, p.Kpsi);
  const Eigen::Vector3d I(p.Ix, p.Iy, p.Iz);
  const Eigen::Vector3d acc = (R * Eigen::Vector3d::UnitZ() * u[0] - Kt.cwiseProduct(v)) / p.m -
                              p.g * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d h_rotors = -p.Jr * omega_r * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d tau(u[1], u[2], u[3]);
  const Eigen::Vector3d wdot =
      (-w.cross(I.cwiseProduct(w)) - w.cross(h_rotors) + tau - Kr.cwiseProduct(w)).cwiseQuotient(I);
  for (int i = 0; i < 3; ++i) {
    xdot[2 * i] = v[i];
    xdot[2 * i + 1] = acc[i];
    xdot[6 + 2 * i] = w[i];
    xdot[6 + 2 * i + 1] = wdot[i];
  }
}

// --- Integrators -------------------------------------------------------------------------------

void Rk4(const Rhs& f, double* x, double h, long steps) {
  double k1[12], k2[12], k3[12], k4[12], t[12];
  for (long s = 0; s < steps; ++s) {
    f(x, k1);
    for (int i = 0; i < 12; ++i) t[i] = x[i] + 0.5 * h * k1[i];
    f(t, k2);
    for (int i = 0; i < 12; ++i) t[i] = x[i] + 0.5 * h * k2[i];
    f(t, k3);
    for (int i = 0; i < 12; ++i) t[i] = x[i] + h * k3[i];
    f(t, k4);
    for (int i = 0; i < 12; ++i) x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

// Dormand-Prince 5(4) with local extrapolation and a standard step-size controller, over [0, T].
int DormandPrince(const Rhs& f, double* x, double T, double rtol, double atol) {
  static const double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
  static const double a21 = 1. / 5;
  static const double a31 = 3. / 40, a32 = 9. / 40;
  static const double a41 = 44. / 45, a42 = -56. / 15, a43 = 32. / 9;
  static const double a51 = 19372. / 6561, a52 = -25360. / 2187, a53 = 64448. / 6561, a54 = -212. / 729;
  static const double a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247, a64 = 49. / 176,
                      a65 = -5103. / 18656;
  static const double b1 = 35. / 384, b3 = 500. / 1113, b4 = 125. / 192, b5 = -2187. / 6784, b6 = 11. / 84;
  static const double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920, e5 = -17253. / 339200,
                      e6 = 22. / 525, e7 = -1. / 40;
  (void)c2; (void)c3; (void)c4; (void)c5;
  double k1[12], k2[12], k3[12], k4[12], k5[12], k6[12], k7[12], y[12], xn[12];
  double t = 0, h = 1e-4;
  int accepted = 0;
  f(x, k1);
  while (t < T) {
    if (t + h > T) h = T - t;
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h * a21 * k1[i];
    f(y, k2);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
    f(y, k3);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    f(y, k4);
    for (int i = 0; i < 12; ++i) y[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    f(y, k5);
    for (int i = 0; i < 12; ++i)
      y[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    f(y, k6);
    for (int i = 0; i < 12; ++i) xn[i] = x[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    f(xn, k7);
    double err = 0;
    for (int i = 0; i < 12; ++i) {
      const double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      const double sc = atol + rtol * std::max(std::fabs(x[i]), std::fabs(xn[i]));
      err = std::max(err, std::fabs(e) / sc);
    }
    if (err <= 1.0) {
      t += h;
      for (int i = 0; i < 12; ++i) { x[i] = xn[i]; k1[i] = k7[i]; }  // FSAL
      ++accepted;
    }
    const double fac = err == 0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
    h *= fac;
  }
  return accepted;
}

q::State RandomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-5, 5), vel(-3, 3), ang(-1.2, 1.2), rate(-4, 4);
  return {pos(rng), vel(rng), pos(rng), vel(rng), pos(rng), vel(rng),
          ang(rng), rate(rng), ang(rng), rate(rng), 3 * ang(rng), rate(rng)};
}

}  // namespace

TEST_CASE("quadrotor: hover is an equilibrium, with either drag set, any position and heading") {
  for (const q::Params& p : {q::Params{}, q::Table7Drag(), q::WithoutDrag(q::Params{})}) {
    const q::Input U = q::HoverInput(p);
    CHECK(U[0] == doctest::Approx(p.m * p.g));
    // The plugin's path in torques mode: Omega_r from the rotor speeds for U.
    const q::RotorSpeeds w = q::RotorSpeedsFromInputs(p, U);
    const double wh = std::sqrt(p.m * p.g / (4 * p.b));
    for (double wi : w) CHECK(wi == doctest::Approx(wh).epsilon(1e-14));
    CHECK(q::ResidualRotorSpeed(w) == doctest::Approx(0.0));
    for (double psi : {0.0, 0.7, -2.5}) {
      q::State x{};
      x[q::kX] = 3.0; x[q::kY] = -2.0; x[q::kZ] = 10.0; x[q::kPsi] = psi;
      const q::State xdot = q::Derivatives(p, x, U, q::ResidualRotorSpeed(w));
      for (double v : xdot) CHECK(std::fabs(v) < 1e-14);
      // The plugin's rotor-speed path gives the same equilibrium.
      const q::State xdot2 = q::Derivatives(p, x, q::InputsFromRotorSpeeds(p, {wh, wh, wh, wh}), 0.0);
      for (double v : xdot2) CHECK(std::fabs(v) < 1e-12);
    }
  }
  // Table 11: hover at 212.7 rad/s per rotor, well inside the default w_max of 400 rad/s.
  CHECK(std::sqrt(9.81 / (4 * 54.2e-6)) == doctest::Approx(212.72).epsilon(1e-4));
}

TEST_CASE("quadrotor: R is Rz Ry Rx in SO(3) and its third column is the thrust direction (Q2, Q7)") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> a(-3.2, 3.2);
  for (int k = 0; k < 200; ++k) {
    const double phi = a(rng), theta = a(rng), psi = a(rng);
    const Eigen::Matrix3d R = q::RotationMatrix(phi, theta, psi);
    CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(R.determinant() == doctest::Approx(1.0).epsilon(1e-14));
    CHECK((R - ReferenceRotation(phi, theta, psi)).cwiseAbs().maxCoeff() < 1e-14);
    const Eigen::Vector3d n = q::ThrustDirection(phi, theta, psi);
    CHECK((n - R.col(2)).cwiseAbs().maxCoeff() < 1e-15);
    CHECK(n.norm() == doctest::Approx(1.0).epsilon(1e-14));
    // The model's thrust acceleration (drag and gravity off) is R e_z U1/m: norm U1/m.
    q::Params p = q::WithoutDrag(q::Params{});
    p.g = 0;
    q::State x{};
    x[q::kPhi] = phi; x[q::kTheta] = theta; x[q::kPsi] = psi;
    const q::State xd = q::Derivatives(p, x, {7.0, 0, 0, 0}, 0.0);
    const Eigen::Vector3d acc(xd[q::kXd], xd[q::kYd], xd[q::kZd]);
    CHECK((acc - 7.0 / p.m * R.col(2)).cwiseAbs().maxCoeff() < 1e-14);
  }
  // The printed eq. (60) is not a rotation (ERRATA Q2): at (0.3, 0.2, 0.5) max |R^T R - I| = 0.79.
  const double f = 0.3, t = 0.2, s = 0.5;
  Eigen::Matrix3d P;
  P << std::cos(t) * std::cos(s), std::sin(f) * std::sin(t) * std::cos(s) - std::cos(f) * std::sin(s),
      std::cos(f) * std::sin(t) * std::cos(s) - std::sin(f) * std::sin(s),
      std::cos(t) * std::sin(s), std::sin(f) * std::sin(t) * std::sin(s) - std::cos(f) * std::cos(s),
      std::cos(f) * std::sin(t) * std::sin(s) - std::sin(f) * std::cos(s),
      -std::sin(t), std::sin(f) * std::cos(t), std::cos(f) * std::cos(t);
  CHECK((P.transpose() * P - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() == doctest::Approx(0.79).epsilon(0.01));
}

TEST_CASE("quadrotor: Euler-rate matrix (Q3) maps body rates to the Z-Y-X angle rates") {
  // Numerical check: R(eta + eta_dot dt) ~ R(eta) exp([omega]x dt) with omega body rates.
  const double phi = 0.3, theta = -0.4, psi = 1.1, dt = 1e-7;
  const Eigen::Vector3d omega(0.5, -0.8, 0.3);
  const Eigen::Vector3d etad = q::EulerRateMatrix(phi, theta) * omega;
  const Eigen::Matrix3d R0 = q::RotationMatrix(phi, theta, psi);
  const Eigen::Matrix3d R1 = q::RotationMatrix(phi + etad[0] * dt, theta + etad[1] * dt, psi + etad[2] * dt);
  const Eigen::Matrix3d W = R0.transpose() * (R1 - R0) / dt;  // ~ skew(omega)
  CHECK(W(2, 1) == doctest::Approx(omega[0]).epsilon(1e-5));
  CHECK(W(0, 2) == doctest::Approx(omega[1]).epsilon(1e-5));
  CHECK(W(1, 0) == doctest::Approx(omega[2]).epsilon(1e-5));
}

TEST_CASE("quadrotor: the model equals an independent vector-form Newton-Euler right-hand side") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> du(-0.02, 0.02), dw(-500, 500);
  for (const q::Params& p : {q::Params{}, q::Table7Drag()}) {
    for (int k = 0; k < 200; ++k) {
      const q::State x = RandomState(rng);
      const q::Input u = {p.m * p.g * (1 + 5 * du(rng)), du(rng), du(rng), du(rng)};
      const double wr = dw(rng);
      double ref[12];
      ReferenceRhs(p, u, wr, x.data(), ref);
      const q::State got = q::Derivatives(p, x, u, wr);
      for (int i = 0; i < 12; ++i) CHECK(got[i] == doctest::Approx(ref[i]).epsilon(1e-12).scale(1.0));
    }
  }
}

TEST_CASE("quadrotor: input signs follow the '+' configuration of eq. (66) (Q8, Q11)") {
  const q::Params p;
  q::State x{};
  // Positive U2 (left rotor 4 faster) rolls positive; positive roll tilts the thrust to -y.
  CHECK(q::Derivatives(p, x, {p.m * p.g, 1e-3, 0, 0}, 0.0)[q::kPhid] == doctest::Approx(1e-3 / p.Ix));
  // Positive U3 (rear rotor 1 faster) pitches nose down (theta > 0) and accelerates to +x.
  CHECK(q::Derivatives(p, x, {p.m * p.g, 0, 1e-3, 0}, 0.0)[q::kThetad] == doctest::Approx(1e-3 / p.Iy));
  CHECK(q::Derivatives(p, x, {p.m * p.g, 0, 0, 1e-3}, 0.0)[q::kPsid] == doctest::Approx(1e-3 / p.Iz));
  x[q::kPhi] = 0.1;
  CHECK(q::Derivatives(p, x, q::HoverInput(p), 0.0)[q::kYd] < 0);
  x[q::kPhi] = 0; x[q::kTheta] = 0.1;
  CHECK(q::Derivatives(p, x, q::HoverInput(p), 0.0)[q::kXd] > 0);
  // The mixing: W4 > W2 gives U2 > 0, W1 > W3 gives U3 > 0; clockwise pair 1, 3 gives U4 > 0 and
  // Omega_r > 0 (ERRATA Q10).
  const q::Input u = q::InputsFromRotorSpeeds(p, {210, 200, 200, 220});
  CHECK(u[1] > 0);
  CHECK(u[2] > 0);
  CHECK(q::InputsFromRotorSpeeds(p, {220, 200, 220, 200})[3] > 0);
  CHECK(q::ResidualRotorSpeed({220, 200, 220, 200}) == doctest::Approx(40));
}

TEST_CASE("quadrotor: mixing round trip and clamping to the speed limits") {
  const q::Params p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> w(50, 390);
  for (int k = 0; k < 200; ++k) {
    const q::RotorSpeeds W = {w(rng), w(rng), w(rng), w(rng)};
    const q::Input U = q::InputsFromRotorSpeeds(p, W);
    const q::RotorSpeeds back = q::RotorSpeedsFromInputs(p, U);
    const auto ref = ReferenceSpeeds(p, U);
    for (int i = 0; i < 4; ++i) {
      CHECK(back[i] == doctest::Approx(W[i]).epsilon(1e-12));
      CHECK(ref[i] == doctest::Approx(W[i]).epsilon(1e-9));
    }
    const q::Input U2 = q::InputsFromRotorSpeeds(p, back);
    for (int i = 0; i < 4; ++i) CHECK(U2[i] == doctest::Approx(U[i]).epsilon(1e-12).scale(1e-9));
  }
  // Beyond the limits: each squared speed is clamped.
  const q::RotorSpeeds hi = q::RotorSpeedsFromInputs(p, {100.0, 0, 0, 0});
  for (double v : hi) CHECK(v == doctest::Approx(p.w_max));
  const q::RotorSpeeds lo = q::RotorSpeedsFromInputs(p, {0.0, 0, 0, 0});
  for (double v : lo) CHECK(v == doctest::Approx(p.w_min));
  // A torque no rotor set can produce at this thrust: the unreachable rotor stops at w_min = 0.
  const q::RotorSpeeds one = q::RotorSpeedsFromInputs(p, {1.0, 1.0, 0, 0});
  CHECK(one[1] == 0.0);
  q::Params lim = p;
  lim.w_min = 100; lim.w_max = 300;
  const q::RotorSpeeds c = q::ClampRotorSpeeds(lim, {50, 150, 350, 300});
  CHECK(c[0] == 100); CHECK(c[1] == 150); CHECK(c[2] == 300); CHECK(c[3] == 300);
}

TEST_CASE("quadrotor: energy balance, the gyroscopic and Euler terms do no work (Q5, Q6)") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> du(-0.02, 0.02), dw(-500, 500);
  for (int k = 0; k < 200; ++k) {
    const q::State x = RandomState(rng);
    const double wr = dw(rng);
    const double U1 = 9.81 * (1 + 10 * du(rng));
    for (const q::Params& p : {q::WithoutDrag(q::Params{}), q::Table7Drag()}) {
      // Torques zero: rotational energy changes only by drag, -sum K_i rate_i^2.
      const q::State xd = q::Derivatives(p, x, {U1, 0, 0, 0}, wr);
      const double dErot = p.Ix * x[q::kPhid] * xd[q::kPhid] + p.Iy * x[q::kThetad] * xd[q::kThetad] +
                           p.Iz * x[q::kPsid] * xd[q::kPsid];
      const double drag_rot = -(p.Kphi * x[q::kPhid] * x[q::kPhid] + p.Ktheta * x[q::kThetad] * x[q::kThetad] +
                                p.Kpsi * x[q::kPsid] * x[q::kPsid]);
      CHECK(dErot == doctest::Approx(drag_rot).scale(1.0).epsilon(1e-12));
      // Translational: d/dt (m v^2/2 + m g z) = U1 (R e_z . v) - sum K_i v_i^2.
      const double dEtr = p.m * (x[q::kXd] * xd[q::kXd] + x[q::kYd] * xd[q::kYd] + x[q::kZd] * xd[q::kZd]) +
                          p.m * p.g * x[q::kZd];
      const Eigen::Vector3d n = q::ThrustDirection(x[q::kPhi], x[q::kTheta], x[q::kPsi]);
      const double power = U1 * n.dot(Eigen::Vector3d(x[q::kXd], x[q::kYd], x[q::kZd])) -
                           (p.Kx * x[q::kXd] * x[q::kXd] + p.Ky * x[q::kYd] * x[q::kYd] + p.Kz * x[q::kZd] * x[q::kZd]);
      CHECK(dEtr == doctest::Approx(power).scale(1.0).epsilon(1e-12));
    }
  }
  // Over time (drag-free, no torques, strong gyroscopic coupling): RK4 keeps the rotational energy.
  const q::Params p = q::WithoutDrag(q::Params{});
  q::State x{};
  x[q::kPhid] = 2.0; x[q::kThetad] = -1.5; x[q::kPsid] = 3.0;
  const double E0 = q::RotationalEnergy(p, x);
  Rk4([&](const double* s, double* d) { q::Derivatives(p, s, q::HoverInput(p).data(), 800.0, d); },
      x.data(), 1e-4, 50000);
  CHECK(q::RotationalEnergy(p, x) == doctest::Approx(E0).epsilon(1e-10));
}

TEST_CASE("quadrotor: the CRM (eqs. 73-75, Q14) plus drag reproduces the full model's accelerations") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> du(-0.02, 0.02), dw(-500, 500);
  for (const q::Params& p : {q::Params{}, q::Table7Drag()}) {
    for (int k = 0; k < 100; ++k) {
      const q::State x = RandomState(rng);
      const q::Input u = {p.m * p.g * (1 + 5 * du(rng)), du(rng), du(rng), du(rng)};
      const double wr = dw(rng);
      q::Vector6 X, Xd;
      q::SplitState(x, &X, &Xd);
      const q::State back = q::JoinState(X, Xd);
      for (int i = 0; i < 12; ++i) CHECK(back[i] == x[i]);
      const Eigen::Vector4d U(u[0], u[1], u[2], u[3]);
      const q::Vector6 crm = q::CrmF(p, X, Xd, wr) + q::CrmA(p, X) * U;
      const q::Vector6 full = q::FullF(p, X, Xd, wr) + q::CrmA(p, X) * U;
      const q::State xd = q::Derivatives(p, x, u, wr);
      const q::State xd0 = q::Derivatives(q::WithoutDrag(p), x, u, wr);
      for (int i = 0; i < 6; ++i) {
        CHECK(full[i] == doctest::Approx(xd[2 * i + 1]).scale(1.0).epsilon(1e-13));
        CHECK(crm[i] == doctest::Approx(xd0[2 * i + 1]).scale(1.0).epsilon(1e-13));
        // h of eq. (98) for a CRM-based controller is the drag.
        CHECK(xd[2 * i + 1] - crm[i] == doctest::Approx(q::DragAccelerations(p, Xd)[i]).scale(1.0).epsilon(1e-12));
      }
    }
  }
  // a of eq. (75) with torque-valued U2..U4 (Q8): 1/Ix, 1/Iy, 1/Iz.
  const q::Params p;
  const q::Matrix64 a = q::CrmA(p, q::Vector6::Zero());
  CHECK(a(2, 0) == doctest::Approx(1.0 / p.m));
  CHECK(a(3, 1) == doctest::Approx(1.0 / p.Ix));
  CHECK(a(4, 2) == doctest::Approx(1.0 / p.Iy));
  CHECK(a(5, 3) == doctest::Approx(1.0 / p.Iz));
}

TEST_CASE("quadrotor: RK4 on the model agrees with an independent Dormand-Prince integration") {
  // Recorded input: seeded, piecewise constant, 0.1 s segments around hover, 6 s; section-5.1
  // parameters (Table 11 with Table 7 drag). Omega_r per segment from the rotor speeds.
  const q::Params p = q::Table7Drag();
  const double seg = 0.1;
  const int nseg = 60;
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> r(-1, 1);
  std::vector<q::Input> U(nseg);
  for (auto& u : U) u = {p.m * p.g * (1 + 0.2 * r(rng)), 1e-2 * r(rng), 1e-2 * r(rng), 5e-3 * r(rng)};

  q::State a{}, b{};
  a[q::kZ] = b[q::kZ] = 1.0;
  a[q::kPsi] = b[q::kPsi] = 0.3;
  double max_diff = 0, max_tilt = 0;
  long rk_steps = 0;
  int dp_steps = 0;
  for (int k = 0; k < nseg; ++k) {
    const q::Input u = U[k];
    // Library path (as the plugin does it) with RK4 at h = 1e-4 s.
    const double wr_lib = q::ResidualRotorSpeed(q::RotorSpeedsFromInputs(p, u));
    const long steps = 1000;
    Rk4([&](const double* s, double* d) { q::Derivatives(p, s, u.data(), wr_lib, d); }, a.data(), seg / steps, steps);
    rk_steps += steps;
    // Independent path: linear-solve mixing, vector-form right-hand side, adaptive DP5(4).
    const auto w = ReferenceSpeeds(p, u);
    const double wr_ref = w[0] - w[1] + w[2] - w[3];
    dp_steps += DormandPrince([&](const double* s, double* d) { ReferenceRhs(p, u, wr_ref, s, d); }, b.data(), seg,
                              1e-13, 1e-13);
    for (int i = 0; i < 12; ++i) max_diff = std::max(max_diff, std::fabs(a[i] - b[i]));
    max_tilt = std::max({max_tilt, std::fabs(a[q::kPhi]), std::fabs(a[q::kTheta])});
  }
  MESSAGE("max |RK4(model) - DP45(reference)| over 60 segments: " << max_diff << " (RK4 steps " << rk_steps
          << ", DP45 accepted steps " << dp_steps << ", max tilt " << max_tilt << " rad, final z "
          << a[q::kZ] << " m)");
  CHECK(max_diff < 1e-8);
  // The excitation is not trivial: the vehicle tilts and moves.
  CHECK(max_tilt > 0.05);
  CHECK(std::fabs(a[q::kX]) + std::fabs(a[q::kY]) > 0.05);
}
