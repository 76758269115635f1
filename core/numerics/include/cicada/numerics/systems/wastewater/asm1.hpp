// Activated Sludge Model no. 1 (ASM1, Henze et al. 1987) in the form the IWA Benchmark Simulation
// Model no. 1 uses it (Alex et al. 2008): 13 components, 8 processes, no temperature correction
// (the parameter set is the BSM1 one, for about 15 degC). docs/bsm1.md gives the equations.
#pragma once

namespace cicada::numerics {

// Component order of the IWA toolbox, bsm2-python and EXPOsan (and every BSM1 data file here).
enum Asm1Component : int {
  kSI = 0,   // soluble inert organic matter [g COD/m3]
  kSS,       // readily biodegradable substrate [g COD/m3]
  kXI,       // particulate inert organic matter [g COD/m3]
  kXS,       // slowly biodegradable substrate [g COD/m3]
  kXBH,      // active heterotrophic biomass [g COD/m3]
  kXBA,      // active autotrophic biomass [g COD/m3]
  kXP,       // particulate products of biomass decay [g COD/m3]
  kSO,       // dissolved oxygen [g O2/m3]
  kSNO,      // nitrate and nitrite nitrogen [g N/m3]
  kSNH,      // ammonium and ammonia nitrogen [g N/m3]
  kSND,      // soluble biodegradable organic nitrogen [g N/m3]
  kXND,      // particulate biodegradable organic nitrogen [g N/m3]
  kSALK,     // alkalinity [mol HCO3-/m3]
  kAsm1Components
};

// The component names as the data files write them ("S_I", ..., "S_ALK").
const char* Asm1ComponentName(int c);
// True for the 6 particulates (X_I, X_S, X_BH, X_BA, X_P, X_ND); the 7 others are soluble.
bool Asm1IsParticulate(int c);

// The 5 stoichiometric and 14 kinetic parameters; defaults are the BSM1 values
// (../shared/data/bsm1/parameters.json).
struct Asm1Parameters {
  // stoichiometric
  double Y_A = 0.24;   // autotrophic yield [g COD/g N]
  double Y_H = 0.67;   // heterotrophic yield [g COD/g COD]
  double f_P = 0.08;   // fraction of biomass decaying to particulate products [-]
  double i_XB = 0.08;  // N content of biomass [g N/g COD]
  double i_XP = 0.06;  // N content of decay products [g N/g COD]
  // kinetic
  double mu_H = 4.0;   // heterotrophic max. growth rate [1/d]
  double K_S = 10.0;   // substrate half-saturation [g COD/m3]
  double K_OH = 0.2;   // oxygen half-saturation, heterotrophs [g O2/m3]
  double K_NO = 0.5;   // nitrate half-saturation [g N/m3]
  double b_H = 0.3;    // heterotrophic decay [1/d]
  double eta_g = 0.8;  // anoxic growth correction [-]
  double eta_h = 0.8;  // anoxic hydrolysis correction [-]
  double k_h = 3.0;    // max. specific hydrolysis rate [g X_S/(g X_BH COD d)]
  double K_X = 0.1;    // hydrolysis half-saturation [g X_S/g X_BH COD]
  double mu_A = 0.5;   // autotrophic max. growth rate [1/d]
  double K_NH = 1.0;   // ammonium half-saturation, autotrophs [g N/m3]
  double b_A = 0.05;   // autotrophic decay [1/d]
  double K_OA = 0.4;   // oxygen half-saturation, autotrophs [g O2/m3]
  double k_a = 0.05;   // ammonification rate [m3/(g COD d)]
};

// Coefficients of the stoichiometric matrix that depend on the parameters only, computed once per
// parameter set so the rate evaluation is a handful of multiply-adds.
struct Asm1Stoichiometry {
  explicit Asm1Stoichiometry(const Asm1Parameters& p);
  Asm1Parameters p;
  double inv_YH, so_aer_H, sno_anox_H, so_aut, inv_YA, snh_aut, xnd_decay;
  double alk_aer_H, alk_anox_H, alk_aut;
};

// The 8 process rates rho_1..rho_8 [per m3 per d] at concentrations x (13 values). Negative
// concentrations are read as 0, as the IWA implementations do, so a small undershoot of the
// integrator cannot drive a rate negative.
void Asm1ProcessRates(const Asm1Stoichiometry& s, const double* x, double* rho);

// Conversion rates r_i = sum_j nu_ij rho_j of the 13 components [g/(m3 d)] (mol for S_ALK).
// rho (8 values) is written too when not null: the caller may need the denitrification rate.
void Asm1ConversionRates(const Asm1Stoichiometry& s, const double* x, double* r, double* rho = nullptr);

// The components that conversion rate r_c reads, as a bit mask (bit d = component d): the union of
// what the processes with a non-zero coefficient in row c of the stoichiometric matrix read. A
// structural pattern, for any parameters; BSM1's Jacobian pattern is built from it.
unsigned Asm1RateDependencies(int c);

// Weights that make the conserved totals of ASM1 (docs/bsm1.md, "mass balances"):
//   COD = sum_i cod_weight[i] x_i, counting O2 as -1 and nitrate as -4.57 g COD/g N;
//   N   = sum_i n_weight[i] x_i (nitrogen in every form, biomass and products included).
// Denitrification turns nitrate into N2 gas, which leaves; the gas carries
// kN2CodPerN g COD per g N and all of its nitrogen.
double Asm1CodWeight(int c);
double Asm1NitrogenWeight(const Asm1Parameters& p, int c);
constexpr double kN2CodPerN = -(4.57 - 2.86);
// N2 produced [g N/(m3 d)] by anoxic growth at process rates rho.
double Asm1NitrogenGasRate(const Asm1Stoichiometry& s, const double* rho);

}  // namespace cicada::numerics
