// BSM1 open loop: a thin adapter over cicada::numerics::Bsm1Plant (ASM1 in five reactors and the
// Takacs settler). Time is in days, concentrations in g/m3 (S_ALK in mol/m3), flows in m3/d.
// The 19 ASM1 parameters are tunable in the five groups of thesis section 2.4.2 (docs/bsm1.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/plugin.hpp>

#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"

namespace num = cicada::numerics;

namespace {
// A state below this is outside the model's domain (the rates read negative values as 0, so the
// exact solution stays >= 0; only a failing step goes this far).
constexpr double kNegativeLimit = -0.1;
constexpr double kConcentrationMax = 1e6;

// A composition's element names (the 13 ASM1 components, then TSS) and units, for the CSV
// headers and plots: "plant.effluent[S_NH] [g N/m3]".
std::vector<std::string> CompositionNames() {
  std::vector<std::string> n;
  for (int c = 0; c < num::kAsm1Components; ++c) n.push_back(num::Asm1ComponentName(c));
  n.push_back("TSS");
  return n;
}
std::vector<std::string> CompositionUnits() {
  const std::string cod = "g COD/m3", n = "g N/m3";
  return {cod, cod, cod, cod, cod, cod, cod, "g O2/m3", n, n, n, n, "mol/m3", "g SS/m3"};
}
// The influent's: the composition, then Q.
std::vector<std::string> InfluentNames() {
  std::vector<std::string> v = CompositionNames();
  v.push_back("Q");
  return v;
}
std::vector<std::string> InfluentUnits() {
  std::vector<std::string> v = CompositionUnits();
  v.push_back("m3/d");
  return v;
}
std::vector<std::string> LayerNames() {
  std::vector<std::string> v;
  for (int j = 1; j <= num::kSettlerLayers; ++j) v.push_back("layer_" + std::to_string(j));
  return v;
}
}  // namespace

class Bsm1 : public cicada::Plant {
 public:
  static constexpr const char* kName = "bsm1";

  static void Declare(cicada::Spec<Bsm1>& s);

  void DoConfigure() override {
    Layout().Validate();
    ParseSensors();
  }

  void DoInit(double, double* x0) override {
    plant_ = std::make_unique<num::Bsm1Plant>(Asm1(), Layout());
    num::Bsm1ReferenceSteadyState(x0);
  }

  void DoOutput(double, const double* x, const double*, double* y) override {
    double* out = y;
    for (int l = 0; l < num::kBsm1Locations; ++l, out += num::kBsm1CompositionSize)
      plant_->Composition(static_cast<num::Bsm1Location>(l), x, out);
    for (int j = 0; j < num::kSettlerLayers; ++j) *out++ = x[num::kBsm1TssOffset + j];
    const double* loc = y;
    for (const Sensor& s : sensors_) *out++ = loc[s.location * num::kBsm1CompositionSize + s.component];
  }

  // The plant's structure fixes the pattern (145 states, about 620 non-zeros): the host can use
  // a sparse solver with a coloured Jacobian instead of dense LU.
  bool DoJacobianPattern(std::vector<int32_t>& col_ptr, std::vector<int32_t>& rows) const override {
    num::Bsm1JacobianPattern(feed_layer_, col_ptr, rows);
    return true;
  }
  void DoDerivatives(double, const double* x, const double* u, double* xdot) override {
    for (int i = 0; i < num::kBsm1States; ++i)
      if (x[i] < kNegativeLimit) throw cicada::Discard("state " + StateName(i) + " = " + std::to_string(x[i]) + " < 0");
    if (!plant_->Derivatives(x, u, xdot))
      throw cicada::Discard("influent flow Q = " + std::to_string(u[num::kBsm1InfluentSize - 1]) + " m3/d");
  }

 private:
  struct Sensor {
    int location, component;
  };

  num::Asm1Parameters Asm1() const {
    num::Asm1Parameters p;
    p.Y_A = Y_A_, p.Y_H = Y_H_, p.f_P = f_P_, p.i_XB = i_XB_, p.i_XP = i_XP_;
    p.mu_H = mu_H_, p.K_S = K_S_, p.K_OH = K_OH_, p.K_NO = K_NO_, p.b_H = b_H_, p.eta_g = eta_g_;
    p.eta_h = eta_h_, p.k_h = k_h_, p.K_X = K_X_, p.mu_A = mu_A_, p.K_NH = K_NH_, p.b_A = b_A_;
    p.K_OA = K_OA_, p.k_a = k_a_;
    return p;
  }

