#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cicada::numerics {

const int kBsm1Solubles[kBsm1SettlerSolubles] = {kSI, kSS, kSO, kSNO, kSNH, kSND, kSALK};

namespace {
const char* const kLocationNames[kBsm1Locations] = {"reactor_1", "reactor_2", "reactor_3", "reactor_4",
                                                    "reactor_5", "effluent",  "underflow"};

void RequireNonNegative(double v, const std::string& name, bool strictly) {
  if (!std::isfinite(v) || v < 0.0 || (strictly && v == 0.0))
    throw std::invalid_argument("BSM1 parameter '" + name + "' must be finite and " + (strictly ? "> 0" : ">= 0") +
                                ", got " + std::to_string(v));
}

constexpr int kParticulateCod[5] = {kXI, kXS, kXBH, kXBA, kXP};
}  // namespace

const char* Bsm1LocationName(int location) {
  return location >= 0 && location < kBsm1Locations ? kLocationNames[location] : "?";
}

void Bsm1Layout::Validate() const {
  for (int k = 0; k < kBsm1Reactors; ++k) {
    RequireNonNegative(volume[k], "volume[" + std::to_string(k) + "]", true);
    RequireNonNegative(kla[k], "kla[" + std::to_string(k) + "]", false);
  }
  RequireNonNegative(so_sat, "so_sat", false);
  RequireNonNegative(q_a, "q_a", false);
  RequireNonNegative(q_r, "q_r", false);
  RequireNonNegative(q_w, "q_w", false);
  RequireNonNegative(x_to_tss, "x_to_tss", true);
  settler.Validate();
}

Bsm1Plant::Bsm1Plant(const Asm1Parameters& asm1, const Bsm1Layout& layout) : asm1_(asm1), layout_(layout) {
  layout_.Validate();
}

double Bsm1Plant::Tss(const double* z) const {
  return layout_.x_to_tss * (z[kXI] + z[kXS] + z[kXBH] + z[kXBA] + z[kXP]);
}

Bsm1Flows Bsm1Plant::Flows(double q_in) const {
  Bsm1Flows f{};
  f.q_in = q_in;
  f.q_a = layout_.q_a;
  f.q_r = layout_.q_r;
  f.q_w = layout_.q_w;
  // Outside the domain (q_in <= q_w) the waste pump takes at most what comes in, so every flow
  // stays >= 0 (a data glitch must not end a fit; docs/bsm1.md).
  const double in = q_in > 0.0 ? q_in : 0.0;
  f.q_w = std::min(f.q_w, in);
  f.reactor = in + f.q_a + f.q_r;
  f.feed = in + f.q_r;
  f.under = f.q_r + f.q_w;
  f.eff = f.feed - f.under;
  return f;
}

// A settler outlet: its solubles from layer `layer`, its particulates in reactor 5's proportions,
// scaled to that layer's TSS (the BSM1 settler carries only TSS).
static void Outlet(const Bsm1Plant& p, const double* x, int layer, double* z) {
  const double* z5 = x + 4 * kAsm1Components;
  const double tss5 = p.Tss(z5);
  const double ratio = tss5 > 0.0 ? x[kBsm1TssOffset + layer] / tss5 : 0.0;
  for (int c = 0; c < kAsm1Components; ++c) z[c] = Asm1IsParticulate(c) ? z5[c] * ratio : 0.0;
  for (int s = 0; s < kBsm1SettlerSolubles; ++s) z[kBsm1Solubles[s]] = x[kBsm1SolubleOffset + kSettlerLayers * s + layer];
}

void Bsm1Plant::Underflow(const double* x, double* zu) const { Outlet(*this, x, kSettlerLayers - 1, zu); }
void Bsm1Plant::Effluent(const double* x, double* ze) const { Outlet(*this, x, 0, ze); }

