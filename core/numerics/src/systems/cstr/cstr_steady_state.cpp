// Steady states of the CSTR by the one-dimensional reduction Tj = G(T) (cstr_steady_state.hpp).
#include "cicada/numerics/systems/cstr/cstr_steady_state.hpp"
#include "cicada/numerics/io/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include <boost/math/tools/roots.hpp>

namespace cicada::numerics {

namespace {


// Refines a sign change of h on [a, b] to machine precision.
double Refine(const std::function<double(double)>& h, double a, double b) {
  std::uintmax_t iterations = 200;
  const auto r = boost::math::tools::toms748_solve(h, a, b, boost::math::tools::eps_tolerance<double>(), iterations);
  return 0.5 * (r.first + r.second);
}

// Roots of h on [a, b]: sign changes on an even grid of n intervals, each refined.
std::vector<double> ScanRoots(const std::function<double(double)>& h, double a, double b, int n) {
  std::vector<double> roots;
  double x0 = a, h0 = h(a);
  for (int i = 1; i <= n; ++i) {
    const double x1 = a + (b - a) * i / n;
    const double h1 = h(x1);
    if (h0 == 0.0) roots.push_back(x0);
    else if (h0 * h1 < 0.0) roots.push_back(Refine(h, x0, x1));
    x0 = x1;
    h0 = h1;
  }
  if (h0 == 0.0) roots.push_back(x0);
  return roots;
}

// dG/dT, with dcA/dT from differentiating the mass balance 2 k cA^2 + q cA - q cA_in = 0.
double SteadyJacketSlope(const CstrParameters& p, double T) {
  const double q = p.F / p.V, beta = p.dH / (p.rho * p.cp), gamma = p.UA / (p.V * p.rho * p.cp);
  const double k = CstrRate(p, T), dk = k * p.E / (p.R * T * T);
  const double cA = CstrSteadyConcentration(p, T);
  const double dcA = -2.0 * dk * cA * cA / (4.0 * k * cA + q);
  return 1.0 + q / gamma + q * beta / gamma * dcA;
}

}  // namespace

double CstrSteadyConcentration(const CstrParameters& p, double T) {
  const double q = p.F / p.V, k = CstrRate(p, T);
  // The positive root of 2k c^2 + q c - q cA_in, in the form without cancellation for small k.
  return 2.0 * q * p.cA_in / (q + std::sqrt(q * q + 8.0 * k * q * p.cA_in));
}

double CstrSteadyJacketTemperature(const CstrParameters& p, double T) {
  const double q = p.F / p.V, beta = p.dH / (p.rho * p.cp), gamma = p.UA / (p.V * p.rho * p.cp);
  // Energy balance with the reaction heat 2 beta k cA^2 = beta q (cA_in - cA) from the mass balance.
  return T + q * (T - p.T_in - beta * (p.cA_in - CstrSteadyConcentration(p, T))) / gamma;
}

CstrSteadyState CstrClassify(const CstrParameters& p, double cA, double T, double Tj) {
  CstrSteadyState s;
  s.cA = cA;
  s.T = T;
  s.Tj = Tj;
  const CstrJacobian J = CstrRhsJacobian(p, {cA, T}, Tj);
  const double half_tr = 0.5 * (J[0][0] + J[1][1]);
  const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
  const double disc = half_tr * half_tr - det;
  if (disc >= 0.0) {
    const double r = std::sqrt(disc);
    s.eig_re[0] = half_tr - r;
    s.eig_re[1] = half_tr + r;
  } else {
    s.eig_re[0] = s.eig_re[1] = half_tr;
    s.eig_im[0] = -std::sqrt(-disc);
    s.eig_im[1] = std::sqrt(-disc);
  }
  s.stable = s.eig_re[0] < 0.0 && s.eig_re[1] < 0.0;
  return s;
}

std::vector<CstrSteadyState> CstrSteadyStates(const CstrParameters& p, double Tj, int scan_points) {
  p.Validate();
  if (!std::isfinite(Tj) || Tj <= 0.0)
    throw std::invalid_argument("CSTR jacket temperature Tj must be finite and > 0 K (got " + NumberText(Tj) + ")");
  const double q = p.F / p.V, beta = p.dH / (p.rho * p.cp), gamma = p.UA / (p.V * p.rho * p.cp);
  // G(T) - Tj is < 0 below T_lo (no reaction heat) and > 0 above T_hi (all of A converted).
  const double T_lo = (gamma * Tj + q * p.T_in) / (gamma + q);
  const double T_hi = (gamma * Tj + q * (p.T_in + beta * p.cA_in)) / (gamma + q);
  const auto h = [&](double T) { return CstrSteadyJacketTemperature(p, T) - Tj; };
  std::vector<CstrSteadyState> out;
  if (T_hi <= T_lo) {  // dH = 0 or cA_in = 0: no heat of reaction, one steady state at T_lo
    out.push_back(CstrClassify(p, CstrSteadyConcentration(p, T_lo), T_lo, Tj));
    return out;
  }
  for (double T : ScanRoots(h, T_lo, T_hi, scan_points))
    out.push_back(CstrClassify(p, CstrSteadyConcentration(p, T), T, Tj));
  return out;
}

CstrSteadyState CstrSteadyStateAtConcentration(const CstrParameters& p, double cA) {
  p.Validate();
  if (!(cA > 0.0 && cA < p.cA_in))
    throw std::invalid_argument("CSTR steady concentration cA must lie in (0, cA_in = " + NumberText(p.cA_in) +
                                ") mol/l (got " + NumberText(cA) + ")");
  // Mass balance: k(T) = q (cA_in - cA) / (2 cA^2), so T = E / (R ln(k0 / k)).
  const double q = p.F / p.V;
  const double k = q * (p.cA_in - cA) / (2.0 * cA * cA);
  if (k >= p.k0)
    throw std::invalid_argument("CSTR steady concentration cA = " + NumberText(cA) +
                                " needs a rate above k0 (no finite temperature gives it)");
  const double T = p.E / (p.R * std::log(p.k0 / k));
  return CstrClassify(p, cA, T, CstrSteadyJacketTemperature(p, T));
}

bool CstrMultiplicityRange(const CstrParameters& p, double T_min, double T_max, double* Tj_lo, double* Tj_hi,
                           int scan_points) {
  p.Validate();
  const auto slope = [&](double T) { return SteadyJacketSlope(p, T); };
  const std::vector<double> turns = ScanRoots(slope, T_min, T_max, scan_points);
  if (turns.size() < 2) return false;
  // G rises, turns down at the ignition point (local maximum), up again at extinction (minimum).
  const double g_max = CstrSteadyJacketTemperature(p, turns[0]);
  const double g_min = CstrSteadyJacketTemperature(p, turns[1]);
  *Tj_lo = std::min(g_min, g_max);
  *Tj_hi = std::max(g_min, g_max);
  return true;
}

}  // namespace cicada::numerics
