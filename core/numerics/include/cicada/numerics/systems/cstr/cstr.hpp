// The exothermic CSTR of thesis section 6.3.4.2, eqs. (179)-(180), used as printed (ERRATA C1:
// c_A is a concentration). Second-order reaction 2A -> B, cooled through a jacket at Tj:
//
//   dcA/dt = F/V (cA_in - cA) - 2 k(T) cA^2
//   dT/dt  = F/V (T_in - T) + 2 (-dH)/(rho cp) k(T) cA^2 - UA/(V rho cp) (T - Tj)
//   k(T)   = k0 exp(-E / (R T))
//
// State x = [cA mol/l, T K]; input Tj [K]; time in seconds. Pure functions, thread-safe.
// Model, steady states and choices: docs/cstr.md.
#pragma once

#include <array>

namespace cicada::numerics {

// Table 19 of the thesis (R is not printed there: 8.314 J/(mol K), ERRATA C1).
struct CstrParameters {
  double F = 20.0;          // feed flow rate [l/s]
  double V = 100.0;         // reactor volume [l]
  double UA = 20000.0;      // jacket heat-transfer coefficient times area [J/(s K)]
  double rho = 1000.0;      // density of the mixture [g/l]
  double cp = 4.2;          // heat capacity of the mixture [J/(g K)]
  double dH = 596619.0;     // negative reaction enthalpy (-dH)_R [J/mol]
  double k0 = 6.85e11;      // frequency factor [l/(s mol)]
  double E = 76543.704;     // activation energy [J/mol]
  double R = 8.314;         // gas constant [J/(mol K)]
  double T_in = 275.0;      // inlet temperature [K]
  double cA_in = 1.0;       // inlet concentration of A [mol/l]

  // Throws std::invalid_argument naming the parameter: F, V, UA, rho, cp, k0, E, R, T_in must be
  // finite and > 0; dH and cA_in finite and >= 0.
  void Validate() const;
};

constexpr int kCstrStates = 2;
using CstrState = std::array<double, kCstrStates>;  // [cA mol/l, T K]
// d f / d(cA, T, Tj): row i is the derivative of f_i, columns cA, T, Tj.
using CstrJacobian = std::array<std::array<double, 3>, kCstrStates>;

// Reaction rate constant k(T) [l/(s mol)].
double CstrRate(const CstrParameters& p, double T);

// Right-hand side f(x, Tj) of eqs. (179)-(180).
CstrState CstrRhs(const CstrParameters& p, const CstrState& x, double Tj);

// Analytic Jacobian of CstrRhs with respect to (cA, T, Tj).
CstrJacobian CstrRhsJacobian(const CstrParameters& p, const CstrState& x, double Tj);

// Accuracy of one CstrStep: Dormand-Prince 5(4) with step-size control on the state (and on the
// sensitivities when they are asked for).
struct CstrStepOptions {
  double rel_tol = 1e-10;
  double abs_tol = 1e-12;
};

// One sample period: x(t + dt) from x(t) with Tj held constant over [t, t + dt]. With `sens`
// non-null it also integrates the variational equations and returns d x(t+dt) / d(cA(t), T(t), Tj)
// in the layout of CstrJacobian (columns cA, T, Tj: eq. 182's regressor order [Tj, cA, T] is a
// permutation of it). About 5 us a step, 15 us with sensitivities (docs/cstr.md). `p` is not
// validated here (call Validate once). Throws std::invalid_argument for dt <= 0, a non-finite
// state or input, or T <= 0.
CstrState CstrStep(const CstrParameters& p, const CstrState& x, double Tj, double dt,
                   CstrJacobian* sens = nullptr, const CstrStepOptions& opt = {});

}  // namespace cicada::numerics