bool Bsm1Plant::Derivatives(const double* x, const double* influent, double* xdot) const {
  if (!std::isfinite(influent[kBsm1InfluentSize - 1])) return false;
  const Bsm1Flows f = Flows(influent[kBsm1InfluentSize - 1]);
  const double q_in = f.q_in, q = f.reactor;
  if (!(q > 0.0)) return false;  // no flow at all: the reactors' transport is undefined

  // Reactor 1's inlet: influent, internal recycle and return sludge mixed.
  const double* z5 = x + 4 * kAsm1Components;
  double zu[kAsm1Components], inlet[kAsm1Components];
  Underflow(x, zu);
  const double inv_q = 1.0 / q;
  for (int c = 0; c < kAsm1Components; ++c)
    inlet[c] = (q_in * std::max(influent[c], 0.0) + f.q_a * z5[c] + f.q_r * zu[c]) * inv_q;

  const double* upstream = inlet;
  for (int k = 0; k < kBsm1Reactors; ++k) {
    const double* z = x + k * kAsm1Components;
    double* dz = xdot + k * kAsm1Components;
    Asm1ConversionRates(asm1_, z, dz);
    const double d = q / layout_.volume[k];
    for (int c = 0; c < kAsm1Components; ++c) dz[c] += d * (upstream[c] - z[c]);
    dz[kSO] += layout_.kla[k] * (layout_.so_sat - z[kSO]);
    upstream = z;
  }

  const SettlerFlows sq{f.feed, f.eff, f.under};
  const TakacsSettler& st = layout_.settler;
  SettlerTssDerivatives(st, x + kBsm1TssOffset, Tss(z5), sq, xdot + kBsm1TssOffset);
  for (int s = 0; s < kBsm1SettlerSolubles; ++s) {
    const int off = kBsm1SolubleOffset + kSettlerLayers * s;
    SettlerSolubleDerivatives(st, x + off, z5[kBsm1Solubles[s]], sq, xdot + off);
  }
  return true;
}

void Bsm1Plant::Composition(Bsm1Location where, const double* x, double* out) const {
  const int w = static_cast<int>(where);
  if (w < kBsm1Reactors) {
    for (int c = 0; c < kAsm1Components; ++c) out[c] = x[w * kAsm1Components + c];
  } else if (where == Bsm1Location::kEffluent) {
    Effluent(x, out);
  } else {
    Underflow(x, out);
  }
  out[kAsm1Components] = Tss(out);
}

Bsm1MassRates Bsm1Plant::MassRates(const double* x, const double* influent) const {
  const Bsm1Flows f = Flows(influent[kBsm1InfluentSize - 1]);
  const Asm1Parameters& p = asm1_.p;
  auto cod = [](const double* z) {
    double s = 0;
    for (int c = 0; c < kAsm1Components; ++c) s += Asm1CodWeight(c) * z[c];
    return s;
  };
  auto nit = [&](const double* z) {
    double s = 0;
    for (int c = 0; c < kAsm1Components; ++c) s += Asm1NitrogenWeight(p, c) * z[c];
    return s;
  };
  auto soluble_n = [](const double* z) { return z[kSNO] + z[kSNH] + z[kSND]; };
  const double* z5 = x + 4 * kAsm1Components;
  double ze[kAsm1Components], zu[kAsm1Components];
  Effluent(x, ze);
  Underflow(x, zu);
  Bsm1MassRates r{};
  r.cod_in = f.q_in * cod(influent);
  r.cod_out = f.eff * cod(ze) + f.q_w * cod(zu);
  for (int k = 0; k < kBsm1Reactors; ++k) {
    const double* z = x + k * kAsm1Components;
    const double v = layout_.volume[k];
    r.cod_o2 += v * layout_.kla[k] * (layout_.so_sat - z[kSO]);
    double rate[kAsm1Components], rho[8];
    Asm1ConversionRates(asm1_, z, rate, rho);
    const double n2 = v * Asm1NitrogenGasRate(asm1_, rho);
    r.n_gas += n2;
    r.cod_n2 += -kN2CodPerN * n2;
  }
  r.nbio_in = f.q_in * nit(influent) + f.q_a * nit(z5) + f.q_r * nit(zu);
  r.nbio_out = f.reactor * nit(z5);
  r.nsol_in = f.feed * soluble_n(z5);
  r.nsol_out = f.eff * soluble_n(ze) + f.under * soluble_n(zu);
  r.tss_in = f.feed * Tss(z5);
  r.tss_out = f.eff * Tss(ze) + f.under * Tss(zu);
  return r;
}