  num::Bsm1Layout Layout() const {
    num::Bsm1Layout l;
    for (int k = 0; k < num::kBsm1Reactors; ++k) l.volume[k] = this->*kVolumes[k], l.kla[k] = this->*kKlas[k];
    l.so_sat = so_sat_, l.q_a = q_a_, l.q_r = q_r_, l.q_w = q_w_;
    l.settler.area = area_, l.settler.height = height_, l.settler.feed_layer = feed_layer_;
    l.settler.v0_max = v0_max_, l.settler.v0 = v0_, l.settler.r_h = r_h_, l.settler.r_p = r_p_;
    l.settler.f_ns = f_ns_, l.settler.X_t = X_t_, l.settler.flux_smoothing = flux_smoothing_;
    return l;
  }

  static std::string StateName(int i) {
    if (i < num::kBsm1TssOffset)
      return std::string("reactor_") + std::to_string(i / num::kAsm1Components + 1) + "." +
             num::Asm1ComponentName(i % num::kAsm1Components);
    if (i < num::kBsm1SolubleOffset) return "settler layer " + std::to_string(i - num::kBsm1TssOffset + 1) + " TSS";
    const int k = i - num::kBsm1SolubleOffset;
    return "settler layer " + std::to_string(k % num::kSettlerLayers + 1) + " " +
           num::Asm1ComponentName(num::kBsm1Solubles[k / num::kSettlerLayers]);
  }

  // "reactor_5.S_NH, effluent.TSS" -> (location, component) pairs; n_sensors of them.
  void ParseSensors() {
    sensors_.clear();
    std::stringstream in(sensors_text_);
    std::string item;
    while (std::getline(in, item, ',')) {
      const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
      if (b == std::string::npos) continue;
      item = item.substr(b, e - b + 1);
      sensors_.push_back(ParseSensor(item));
    }
    if (static_cast<int>(sensors_.size()) != n_sensors_)
      throw std::invalid_argument("parameter 'sensors' lists " + std::to_string(sensors_.size()) +
                                  " signal(s), but 'n_sensors' = " + std::to_string(n_sensors_));
  }

  static Sensor ParseSensor(const std::string& item) {
    const auto dot = item.find('.');
    const std::string where = item.substr(0, dot), what = dot == std::string::npos ? "" : item.substr(dot + 1);
    Sensor s{-1, -1};
    for (int l = 0; l < num::kBsm1Locations; ++l)
      if (where == num::Bsm1LocationName(l)) s.location = l;
    for (int c = 0; c < num::kAsm1Components; ++c)
      if (what == num::Asm1ComponentName(c)) s.component = c;
    if (what == "TSS") s.component = num::kAsm1Components;
    if (s.location < 0 || s.component < 0)
      throw std::invalid_argument("parameter 'sensors': '" + item +
                                  "' is not LOCATION.COMPONENT (LOCATION: reactor_1..reactor_5, effluent, "
                                  "underflow; COMPONENT: S_I, S_S, X_I, X_S, X_BH, X_BA, X_P, S_O, S_NO, S_NH, "
                                  "S_ND, X_ND, S_ALK, TSS)");
    return s;
  }

  // ASM1 (BSM1 values)
  double Y_A_, Y_H_, f_P_, i_XB_, i_XP_;
  double mu_H_, K_S_, K_OH_, K_NO_, b_H_, eta_g_, eta_h_, k_h_, K_X_, mu_A_, K_NH_, b_A_, K_OA_, k_a_;
  // layout
  double vol1_, vol2_, vol3_, vol4_, vol5_, kla1_, kla2_, kla3_, kla4_, kla5_;
  static constexpr double Bsm1::*kVolumes[5] = {&Bsm1::vol1_, &Bsm1::vol2_, &Bsm1::vol3_, &Bsm1::vol4_, &Bsm1::vol5_};
  static constexpr double Bsm1::*kKlas[5] = {&Bsm1::kla1_, &Bsm1::kla2_, &Bsm1::kla3_, &Bsm1::kla4_, &Bsm1::kla5_};
  double so_sat_, q_a_, q_r_, q_w_;
  double area_, height_, v0_max_, v0_, r_h_, r_p_, f_ns_, X_t_, flux_smoothing_;
  int feed_layer_;
  int n_sensors_;
  std::string sensors_text_;
  std::vector<Sensor> sensors_;
  std::unique_ptr<num::Bsm1Plant> plant_;

  friend struct Bsm1Declarations;
};

struct Bsm1Declarations {
  using S = cicada::Spec<Bsm1>;
  // An ASM1 parameter, tunable in its thesis group, declared within [0.2, 2] x nominal (capped for
  // fractions), which holds the identification's +-50 % bounds.
  static void Asm1(S& s, const char* name, double Bsm1::*m, double nominal, double cap, const char* group,
                   const char* unit, const char* doc) {
    s.Real(name, m, nominal).Bounds(0.2 * nominal, std::min(2.0 * nominal, cap)).Unit(unit).Tunable(group).Doc(doc);
  }
};

