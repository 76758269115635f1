// The exothermic CSTR of thesis section 6.3.4.2, eqs. (179)-(180), Table 19 (ERRATA C1). The
// physics lives in cicada::numerics (cstr.hpp); this file is the adapter. No parameter drifts
// (the thesis's "time-varying" prints no variation; docs/cstr.md says why this is the choice).
#include <cicada/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cicada/numerics/systems/cstr/cstr.hpp"
#include "cicada/numerics/systems/cstr/cstr_steady_state.hpp"
#include "cicada/numerics/io/number_text.hpp"

namespace num = cicada::numerics;
using num::NumberText;

namespace {
// Table 19's parameters, shared by the plant and its one-step model so they cannot differ.
struct Table19Fields {
  double F_, V_, UA_, rho_, cp_, dH_, k0_, E_, R_, T_in_, cA_in_;
};

template <class T>
void DeclareTable19(cicada::Spec<T>& s) {
  s.Real("F", &T::F_, 20.0).Bounds(1e-12, 1e12).Unit("l/s").Doc("feed flow rate (Table 19)");
  s.Real("V", &T::V_, 100.0).Bounds(1e-12, 1e12).Unit("l").Doc("reactor volume (Table 19)");
  s.Real("UA", &T::UA_, 20000.0).Bounds(1e-12, 1e12).Unit("J/(s K)")
      .Doc("jacket heat-transfer coefficient times area (Table 19)");
  s.Real("rho", &T::rho_, 1000.0).Bounds(1e-12, 1e12).Unit("g/l").Doc("density of the mixture (Table 19)");
  s.Real("cp", &T::cp_, 4.2).Bounds(1e-12, 1e12).Unit("J/(g K)").Doc("heat capacity of the mixture (Table 19)");
  s.Real("dH", &T::dH_, 596619.0).Bounds(0, 1e12).Unit("J/mol")
      .Doc("negative reaction enthalpy (-dH)_R; 0 makes the reactor isothermal in effect (Table 19)");
  s.Real("k0", &T::k0_, 6.85e11).Bounds(1e-300, 1e300).Unit("l/(s mol)").Doc("frequency factor (Table 19)");
  s.Real("E", &T::E_, 76543.704).Bounds(1e-12, 1e12).Unit("J/mol").Doc("activation energy (Table 19)");
  s.Real("R", &T::R_, 8.314).Bounds(1e-12, 1e12).Unit("J/(mol K)").Doc("gas constant (not printed in Table 19)");
  s.Real("T_in", &T::T_in_, 275.0).Bounds(1e-12, 1e12).Unit("K").Doc("inlet temperature (Table 19)");
  s.Real("cA_in", &T::cA_in_, 1.0).Bounds(0, 1e12).Unit("mol/l").Doc("inlet concentration of A (Table 19)");

}

num::CstrParameters Table19(const Table19Fields& b) {
  num::CstrParameters p;
  p.F = b.F_, p.V = b.V_, p.UA = b.UA_, p.rho = b.rho_, p.cp = b.cp_, p.dH = b.dH_;
  p.k0 = b.k0_, p.E = b.E_, p.R = b.R_, p.T_in = b.T_in_, p.cA_in = b.cA_in_;
  return p;
}
}  // namespace

class Cstr : public cicada::Plant, public Table19Fields {
 public:
  static constexpr const char* kName = "cstr";

  static void Declare(cicada::Spec<Cstr>& s) {
    s.Summary("Exothermic CSTR with three steady states (thesis eqs. 179-180, Table 19); input the jacket "
              "temperature Tj, states cA and T");
    s.TimeUnit("s");
    s.Input("Tj", 1, "K").Doc("coolant (jacket) temperature Tj; at or below 0 K the run ends as diverged");
    s.Output("cA", 1, "mol/l").Doc("concentration of A in the reactor; state only").SafeRange(-1.0, 1e3);
    s.Output("T", 1, "K").Doc("reactor temperature; state only").SafeRange(1.0, 1e4);
    s.Output("y", 2, "mol/l|K").Doc("[cA, T] on one port, for a controller that reads both; state only")
        .Elements({"cA", "T"})
        .ElementUnits({"mol/l", "K"})
        .SafeRange(-1.0, 1e4);

    DeclareTable19(s);

    s.String("initial", &Cstr::initial_, "steady_state").Choices({"steady_state", "given"})
        .Doc("steady_state: start at the steady state with concentration cA0 (T0 follows from the mass "
             "balance; cA0 = 0.1 is the ignited steady state held by Tj = 218.778 K, T = 367.449 K); "
             "given: start at (cA0, T0)");
    s.Real("cA0", &Cstr::cA0_, 0.1).Bounds(0, 1e12).Unit("mol/l").Doc("initial concentration");
    s.Real("T0", &Cstr::T0_, 367.449).Bounds(1e-12, 1e12).Unit("K")
        .Doc("initial temperature; used only with initial = \"given\"");

    s.States(num::kCstrStates);
    s.SampleTime(0.0);
    s.Integrator("cvode");  // the reaction term is stiff near ignition
  }

