#include "cicada/numerics/systems/wastewater/asm1.hpp"

#include <algorithm>

namespace cicada::numerics {

namespace {
const char* const kNames[kAsm1Components] = {"S_I", "S_S", "X_I", "X_S", "X_BH", "X_BA", "X_P",
                                             "S_O", "S_NO", "S_NH", "S_ND", "X_ND", "S_ALK"};
inline double Pos(double v) { return v > 0.0 ? v : 0.0; }
}  // namespace

const char* Asm1ComponentName(int c) { return c >= 0 && c < kAsm1Components ? kNames[c] : "?"; }

bool Asm1IsParticulate(int c) {
  return c == kXI || c == kXS || c == kXBH || c == kXBA || c == kXP || c == kXND;
}

Asm1Stoichiometry::Asm1Stoichiometry(const Asm1Parameters& q) : p(q) {
  inv_YH = 1.0 / p.Y_H;
  inv_YA = 1.0 / p.Y_A;
  so_aer_H = -(1.0 - p.Y_H) / p.Y_H;
  sno_anox_H = -(1.0 - p.Y_H) / (2.86 * p.Y_H);
  so_aut = -(4.57 - p.Y_A) / p.Y_A;
  snh_aut = -(p.i_XB + 1.0 / p.Y_A);
  xnd_decay = p.i_XB - p.f_P * p.i_XP;
  alk_aer_H = -p.i_XB / 14.0;
  alk_anox_H = (1.0 - p.Y_H) / (14.0 * 2.86 * p.Y_H) - p.i_XB / 14.0;
  alk_aut = -p.i_XB / 14.0 - 1.0 / (7.0 * p.Y_A);
}

void Asm1ProcessRates(const Asm1Stoichiometry& s, const double* x, double* rho) {
  const Asm1Parameters& p = s.p;
  const double ss = Pos(x[kSS]), xs = Pos(x[kXS]), xbh = Pos(x[kXBH]), xba = Pos(x[kXBA]);
  const double so = Pos(x[kSO]), sno = Pos(x[kSNO]), snh = Pos(x[kSNH]), snd = Pos(x[kSND]);
  const double xnd = Pos(x[kXND]);
  const double o_h = so / (p.K_OH + so);             // oxygen switch, heterotrophs
  const double noto_h = p.K_OH / (p.K_OH + so);      // its complement (anoxic)
  const double no = sno / (p.K_NO + sno);
  const double mon_s = p.mu_H * ss / (p.K_S + ss) * xbh;
  rho[0] = mon_s * o_h;                                        // aerobic growth, heterotrophs
  rho[1] = mon_s * noto_h * no * p.eta_g;                      // anoxic growth, heterotrophs
  rho[2] = p.mu_A * snh / (p.K_NH + snh) * so / (p.K_OA + so) * xba;  // aerobic growth, autotrophs
  rho[3] = p.b_H * xbh;                                        // decay, heterotrophs
  rho[4] = p.b_A * xba;                                        // decay, autotrophs
  rho[5] = p.k_a * snd * xbh;                                  // ammonification
  // Hydrolysis: k_h (X_S/X_BH)/(K_X + X_S/X_BH) [..] X_BH, written without dividing by X_BH or
  // X_S so that it is 0 (not NaN) when either vanishes; rho_8 = rho_7 X_ND/X_S likewise.
  const double den = p.K_X * xbh + xs;
  const double hyd = den > 0.0 ? p.k_h * xbh * (o_h + p.eta_h * noto_h * no) / den : 0.0;
  rho[6] = hyd * xs;   // hydrolysis of entrapped organics
  rho[7] = hyd * xnd;  // hydrolysis of entrapped organic nitrogen
}

void Asm1ConversionRates(const Asm1Stoichiometry& s, const double* x, double* r, double* rho_out) {
  double rho[8];
  Asm1ProcessRates(s, x, rho);
  const Asm1Parameters& p = s.p;
  const double decay = rho[3] + rho[4];
  r[kSI] = 0.0;
  r[kSS] = -(rho[0] + rho[1]) * s.inv_YH + rho[6];
  r[kXI] = 0.0;
  r[kXS] = (1.0 - p.f_P) * decay - rho[6];
  r[kXBH] = rho[0] + rho[1] - rho[3];
  r[kXBA] = rho[2] - rho[4];
  r[kXP] = p.f_P * decay;
  r[kSO] = s.so_aer_H * rho[0] + s.so_aut * rho[2];
  r[kSNO] = s.sno_anox_H * rho[1] + s.inv_YA * rho[2];
  r[kSNH] = -p.i_XB * (rho[0] + rho[1]) + s.snh_aut * rho[2] + rho[5];
  r[kSND] = -rho[5] + rho[7];
  r[kXND] = s.xnd_decay * decay - rho[7];
  r[kSALK] = s.alk_aer_H * rho[0] + s.alk_anox_H * rho[1] + s.alk_aut * rho[2] + rho[5] / 14.0;
  if (rho_out) std::copy(rho, rho + 8, rho_out);
}

unsigned Asm1RateDependencies(int c) {
  constexpr auto B = [](int comp) { return 1u << comp; };
  // What each process rate reads (Asm1ProcessRates).
  constexpr unsigned kReads[8] = {
      B(kSS) | B(kSO) | B(kXBH),                            // rho1
      B(kSS) | B(kSO) | B(kSNO) | B(kXBH),                  // rho2
      B(kSNH) | B(kSO) | B(kXBA),                           // rho3
      B(kXBH),                                              // rho4
      B(kXBA),                                              // rho5
      B(kSND) | B(kXBH),                                    // rho6
      B(kXS) | B(kXBH) | B(kSO) | B(kSNO),                  // rho7
      B(kXS) | B(kXBH) | B(kSO) | B(kSNO) | B(kXND)};       // rho8
  // Which processes enter each conversion rate (Asm1ConversionRates), bit j = rho_{j+1}.
  static const unsigned kUses[kAsm1Components] = {
      0,                      // S_I
      0x01 | 0x02 | 0x40,     // S_S: growth, hydrolysis
      0,                      // X_I
      0x08 | 0x10 | 0x40,     // X_S: decay, hydrolysis
      0x01 | 0x02 | 0x08,     // X_BH
      0x04 | 0x10,            // X_BA
      0x08 | 0x10,            // X_P
      0x01 | 0x04,            // S_O
      0x02 | 0x04,            // S_NO
      0x01 | 0x02 | 0x04 | 0x20,  // S_NH
      0x20 | 0x80,            // S_ND
      0x08 | 0x10 | 0x80,     // X_ND
      0x01 | 0x02 | 0x04 | 0x20};  // S_ALK
  if (c < 0 || c >= kAsm1Components) return 0;
  unsigned m = 0;
  for (int j = 0; j < 8; ++j)
    if (kUses[c] & (1u << j)) m |= kReads[j];
  return m;
}

double Asm1CodWeight(int c) {
  switch (c) {
    case kSI: case kSS: case kXI: case kXS: case kXBH: case kXBA: case kXP: return 1.0;
    case kSO: return -1.0;
    case kSNO: return -4.57;
    default: return 0.0;
  }
}

double Asm1NitrogenWeight(const Asm1Parameters& p, int c) {
  switch (c) {
    case kSNO: case kSNH: case kSND: case kXND: return 1.0;
    case kXBH: case kXBA: return p.i_XB;
    case kXP: case kXI: return p.i_XP;
    default: return 0.0;
  }
}

double Asm1NitrogenGasRate(const Asm1Stoichiometry& s, const double* rho) { return -s.sno_anox_H * rho[1]; }

}  // namespace cicada::numerics
