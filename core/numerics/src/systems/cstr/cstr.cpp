// The CSTR of thesis eqs. (179)-(180): right-hand side, Jacobian and the one-sample map with its
// sensitivities (variational equations integrated alongside the state).
#include "cicada/numerics/systems/cstr/cstr.hpp"
#include "cicada/numerics/io/number_text.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

namespace cicada::numerics {

namespace {


void RequirePositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string("CSTR parameter ") + name + " must be finite and > 0 (got " +
                                NumberText(v) + ")");
}

void RequireNonNegative(double v, const char* name) {
  if (!std::isfinite(v) || v < 0.0)
    throw std::invalid_argument(std::string("CSTR parameter ") + name + " must be finite and >= 0 (got " +
                                NumberText(v) + ")");
}

// The groups the balances use: q = F/V [1/s], beta = (-dH)/(rho cp) [K l/mol], gamma = UA/(V rho cp) [1/s].
struct Groups {
  double q, beta, gamma;
};

Groups GroupsOf(const CstrParameters& p) {
  return {p.F / p.V, p.dH / (p.rho * p.cp), p.UA / (p.V * p.rho * p.cp)};
}

void RequireState(const CstrState& x, double Tj) {
  if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(Tj))
    throw std::invalid_argument("CSTR state or input is not finite");
  if (x[1] <= 0.0) throw std::invalid_argument("CSTR temperature T must be > 0 K (got " + NumberText(x[1]) + ")");
}

// Integrates y' = rhs(y) over [0, dt] with an error-controlled Dormand-Prince 5(4) stepper.
template <class Vec, class Rhs>
void IntegrateDopri5(Rhs rhs, Vec& y, double dt, const CstrStepOptions& opt) {
  namespace ode = boost::numeric::odeint;
  auto stepper = ode::make_controlled(opt.abs_tol, opt.rel_tol, ode::runge_kutta_dopri5<Vec>());
  ode::integrate_adaptive(stepper, rhs, y, 0.0, dt, dt / 10.0);
}

}  // namespace

void CstrParameters::Validate() const {
  RequirePositive(F, "F");
  RequirePositive(V, "V");
  RequirePositive(UA, "UA");
  RequirePositive(rho, "rho");
  RequirePositive(cp, "cp");
  RequireNonNegative(dH, "dH");
  RequirePositive(k0, "k0");
  RequirePositive(E, "E");
  RequirePositive(R, "R");
  RequirePositive(T_in, "T_in");
  RequireNonNegative(cA_in, "cA_in");
}

double CstrRate(const CstrParameters& p, double T) { return p.k0 * std::exp(-p.E / (p.R * T)); }

CstrState CstrRhs(const CstrParameters& p, const CstrState& x, double Tj) {
  const Groups g = GroupsOf(p);
  const double r = CstrRate(p, x[1]) * x[0] * x[0];
  return {g.q * (p.cA_in - x[0]) - 2.0 * r,
          g.q * (p.T_in - x[1]) + 2.0 * g.beta * r - g.gamma * (x[1] - Tj)};
}

CstrJacobian CstrRhsJacobian(const CstrParameters& p, const CstrState& x, double Tj) {
  (void)Tj;  // f is affine in Tj
  const Groups g = GroupsOf(p);
  const double k = CstrRate(p, x[1]);
  const double dr_dc = 2.0 * k * x[0];
  const double dr_dT = k * p.E / (p.R * x[1] * x[1]) * x[0] * x[0];
  CstrJacobian J{};
  J[0] = {-g.q - 2.0 * dr_dc, -2.0 * dr_dT, 0.0};
  J[1] = {2.0 * g.beta * dr_dc, -g.q + 2.0 * g.beta * dr_dT - g.gamma, g.gamma};
  return J;
}

CstrState CstrStep(const CstrParameters& p, const CstrState& x, double Tj, double dt, CstrJacobian* sens,
                   const CstrStepOptions& opt) {
  if (!std::isfinite(dt) || dt <= 0.0)
    throw std::invalid_argument("CSTR step dt must be finite and > 0 (got " + NumberText(dt) + ")");
  RequireState(x, Tj);
  if (sens == nullptr) {
    CstrState y = x;
    IntegrateDopri5([&](const CstrState& s, CstrState& ds, double) { ds = CstrRhs(p, s, Tj); }, y, dt, opt);
    return y;
  }
  // y = [cA, T, S00, S01, S02, S10, S11, S12] with S = d x / d(cA0, T0, Tj):
  // S' = A S + [0 | b], A = d f / d x, b = d f / d Tj; S(0) = [I | 0].
  using Aug = std::array<double, kCstrStates + kCstrStates * 3>;
  Aug y{x[0], x[1], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0};
  auto rhs = [&](const Aug& s, Aug& ds, double) {
    const CstrState xs{s[0], s[1]};
    const CstrState f = CstrRhs(p, xs, Tj);
    const CstrJacobian J = CstrRhsJacobian(p, xs, Tj);
    ds[0] = f[0];
    ds[1] = f[1];
    for (int i = 0; i < kCstrStates; ++i)
      for (int j = 0; j < 3; ++j)
        ds[2 + 3 * i + j] = J[i][0] * s[2 + j] + J[i][1] * s[5 + j] + (j == 2 ? J[i][2] : 0.0);
  };
  IntegrateDopri5(rhs, y, dt, opt);
  for (int i = 0; i < kCstrStates; ++i)
    for (int j = 0; j < 3; ++j) (*sens)[i][j] = y[2 + 3 * i + j];
  return {y[0], y[1]};
}

}  // namespace cicada::numerics
