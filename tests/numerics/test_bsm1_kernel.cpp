// The ASM1 rates, the Takacs settler and the BSM1 plant kernel on their own: conservation per
// process, flux bookkeeping of the settler, the published steady state, and refused layouts.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>

#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"

using namespace cicada::numerics;

namespace {
// A random but plausible ASM1 state and parameter set.
void RandomState(std::mt19937& rng, double* x) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double scale[kAsm1Components] = {30, 50, 1000, 100, 2500, 150, 450, 3, 10, 20, 2, 6, 5};
  for (int c = 0; c < kAsm1Components; ++c) x[c] = scale[c] * u(rng);
}
Asm1Parameters RandomParameters(std::mt19937& rng) {
  std::uniform_real_distribution<double> f(0.5, 1.5);
  Asm1Parameters p;
  double* all[] = {&p.Y_A, &p.Y_H, &p.f_P, &p.i_XB, &p.i_XP, &p.mu_H, &p.K_S, &p.K_OH, &p.K_NO, &p.b_H,
                   &p.eta_g, &p.eta_h, &p.k_h, &p.K_X, &p.mu_A, &p.K_NH, &p.b_A, &p.K_OA, &p.k_a};
  for (double* v : all) *v *= f(rng);
  if (p.Y_H > 0.95) p.Y_H = 0.95;
  return p;
}
std::string Message(const Bsm1Layout& l) {
  try {
    l.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("asm1: every process conserves COD (with the N2 that leaves) and nitrogen") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Asm1Parameters p = RandomParameters(rng);
    const Asm1Stoichiometry s(p);
    double x[kAsm1Components], r[kAsm1Components], rho[8];
    RandomState(rng, x);
    Asm1ConversionRates(s, x, r, rho);
    double cod = 0, n = 0, turnover = 0;
    for (int c = 0; c < kAsm1Components; ++c) {
      cod += Asm1CodWeight(c) * r[c];
      n += Asm1NitrogenWeight(p, c) * r[c];
      turnover += std::fabs(r[c]);
    }
    const double n2 = Asm1NitrogenGasRate(s, rho);
    CHECK(n2 >= 0.0);
    CHECK(std::fabs(cod - (-kN2CodPerN) * n2) <= 1e-12 * turnover);
    CHECK(std::fabs(n + n2) <= 1e-12 * turnover);
  }
}

TEST_CASE("asm1: negative concentrations are read as zero, and no biomass means no reaction") {
  const Asm1Stoichiometry s{Asm1Parameters{}};
  double x[kAsm1Components] = {30, 2, 1000, 80, 2500, 150, 450, 1, 5, 8, 1, 5, 5};
  double r0[kAsm1Components], r1[kAsm1Components];
  x[kSS] = 0.0;
  Asm1ConversionRates(s, x, r0);
  x[kSS] = -0.05;
  Asm1ConversionRates(s, x, r1);
  for (int c = 0; c < kAsm1Components; ++c) CHECK(r1[c] == r0[c]);
  double bare[kAsm1Components] = {30, 2, 1000, 0, 0, 0, 450, 1, 5, 8, 1, 0, 5};
  Asm1ConversionRates(s, bare, r0);
  for (int c = 0; c < kAsm1Components; ++c) CHECK(r0[c] == 0.0);
}

TEST_CASE("settler: TSS and solubles are conserved for every feed layer") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int feed = 1; feed <= kSettlerLayers; ++feed) {
    TakacsSettler st;
    st.feed_layer = feed;
    double tss[kSettlerLayers], d[kSettlerLayers];
    for (int j = 0; j < kSettlerLayers; ++j) tss[j] = 10 + 8000 * u(rng) * (j + 1) / kSettlerLayers;
    const SettlerFlows q{36892, 18061, 18831};
    const double xf = 3300;
    SettlerTssDerivatives(st, tss, xf, q, d);
    double acc = 0;
    for (double v : d) acc += v * st.LayerVolume();
    const double in_out = q.feed * xf - q.eff * tss[0] - q.under * tss[kSettlerLayers - 1];
    CHECK(acc == doctest::Approx(in_out).epsilon(1e-12).scale(q.feed * xf));
    // A soluble at the feed concentration everywhere stays there.
    double c[kSettlerLayers], dc[kSettlerLayers];
    for (double& v : c) v = 7.5;
    SettlerSolubleDerivatives(st, c, 7.5, q, dc);
    for (double v : dc) CHECK(std::fabs(v) < 1e-9);
  }
}

