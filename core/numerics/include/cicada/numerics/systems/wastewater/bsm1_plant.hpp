// The BSM1 plant, open loop: five ASM1 reactors in series (two anoxic, three aerated), the
// internal recycle Q_a from reactor 5 to reactor 1, and the 10-layer Takacs settler fed from
// reactor 5, whose underflow returns (Q_r) to reactor 1 or is wasted (Q_w). Time in days.
//
// State (145 values): reactor k's 13 ASM1 components at 13 k (k = 0..4); the settler's layer TSS
// at 65 + j (j = 0..9 from the top); its 7 solubles (S_I, S_S, S_O, S_NO, S_NH, S_ND, S_ALK) at
// 75 + 10 s + j. Particulates in the settler follow the feed's composition, as in BSM1: only their
// sum (TSS) is a state.
#pragma once

#include <cstdint>
#include <vector>

#include "cicada/numerics/systems/wastewater/asm1.hpp"
#include "cicada/numerics/systems/wastewater/bsm1_settler.hpp"

namespace cicada::numerics {

constexpr int kBsm1Reactors = 5;
constexpr int kBsm1SettlerSolubles = 7;
constexpr int kBsm1TssOffset = kBsm1Reactors * kAsm1Components;                 // 65
constexpr int kBsm1SolubleOffset = kBsm1TssOffset + kSettlerLayers;               // 75
constexpr int kBsm1States = kBsm1SolubleOffset + kBsm1SettlerSolubles * kSettlerLayers;  // 145
// Influent vector: the 13 components, TSS (ignored: the plant derives it), Q [m3/d].
constexpr int kBsm1InfluentSize = kAsm1Components + 2;
// A location's composition: the 13 components, then TSS [g SS/m3].
constexpr int kBsm1CompositionSize = kAsm1Components + 1;

// The soluble components in the settler's order.
extern const int kBsm1Solubles[kBsm1SettlerSolubles];

struct Bsm1Layout {
  double volume[kBsm1Reactors] = {1000, 1000, 1333, 1333, 1333};  // [m3]
  double kla[kBsm1Reactors] = {0, 0, 240, 240, 84};              // oxygen transfer [1/d]
  double so_sat = 8.0;    // oxygen saturation [g O2/m3]
  double q_a = 55338.0;   // internal recycle, reactor 5 -> 1 [m3/d]
  double q_r = 18446.0;   // return sludge, underflow -> reactor 1 [m3/d]
  double q_w = 385.0;     // waste sludge, from the underflow [m3/d]
  double x_to_tss = 0.75; // g SS per g COD of the particulates X_I, X_S, X_BH, X_BA, X_P
  TakacsSettler settler;

  // Throws std::invalid_argument naming the parameter ("volume[2]", "q_w", "feed_layer", ...).
  void Validate() const;
};

// Where a composition is taken: reactor 1..5, the settler effluent or its underflow.
enum class Bsm1Location { kReactor1, kReactor2, kReactor3, kReactor4, kReactor5, kEffluent, kUnderflow };
constexpr int kBsm1Locations = 7;
// "reactor_1" ... "reactor_5", "effluent", "underflow".
const char* Bsm1LocationName(int location);

// Flows [m3/d] for an influent flow q_in.
struct Bsm1Flows {
  double q_in, q_a, q_r, q_w;
  double reactor;  // through every reactor: q_in + q_a + q_r
  double feed, eff, under;  // settler feed, effluent, underflow
};

// Instantaneous mass flows [g/d] of the balances in docs/bsm1.md:
//   whole plant COD:    d COD/dt = cod_in - cod_out - cod_o2 + cod_n2
//   bioreactors N:      d N_bio/dt = nbio_in - nbio_out - n_gas
//   settler soluble N:  d N_sol/dt = nsol_in - nsol_out
//   settler TSS:        d TSS/dt = tss_in - tss_out
struct Bsm1MassRates {
  double cod_in, cod_out, cod_o2, cod_n2;
  double nbio_in, nbio_out, n_gas;
  double nsol_in, nsol_out;
  double tss_in, tss_out;
};
// The inventories [g] those rates change.
struct Bsm1Inventory {
  double cod, n_bio, n_settler_soluble, tss_settler;
};

class Bsm1Plant {
 public:
  // Validates the layout (std::invalid_argument naming the parameter).
  Bsm1Plant(const Asm1Parameters& asm1, const Bsm1Layout& layout);

  // The flows for an influent flow q_in. Outside the domain (q_in <= q_w) the waste flow is
  // limited to q_in (and q_in to >= 0), so that the flows stay >= 0 and the derivatives finite.
  Bsm1Flows Flows(double q_in) const;
  // xdot = f(x, influent) [per day]. Negative influent concentrations are read as 0 and the flows
  // limited as Flows() says: bad data is clamped, never a failed step (a rejected step cannot
  // help with an input). Returns false (xdot unspecified) only for a non-finite influent flow or
  // no flow through the reactors.
  bool Derivatives(const double* x, const double* influent, double* xdot) const;
  // The composition (kBsm1CompositionSize values) at a location.
  void Composition(Bsm1Location where, const double* x, double* out) const;
  // TSS of a 13-component vector [g SS/m3].
  double Tss(const double* z) const;

  Bsm1MassRates MassRates(const double* x, const double* influent) const;
  Bsm1Inventory Inventory(const double* x) const;

  const Bsm1Layout& layout() const { return layout_; }
  const Asm1Stoichiometry& stoichiometry() const { return asm1_; }

 private:
  // Underflow composition (13 values) from the settler bottom and reactor 5.
  void Underflow(const double* x, double* zu) const;
  void Effluent(const double* x, double* ze) const;

  Asm1Stoichiometry asm1_;
  Bsm1Layout layout_;
};

// The structural sparsity of d(xdot)/dx, in compressed columns (col_ptr: kBsm1States + 1
// offsets, rows ascending within a column), for any parameters and influent and a settler fed at
// feed_layer (1..10 from the top): a reactor's components read the components their ASM1 rate
// reads (Asm1RateDependencies) and the same component upstream; reactor 1 also reads reactor 5
// (recycle) and the settler's bottom layer (return sludge); a layer's TSS reads its neighbours and
// reactor 5's particulates (X_min); a layer's soluble reads the layer its bulk flow comes from
// and, at the feed layer, reactor 5's. About 620 entries (3 %), which is what a perturbation finds.
void Bsm1JacobianPattern(int feed_layer, std::vector<int32_t>& col_ptr, std::vector<int32_t>& rows);

// The published BSM1 open-loop steady state under the constant influent (reactors from the IWA
// MATLAB toolbox as quoted by EXPOsan, settler layers from bsm2-python's MATLAB reference; see
// docs/bsm1.md), as a 145-value state: the settler's solubles equal reactor 5's.
void Bsm1ReferenceSteadyState(double* x);
// The BSM1 constant (stabilisation) influent: 13 components, TSS, Q = 18446 m3/d.
void Bsm1ConstantInfluent(double* influent);

}  // namespace cicada::numerics