Bsm1Inventory Bsm1Plant::Inventory(const double* x) const {
  const Asm1Parameters& p = asm1_.p;
  Bsm1Inventory inv{};
  for (int k = 0; k < kBsm1Reactors; ++k) {
    const double* z = x + k * kAsm1Components;
    for (int c = 0; c < kAsm1Components; ++c) {
      inv.cod += layout_.volume[k] * Asm1CodWeight(c) * z[c];
      inv.n_bio += layout_.volume[k] * Asm1NitrogenWeight(p, c) * z[c];
    }
  }
  const double vl = layout_.settler.LayerVolume();
  for (int j = 0; j < kSettlerLayers; ++j) {
    const double tss = x[kBsm1TssOffset + j];
    inv.tss_settler += vl * tss;
    // Every particulate converts to TSS with the same factor, so their COD is TSS / x_to_tss.
    inv.cod += vl * tss / layout_.x_to_tss;
    for (int s = 0; s < kBsm1SettlerSolubles; ++s) {
      const int c = kBsm1Solubles[s];
      const double v = x[kBsm1SolubleOffset + kSettlerLayers * s + j];
      inv.cod += vl * Asm1CodWeight(c) * v;
      if (c == kSNO || c == kSNH || c == kSND) inv.n_settler_soluble += vl * v;
    }
  }
  return inv;
}

// Reactors 1..5: BSM1 MATLAB/Simulink open-loop steady state, constant influent, as quoted in
// QSD-Group/EXPOsan exposan/bsm1/systems.py @ 780c5cd0 (../shared/data/bsm1/steady_state_open_loop.csv).
// Layers: bsm2-python tests/bsm1_ol_test.py ys_tss_internal_matlab @ 45ba5c03
// (settler_layers_steady_state.csv).
void Bsm1ReferenceSteadyState(double* x) {
  static const double kReactors[kBsm1Reactors][kAsm1Components] = {
      {30, 2.8082, 1149.1252, 82.1349, 2551.7658, 148.3894, 448.8519, 0.0042984, 5.3699, 7.9179, 1.2166, 5.2849, 4.9277},
      {30, 1.4588, 1149.1252, 76.3862, 2553.3851, 148.3091, 449.5227, 6.3132e-05, 3.662, 8.3444, 0.88206, 5.0291, 5.0802},
      {30, 1.1495, 1149.1252, 64.8549, 2557.1314, 148.9413, 450.4183, 1.7184, 6.5409, 5.5479, 0.82889, 4.3924, 4.6748},
      {30, 0.99532, 1149.1252, 55.694, 2559.1826, 149.5271, 451.3147, 2.4289, 9.299, 2.9674, 0.76679, 3.879, 4.2935},
      {30, 0.88949, 1149.1252, 49.3056, 2559.3436, 149.7971, 452.2111, 0.49094, 10.4152, 1.7333, 0.68828, 3.5272, 4.1256}};
  static const double kLayers[kSettlerLayers] = {12.4969498996665, 18.1132132624131, 29.5402273766893,
                                                 68.9780506740299, 356.074706190146, 356.074706190149,
                                                 356.074706190151, 356.074706190154, 356.074706190157,
                                                 6393.98442118288};
  for (int k = 0; k < kBsm1Reactors; ++k)
    for (int c = 0; c < kAsm1Components; ++c) x[k * kAsm1Components + c] = kReactors[k][c];
  for (int j = 0; j < kSettlerLayers; ++j) x[kBsm1TssOffset + j] = kLayers[j];
  for (int s = 0; s < kBsm1SettlerSolubles; ++s)
    for (int j = 0; j < kSettlerLayers; ++j)
      x[kBsm1SolubleOffset + kSettlerLayers * s + j] = kReactors[4][kBsm1Solubles[s]];
}