TEST_CASE("settler: the clarification rule above the feed layer, with a sludge blanket there") {
  // Feed layer 6 (index 5). No bulk flow, so dtss only holds the gravity fluxes: the flux from
  // layer j to j + 1 is recovered from the running sum of -dtss * h / 10. Above the feed layer a
  // layer passes on its own flux while the layer below is clear (<= X_t = 3000), the smaller of
  // the two fluxes once the layer below is in the blanket (> X_t); from the feed layer down, always
  // the smaller.
  TakacsSettler st;
  st.feed_layer = 6;
  REQUIRE(st.X_t == 3000.0);
  const double tss[kSettlerLayers] = {3500, 200, 2000, 3000, 6000, 1000, 200, 4000, 6000, 8000};
  const double xf = 3300;
  double d[kSettlerLayers], vsx[kSettlerLayers];
  SettlerTssDerivatives(st, tss, xf, SettlerFlows{0, 0, 0}, d);
  for (int j = 0; j < kSettlerLayers; ++j) vsx[j] = st.Velocity(tss[j], xf) * tss[j];
  enum Flux { Upper, Smaller };
  const Flux rule[kSettlerLayers - 1] = {
      Upper,    // 3500 over 200: the lower layer is clear, though the upper is not
      Upper,    // 200 over 2000
      Upper,    // 2000 over 3000 = X_t: still clear
      Smaller,  // 3000 over 6000: the blanket, above the feed layer
      Upper,    // 6000 over the feed layer at 1000
      Smaller,  // the feed layer over 200: below the feed, always the smaller
      Smaller, Smaller, Smaller};
  // Each choice matters: the two candidate fluxes differ where it is asserted.
  CHECK(vsx[0] > 2 * vsx[1]);
  CHECK(vsx[2] > vsx[3] * 1.1);
  CHECK(vsx[3] > 2 * vsx[4]);
  CHECK(vsx[5] > 2 * vsx[6]);
  const double h = st.height / kSettlerLayers;
  double down = 0;
  for (int j = 0; j + 1 < kSettlerLayers; ++j) {
    down -= d[j] * h;  // flux from layer j to j + 1
    const double want = rule[j] == Upper ? vsx[j] : std::min(vsx[j], vsx[j + 1]);
    INFO("interface " << j << " -> " << j + 1);
    CHECK(down == doctest::Approx(want).epsilon(1e-12));
  }
  CHECK(d[kSettlerLayers - 1] * h == doctest::Approx(down).epsilon(1e-12));  // the bottom layer keeps what arrives
}

TEST_CASE("settler: the Takacs velocity is clipped to [0, v0_max]") {
  TakacsSettler st;
  CHECK(st.Velocity(0.0, 3000) == 0.0);               // below the non-settleable part
  CHECK(st.Velocity(800, 3000) == st.v0_max);         // the practical maximum
  CHECK(st.Velocity(10000, 3000) > 0.0);
  CHECK(st.Velocity(10000, 3000) < st.Velocity(3000, 3000));  // hindered settling slows down
}

TEST_CASE("bsm1: the published steady state is (nearly) stationary for the kernel") {
  const Bsm1Plant plant(Asm1Parameters{}, Bsm1Layout{});
  double x[kBsm1States], xdot[kBsm1States], u[kBsm1InfluentSize];
  Bsm1ReferenceSteadyState(x);
  Bsm1ConstantInfluent(u);
  REQUIRE(plant.Derivatives(x, u, xdot));
  // Residence time in a reactor is about 15 min: a relative rate of 1e-2 per day would be a
  // wrong equation, not rounding of the 5-digit reference.
  for (int i = 0; i < kBsm1States; ++i) {
    const double scale = std::max(std::fabs(x[i]), 1.0);
    INFO("state " << i);
    CHECK(std::fabs(xdot[i]) / scale < 1.0);
  }
}

TEST_CASE("bsm1: layouts with a negative volume or flow, or a feed layer outside 1..10, are refused by name") {
  Bsm1Layout l;
  CHECK(Message(l).empty());
  l.volume[2] = -5;
  CHECK(Message(l).find("'volume[2]'") != std::string::npos);
  l = Bsm1Layout{};
  l.q_r = -1;
  CHECK(Message(l).find("'q_r'") != std::string::npos);
  l = Bsm1Layout{};
  l.settler.feed_layer = 0;
  CHECK(Message(l).find("'feed_layer'") != std::string::npos);
  l.settler.feed_layer = 11;
  CHECK(Message(l).find("'feed_layer'") != std::string::npos);
  l.settler.feed_layer = 10;
  CHECK(Message(l).empty());
  CHECK_THROWS_AS(Bsm1Plant(Asm1Parameters{}, [] { Bsm1Layout b; b.q_w = -3; return b; }()), std::invalid_argument);
}

TEST_CASE("bsm1: an influent below the waste flow or with negative concentrations is clamped, never NaN") {
  const Bsm1Plant plant(Asm1Parameters{}, Bsm1Layout{});
  double x[kBsm1States], xdot[kBsm1States], xdot0[kBsm1States], u[kBsm1InfluentSize];
  Bsm1ReferenceSteadyState(x);
  Bsm1ConstantInfluent(u);
  u[kSNO] = 0.0;
  REQUIRE(plant.Derivatives(x, u, xdot0));
  u[kSNO] = -5.0;  // read as 0
  REQUIRE(plant.Derivatives(x, u, xdot));
  for (int i = 0; i < kBsm1States; ++i) CHECK(xdot[i] == xdot0[i]);
  u[kBsm1InfluentSize - 1] = 300;
  REQUIRE(plant.Derivatives(x, u, xdot));  // finite: the waste flow is limited to the influent
  for (double v : xdot) CHECK(std::isfinite(v));
  const Bsm1Flows low = plant.Flows(300);
  CHECK(low.q_w == 300);
  CHECK(low.eff == 0);
  const Bsm1Flows f = plant.Flows(18446);
  CHECK(f.reactor == 92230);
  CHECK(f.feed == 36892);
  CHECK(f.under == 18831);
  CHECK(f.eff == 18061);
}

TEST_CASE("settler: the smoothed minimum is the minimum for width 0 and below it by at most width/2") {
  CHECK(SmoothMin(3.0, 5.0, 0.0) == 3.0);
  CHECK(SmoothMin(5.0, 3.0, 0.0) == 3.0);
  for (double d : {0.0, 0.5, 3.0, 100.0}) {
    const double m = SmoothMin(1000.0, 1000.0 + d, 10.0);
    CHECK(m <= 1000.0);
    CHECK(m >= 1000.0 - 5.0);
  }
  TakacsSettler st;
  st.flux_smoothing = -1;
  CHECK_THROWS_WITH_AS(st.Validate(), "settler parameter 'flux_smoothing' must be >= 0, got -1.000000",
                       std::invalid_argument);
}