  void DoConfigure() override {
    Parameters().Validate();
    if (initial_ == "steady_state" && !(cA0_ > 0.0 && cA0_ < cA_in_))
      throw std::invalid_argument("parameter 'cA0' = " + NumberText(cA0_) +
                                  " mol/l: initial = \"steady_state\" needs 0 < cA0 < cA_in = " + NumberText(cA_in_));
  }

  void DoInit(double, double* x0) override {
    p_ = Parameters();
    x0[0] = cA0_;
    x0[1] = initial_ == "steady_state" ? num::CstrSteadyStateAtConcentration(p_, cA0_).T : T0_;
  }

  void DoOutput(double, const double* x, const double*, double* y) override {
    y[0] = x[0];
    y[1] = x[1];
    y[2] = x[0];
    y[3] = x[1];
  }

  void DoDerivatives(double, const double* x, const double* u, double* xdot) override {
    CheckDomain(x, u[0]);
    const num::CstrState f = num::CstrRhs(p_, {x[0], x[1]}, u[0]);
    xdot[0] = f[0];
    xdot[1] = f[1];
  }

 private:
  num::CstrParameters Parameters() const { return Table19(*this); }

  // The exact solution keeps 0 <= cA <= max(cA0, cA_in) and T > 0; an integrator step that leaves
  // that domain (with a margin for its local error) has failed, and the run counts as diverged.
  void CheckDomain(const double* x, double Tj) const {
    const double c_max = std::max(cA0_, cA_in_);
    const double margin = 1e-3 * (c_max > 0.0 ? c_max : 1.0);
    if (!(x[0] >= -margin && x[0] <= c_max + margin))
      throw cicada::Discard("concentration cA = " + NumberText(x[0]) + " mol/l outside [0, " +
                            NumberText(c_max) + "]");
    if (!(x[1] > 0.0)) throw cicada::Discard("reactor temperature T = " + NumberText(x[1]) + " K is not positive");
    if (!(Tj > 0.0)) throw cicada::Discard("jacket temperature Tj = " + NumberText(Tj) + " K is not positive");
  }

  std::string initial_;
  double cA0_, T0_;
  num::CstrParameters p_;
};

// The plant's one-sample map as a model service (ABI 1.4, docs/model-services.md): the true-model
// baseline of the NMPC. Input eq. (182)'s regressor [Tj(k-1), cA(k-1), T(k-1)], output cA(k) or
// T(k) (`output`), so two instances chain as eqs. (182)-(183). The Jacobian is CstrStep's
// sensitivities, whose columns (cA, T, Tj) are permuted into the regressor's order.
class CstrModel : public cicada::Model, public Table19Fields {
 public:
  static constexpr const char* kName = "cstr_model";

  static void Declare(cicada::Spec<CstrModel>& s) {
    s.Summary("The CSTR's one-sample map as a model service: cA(k) or T(k) from [Tj(k-1), cA(k-1), T(k-1)] "
              "(eqs. 182-183), Jacobian from the integrated sensitivities");
    DeclareTable19(s);
    s.String("output", &CstrModel::output_, "cA").Choices({"cA", "T"}).Doc("the predicted output");
    s.Real("dt", &CstrModel::dt_, 0.5).Bounds(1e-9, 1e9).Unit("s").Doc("sample period (Table 21: 0.5 s)");
    s.Real("rel_tol", &CstrModel::rel_tol_, 1e-10).Bounds(1e-15, 1e-2).Doc("step integration, relative tolerance");
    s.Real("abs_tol", &CstrModel::abs_tol_, 1e-12).Bounds(1e-18, 1e-2).Doc("step integration, absolute tolerance");
  }
  void DoConfigure() override {
    p_ = Table19(*this);
    p_.Validate();
    row_ = output_ == "T" ? 1 : 0;
  }
  void DoOutput(double, const double*, const double*, double*) override {}  // no ports: a service only

  void DoModelSizes(int& n_inputs, int& n_outputs) const { n_inputs = 3, n_outputs = 1; }
  void DoPredict(int n, const double* x, double* y) const {
    for (int p = 0; p < n; ++p, x += 3) y[p] = Step(x, nullptr)[row_];
  }
  void DoJacobian(int n, const double* x, double* y, double* dydx) const {
    for (int p = 0; p < n; ++p, x += 3, dydx += 3) {
      num::CstrJacobian S;
      y[p] = Step(x, &S)[row_];
      dydx[0] = S[row_][2], dydx[1] = S[row_][0], dydx[2] = S[row_][1];  // (cA, T, Tj) -> (Tj, cA, T)
    }
  }

 private:
  // A regressor outside the reactor's domain (the solver may try one) is a failed call, not a crash.
  num::CstrState Step(const double* x, num::CstrJacobian* S) const {
    try {
      return num::CstrStep(p_, {x[1], x[2]}, x[0], dt_, S, {rel_tol_, abs_tol_});
    } catch (const std::invalid_argument& e) {
      throw cicada::Discard(std::string("cstr_model: ") + e.what());
    }
  }
  std::string output_;
  double dt_, rel_tol_, abs_tol_;
  num::CstrParameters p_;
  int row_ = 0;
};

CICADA_PLUGIN("cstr", Cstr, CstrModel)