void Bsm1::Declare(cicada::Spec<Bsm1>& s) {
  using D = Bsm1Declarations;
  const double inf = 1e300;
  s.Summary("BSM1 activated-sludge plant, open loop: ASM1 in 5 reactors + 10-layer Takacs settler (time in days)");
  s.TimeUnit("d");
  s.Input("influent", num::kBsm1InfluentSize, "g/m3, m3/d")
      .Elements(InfluentNames())
      .ElementUnits(InfluentUnits())
      .Doc("S_I, S_S, X_I, X_S, X_BH, X_BA, X_P, S_O, S_NO, S_NH, S_ND, X_ND [g/m3], S_ALK [mol/m3], TSS (not "
           "used: derived from the particulates), Q [m3/d]: the column order of BSM1's influent files");
  const char* comp_doc =
      "S_I, S_S, X_I, X_S, X_BH, X_BA, X_P, S_O, S_NO, S_NH, S_ND, X_ND [g/m3], S_ALK [mol/m3], TSS [g SS/m3]";
  for (int l = 0; l < num::kBsm1Locations; ++l)
    s.Output(num::Bsm1LocationName(l), num::kBsm1CompositionSize, "g/m3")
        .Elements(CompositionNames())
        .ElementUnits(CompositionUnits())
        .Doc(std::string(l < 5 ? "concentrations in the reactor (= its outflow): " : "settler outlet: ") + comp_doc)
        .SafeRange(kNegativeLimit, kConcentrationMax);
  s.Output("settler_tss", num::kSettlerLayers, "g SS/m3")
      .Elements(LayerNames())
      .Doc("TSS of the 10 settler layers, layer 1 (top, effluent) first")
      .SafeRange(kNegativeLimit, kConcentrationMax);
  s.Output("sensors", "n_sensors", "g/m3")
      .Doc("the signals named by the parameter 'sensors', in its order")
      .SafeRange(kNegativeLimit, kConcentrationMax);

  // Heterotrophic growth and decay (8).
  D::Asm1(s, "mu_H", &Bsm1::mu_H_, 4.0, inf, "heterotrophic", "1/d", "maximum specific growth rate of heterotrophs");
  D::Asm1(s, "K_S", &Bsm1::K_S_, 10.0, inf, "heterotrophic", "g COD/m3", "substrate half-saturation, heterotrophs");
  D::Asm1(s, "K_OH", &Bsm1::K_OH_, 0.2, inf, "heterotrophic", "g O2/m3", "oxygen half-saturation, heterotrophs");
  D::Asm1(s, "K_NO", &Bsm1::K_NO_, 0.5, inf, "heterotrophic", "g N/m3", "nitrate half-saturation, denitrifiers");
  D::Asm1(s, "b_H", &Bsm1::b_H_, 0.3, inf, "heterotrophic", "1/d", "decay rate of heterotrophs");
  D::Asm1(s, "eta_g", &Bsm1::eta_g_, 0.8, 1.0, "heterotrophic", "-", "anoxic growth correction factor");
  D::Asm1(s, "Y_H", &Bsm1::Y_H_, 0.67, 0.95, "heterotrophic", "g COD/g COD", "heterotrophic yield");
  D::Asm1(s, "f_P", &Bsm1::f_P_, 0.08, 0.5, "heterotrophic", "-", "fraction of decaying biomass left as X_P");
  // Autotrophic growth and decay (5).
  D::Asm1(s, "mu_A", &Bsm1::mu_A_, 0.5, inf, "autotrophic", "1/d", "maximum specific growth rate of autotrophs");
  D::Asm1(s, "K_NH", &Bsm1::K_NH_, 1.0, inf, "autotrophic", "g N/m3", "ammonium half-saturation, autotrophs");
  D::Asm1(s, "K_OA", &Bsm1::K_OA_, 0.4, inf, "autotrophic", "g O2/m3", "oxygen half-saturation, autotrophs");
  D::Asm1(s, "b_A", &Bsm1::b_A_, 0.05, inf, "autotrophic", "1/d", "decay rate of autotrophs");
  D::Asm1(s, "Y_A", &Bsm1::Y_A_, 0.24, 0.95, "autotrophic", "g COD/g N", "autotrophic yield");
  // Hydrolysis (3).
  D::Asm1(s, "k_h", &Bsm1::k_h_, 3.0, inf, "hydrolysis", "g X_S/(g X_BH COD d)", "maximum specific hydrolysis rate");
  D::Asm1(s, "K_X", &Bsm1::K_X_, 0.1, inf, "hydrolysis", "g X_S/g X_BH COD", "hydrolysis half-saturation");
  D::Asm1(s, "eta_h", &Bsm1::eta_h_, 0.8, 1.0, "hydrolysis", "-", "anoxic hydrolysis correction factor");
  // Ammonification (1).
  D::Asm1(s, "k_a", &Bsm1::k_a_, 0.05, inf, "ammonification", "m3/(g COD d)", "ammonification rate");
  // Nitrogen content of biomass COD (2).
  D::Asm1(s, "i_XB", &Bsm1::i_XB_, 0.08, inf, "biomass_content", "g N/g COD", "nitrogen in biomass COD");
  D::Asm1(s, "i_XP", &Bsm1::i_XP_, 0.06, inf, "biomass_content", "g N/g COD", "nitrogen in decay-product COD");

  const double vols[5] = {1000, 1000, 1333, 1333, 1333}, klas[5] = {0, 0, 240, 240, 84};
  static const char* const vnames[5] = {"volume_1", "volume_2", "volume_3", "volume_4", "volume_5"};
  static const char* const knames[5] = {"kla_1", "kla_2", "kla_3", "kla_4", "kla_5"};
  for (int k = 0; k < 5; ++k) {
    s.Real(vnames[k], kVolumes[k], vols[k]).Bounds(1e-3, 1e9).Unit("m3").Doc("reactor volume (> 0)");
    s.Real(knames[k], kKlas[k], klas[k]).Bounds(0, 1e5).Unit("1/d").Doc("oxygen transfer coefficient");
  }
  s.Real("so_sat", &Bsm1::so_sat_, 8.0).Bounds(0, 100).Unit("g O2/m3").Doc("oxygen saturation");
  s.Real("q_a", &Bsm1::q_a_, 55338).Bounds(0, 1e9).Unit("m3/d").Doc("internal recycle, reactor 5 to 1");
  s.Real("q_r", &Bsm1::q_r_, 18446).Bounds(0, 1e9).Unit("m3/d").Doc("return sludge, underflow to reactor 1");
  s.Real("q_w", &Bsm1::q_w_, 385).Bounds(0, 1e9).Unit("m3/d").Doc("waste sludge, from the underflow");
  s.Real("area", &Bsm1::area_, 1500).Bounds(1e-3, 1e9).Unit("m2").Doc("settler surface area");
  s.Real("height", &Bsm1::height_, 4).Bounds(1e-3, 1e3).Unit("m").Doc("settler depth (10 equal layers)");
  s.Integer("feed_layer", &Bsm1::feed_layer_, 5).Bounds(1, 10).Doc("settler layer fed, counted from the top (1..10)");
  s.Real("v0_max", &Bsm1::v0_max_, 250).Bounds(1e-9, 1e6).Unit("m/d").Doc("maximum practical settling velocity v0'");
  s.Real("v0", &Bsm1::v0_, 474).Bounds(1e-9, 1e6).Unit("m/d").Doc("maximum Vesilind settling velocity");
  s.Real("r_h", &Bsm1::r_h_, 0.000576).Bounds(1e-12, 1).Unit("m3/g SS").Doc("hindered-zone settling parameter");
  s.Real("r_p", &Bsm1::r_p_, 0.00286).Bounds(1e-12, 1).Unit("m3/g SS").Doc("flocculant-zone settling parameter");
  s.Real("f_ns", &Bsm1::f_ns_, 0.00228).Bounds(0, 0.999).Doc("non-settleable fraction of the feed TSS");
  s.Real("X_t", &Bsm1::X_t_, 3000).Bounds(1e-9, 1e6).Unit("g SS/m3").Doc("threshold TSS of the clarification rule");
  s.Real("flux_smoothing", &Bsm1::flux_smoothing_, 0).Bounds(0, 1e6).Unit("g SS/(m2 d)")
      .Doc("width of a smoothed minimum of the layers' settling fluxes; 0 = BSM1's exact minimum (docs/bsm1.md)");
  s.Integer("n_sensors", &Bsm1::n_sensors_, 2).Bounds(0, 98).Structural().Doc("size of the 'sensors' port");
  s.String("sensors", &Bsm1::sensors_text_, "reactor_5.S_NH, reactor_5.S_O")
      .Doc("comma-separated LOCATION.COMPONENT list, e.g. 'reactor_5.S_NH, effluent.TSS' (n_sensors of them)");
  s.States(num::kBsm1States);
  s.SampleTime(0.0);
  s.Integrator("cvode");
}

CICADA_PLUGIN("bsm1", Bsm1)