// bsm2-python tests/bsm1_ol_test.py (y_in of test_bsm1) @ 45ba5c03; influent_constant.json.
void Bsm1ConstantInfluent(double* u) {
  static const double kIn[kBsm1InfluentSize] = {30, 69.5, 51.2, 202.32, 28.17, 0, 0, 0, 0, 31.56, 6.95, 10.59, 7,
                                                211.2675, 18446};
  for (int i = 0; i < kBsm1InfluentSize; ++i) u[i] = kIn[i];
}

void Bsm1JacobianPattern(int feed_layer, std::vector<int32_t>& col_ptr, std::vector<int32_t>& rows) {
  constexpr int N = kBsm1States, C = kAsm1Components, L = kSettlerLayers;
  constexpr int kTssParts[5] = {kXI, kXS, kXBH, kXBA, kXP};  // what Tss() reads
  std::vector<std::vector<bool>> nz(N, std::vector<bool>(N, false));  // nz[col][row]
  auto reads = [&](int row, int col) { nz[col][row] = true; };
  const int r5 = 4 * C, m = std::clamp(feed_layer, 1, L) - 1;
  for (int k = 0; k < kBsm1Reactors; ++k)
    for (int c = 0; c < C; ++c) {
      reads(k * C + c, k * C + c);  // outflow (and aeration on S_O)
      for (int d = 0; d < C; ++d)
        if (Asm1RateDependencies(c) & (1u << d)) reads(k * C + c, k * C + d);
      if (k > 0) reads(k * C + c, (k - 1) * C + c);  // transport is per component
    }
  for (int c = 0; c < C; ++c) {  // reactor 1's inlet: recycle from reactor 5 and the return sludge
    reads(c, r5 + c);
    if (Asm1IsParticulate(c)) {  // reactor 5's proportions scaled to the bottom layer's TSS
      reads(c, kBsm1TssOffset + L - 1);
      for (int d : kTssParts) reads(c, r5 + d);
    }
  }
  for (int s = 0; s < kBsm1SettlerSolubles; ++s) reads(kBsm1Solubles[s], kBsm1SolubleOffset + L * s + L - 1);
  // Layer TSS: the neighbours (bulk flow, gravity flux and the clarification switch) and, through
  // X_min = f_ns X_feed in every layer's velocity, reactor 5's particulates.
  for (int j = 0; j < L; ++j) {
    for (int n = std::max(0, j - 1); n <= std::min(L - 1, j + 1); ++n) reads(kBsm1TssOffset + j, kBsm1TssOffset + n);
    for (int d : kTssParts) reads(kBsm1TssOffset + j, r5 + d);
  }
  // Solubles: bulk flow only (up from the layer below above the feed, down from the layer above
  // below it), the feed layer from reactor 5's.
  for (int s = 0; s < kBsm1SettlerSolubles; ++s) {
    const int off = kBsm1SolubleOffset + L * s;
    for (int j = 0; j < L; ++j) {
      reads(off + j, off + j);
      if (j < m) reads(off + j, off + j + 1);
      if (j > m) reads(off + j, off + j - 1);
    }
    reads(off + m, r5 + kBsm1Solubles[s]);
  }
  col_ptr.assign(1, 0);
  rows.clear();
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i)
      if (nz[j][i]) rows.push_back(i);
    col_ptr.push_back(static_cast<int32_t>(rows.size()));
  }
}

}  // namespace cicada::numerics
