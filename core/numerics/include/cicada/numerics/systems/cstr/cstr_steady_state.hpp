// Steady states of the CSTR (cstr.hpp) and their stability.
//
// One-dimensional reduction: at a steady state the mass balance fixes cA as the positive root of
// 2 k(T) cA^2 + q cA - q cA_in = 0 (q = F/V), and the energy balance then gives the jacket
// temperature explicitly, Tj = G(T). The steady states for a given Tj are the roots of G(T) = Tj;
// they all lie in [T_lo, T_hi], the temperatures without reaction and with full conversion.
// Multiplicity: G has a local maximum and minimum; between their values there are three roots.
#pragma once

#include <vector>

#include "cicada/numerics/systems/cstr/cstr.hpp"

namespace cicada::numerics {

struct CstrSteadyState {
  double cA = 0, T = 0, Tj = 0;  // [mol/l], [K], [K]
  double eig_re[2] = {0, 0};    // eigenvalues of d f / d x, real parts [1/s]
  double eig_im[2] = {0, 0};    // imaginary parts
  bool stable = false;          // both real parts < 0
};

// cA at a steady state at temperature T (the mass balance alone).
double CstrSteadyConcentration(const CstrParameters& p, double T);

// G(T): the jacket temperature that makes T (with its steady cA) a steady state.
double CstrSteadyJacketTemperature(const CstrParameters& p, double T);

// The steady state at (cA, T) with the given Tj, with its eigenvalues.
CstrSteadyState CstrClassify(const CstrParameters& p, double cA, double T, double Tj);

// All steady states for jacket temperature Tj, ordered by rising T (lower, middle, upper).
// Scan of G over [T_lo, T_hi] on `scan_points` intervals, each sign change refined by TOMS 748
// to machine precision.
std::vector<CstrSteadyState> CstrSteadyStates(const CstrParameters& p, double Tj, int scan_points = 2000);

// The inverse problem: the steady state with concentration cA (0 < cA < cA_in), with the Tj and T
// that hold it (closed form: T from the mass balance, Tj = G(T)). Throws std::invalid_argument
// outside (0, cA_in).
CstrSteadyState CstrSteadyStateAtConcentration(const CstrParameters& p, double cA);

// The range of Tj with three steady states: the values of G at its local maximum and minimum
// (the ignition and extinction points), searched for T in [T_min, T_max]. Returns false when G
// is monotonic there (a single steady state for every Tj).
bool CstrMultiplicityRange(const CstrParameters& p, double T_min, double T_max, double* Tj_lo, double* Tj_hi,
                           int scan_points = 4000);

}  // namespace cicada::numerics
