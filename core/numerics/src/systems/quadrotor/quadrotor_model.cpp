// Quadrotor full model, rotor mixing and core reduced model: see quadrotor_model.hpp and
// docs/quadrotor-model.md.
#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"

#include <algorithm>
#include <cmath>

namespace cicada::numerics::quadrotor {

Params Table7Drag() {
  Params p;
  p.Kx = 0.096;
  p.Ky = 0.222;
  p.Kz = 0.092;
  p.Kphi = 0.06;
  p.Ktheta = 0.06;
  p.Kpsi = 0.02;
  return p;
}

Params WithoutDrag(Params p) {
  p.Kx = p.Ky = p.Kz = 0.0;
  p.Kphi = p.Ktheta = p.Kpsi = 0.0;
  return p;
}

Eigen::Matrix3d RotationMatrix(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Eigen::Matrix3d r;
  r << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,
       ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,
       -st,     sf * ct,                cf * ct;
  return r;
}

Eigen::Vector3d ThrustDirection(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  return Eigen::Vector3d(cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct);
}

Eigen::Matrix3d EulerRateMatrix(double phi, double theta) {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), tt = std::tan(theta);
  Eigen::Matrix3d r;
  r << 1.0, sf * tt, cf * tt,
       0.0, cf,      -sf,
       0.0, sf / ct, cf / ct;
  return r;
}

Input InputsFromRotorSpeeds(const Params& p, const RotorSpeeds& w) {
  const double s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  return {p.b * (s1 + s2 + s3 + s4), p.l * p.b * (s4 - s2), p.l * p.b * (s1 - s3),
          p.d * (s1 - s2 + s3 - s4)};
}

double ResidualRotorSpeed(const RotorSpeeds& w) { return w[0] - w[1] + w[2] - w[3]; }

std::array<double, 4> SquaredRotorSpeedsFromInputs(const Params& p, const Input& u) {
  // A = sum s_i, B = s4 - s2, C = s1 - s3, D = s1 - s2 + s3 - s4.
  const double A = u[0] / p.b;
  const double B = u[1] / (p.l * p.b);
  const double C = u[2] / (p.l * p.b);
  const double D = u[3] / p.d;
  const double odd = 0.25 * (A + D);   // (s1 + s3) / 2
  const double even = 0.25 * (A - D);  // (s2 + s4) / 2
  return {odd + 0.5 * C, even - 0.5 * B, odd - 0.5 * C, even + 0.5 * B};
}

RotorSpeeds RotorSpeedsFromInputs(const Params& p, const Input& u) {
  const auto s = SquaredRotorSpeedsFromInputs(p, u);
  const double lo = std::max(0.0, p.w_min);
  const double hi = std::max(lo, p.w_max);
  RotorSpeeds w;
  for (int i = 0; i < 4; ++i) w[i] = std::clamp(std::sqrt(std::max(0.0, s[i])), lo, hi);
  return w;
}

RotorSpeeds ClampRotorSpeeds(const Params& p, const RotorSpeeds& w) {
  const double lo = std::max(0.0, p.w_min);
  const double hi = std::max(lo, p.w_max);
  RotorSpeeds out;
  for (int i = 0; i < 4; ++i) out[i] = std::clamp(w[i], lo, hi);
  return out;
}

void Derivatives(const Params& p, const double* x, const double* u, double omega_r, double* xdot) {
  const double phi = x[kPhi], theta = x[kTheta], psi = x[kPsi];
  const double phid = x[kPhid], thetad = x[kThetad], psid = x[kPsid];
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  const double a = u[0] / p.m;

  xdot[kX] = x[kXd];
  xdot[kXd] = (cf * st * cp + sf * sp) * a - p.Kx * x[kXd] / p.m;
  xdot[kY] = x[kYd];
  xdot[kYd] = (cf * st * sp - sf * cp) * a - p.Ky * x[kYd] / p.m;
  xdot[kZ] = x[kZd];
  xdot[kZd] = cf * ct * a - p.g - p.Kz * x[kZd] / p.m;

  xdot[kPhi] = phid;
  xdot[kPhid] = (thetad * psid * (p.Iy - p.Iz) + p.Jr * thetad * omega_r + u[1] - p.Kphi * phid) / p.Ix;
  xdot[kTheta] = thetad;
  xdot[kThetad] = (phid * psid * (p.Iz - p.Ix) - p.Jr * phid * omega_r + u[2] - p.Ktheta * thetad) / p.Iy;
  xdot[kPsi] = psid;
  xdot[kPsid] = (phid * thetad * (p.Ix - p.Iy) + u[3] - p.Kpsi * psid) / p.Iz;
}

State Derivatives(const Params& p, const State& x, const Input& u, double omega_r) {
  State xdot;
  Derivatives(p, x.data(), u.data(), omega_r, xdot.data());
  return xdot;
}

Input HoverInput(const Params& p) { return {p.m * p.g, 0.0, 0.0, 0.0}; }

double TranslationalEnergy(const Params& p, const State& x) {
  const double v2 = x[kXd] * x[kXd] + x[kYd] * x[kYd] + x[kZd] * x[kZd];
  return 0.5 * p.m * v2 + p.m * p.g * x[kZ];
}

double RotationalEnergy(const Params& p, const State& x) {
  return 0.5 * (p.Ix * x[kPhid] * x[kPhid] + p.Iy * x[kThetad] * x[kThetad] + p.Iz * x[kPsid] * x[kPsid]);
}

Vector6 CrmF(const Params& p, const Vector6& X, const Vector6& Xd, double omega_r) {
  (void)X;
  const double phid = Xd[3], thetad = Xd[4], psid = Xd[5];
  Vector6 f;
  f << 0.0, 0.0, -p.g,
      thetad * psid * (p.Iy - p.Iz) / p.Ix + p.Jr / p.Ix * thetad * omega_r,
      phid * psid * (p.Iz - p.Ix) / p.Iy - p.Jr / p.Iy * phid * omega_r,
      thetad * phid * (p.Ix - p.Iy) / p.Iz;
  return f;
}

Matrix64 CrmA(const Params& p, const Vector6& X) {
  Matrix64 a = Matrix64::Zero();
  a.block<3, 1>(0, 0) = ThrustDirection(X[3], X[4], X[5]) / p.m;
  a(3, 1) = 1.0 / p.Ix;
  a(4, 2) = 1.0 / p.Iy;
  a(5, 3) = 1.0 / p.Iz;
  return a;
}

Vector6 DragAccelerations(const Params& p, const Vector6& Xd) {
  Vector6 h;
  h << -p.Kx * Xd[0] / p.m, -p.Ky * Xd[1] / p.m, -p.Kz * Xd[2] / p.m,
      -p.Kphi * Xd[3] / p.Ix, -p.Ktheta * Xd[4] / p.Iy, -p.Kpsi * Xd[5] / p.Iz;
  return h;
}

Vector6 FullF(const Params& p, const Vector6& X, const Vector6& Xd, double omega_r) {
  return CrmF(p, X, Xd, omega_r) + DragAccelerations(p, Xd);
}

void SplitState(const State& x, Vector6* X, Vector6* Xd) {
  for (int i = 0; i < 6; ++i) {
    (*X)[i] = x[2 * i];
    (*Xd)[i] = x[2 * i + 1];
  }
}

State JoinState(const Vector6& X, const Vector6& Xd) {
  State x;
  for (int i = 0; i < 6; ++i) {
    x[2 * i] = X[i];
    x[2 * i + 1] = Xd[i];
  }
  return x;
}

}  // namespace cicada::numerics::quadrotor
