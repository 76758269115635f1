// The discrete NARX benchmark plant of the thesis, eq. (176), section 6.3.4.1:
//   y(k) = 0.72 y(k-1) + 0.025 y(k-2) u(k-1) + 0.01 u(k-2)^2 + 0.2 u(k-3)
// The coefficients are parameters (defaults as printed) so variants need no rebuild.
//
// narx_model is the same equation as a model service (ABI 1.4, docs/model-services.md): its
// one-step map over the regressor of eq. (178), with the analytic Jacobian, for the NMPC baseline
// that predicts with the true plant.
#include <cicada/plugin.hpp>

#include "cicada/numerics/systems/narx/narx_benchmark.hpp"

namespace {

template <class T>
void DeclareCoefficients(cicada::Spec<T>& s) {
  s.Real("a1", &T::a1_, 0.72).Doc("coefficient of y(k-1)");
  s.Real("a2", &T::a2_, 0.025).Doc("coefficient of y(k-2) u(k-1)");
  s.Real("a3", &T::a3_, 0.01).Doc("coefficient of u(k-2)^2");
  s.Real("a4", &T::a4_, 0.2).Doc("coefficient of u(k-3)");
}

}  // namespace

class Narx : public cicada::Plant {
 public:
  static constexpr const char* kName = "narx";

  static void Declare(cicada::Spec<Narx>& s) {
    s.Summary("Discrete SISO NARX benchmark, thesis eq. (176)");
    s.Input("u").Doc("control input u(k)");
    s.Output("y").Doc("output y(k); depends on past inputs only").SafeRange(-1e6, 1e6);
    DeclareCoefficients(s);
    s.Real("y0", &Narx::y0_, 0.0).Doc("initial output, also y(-1)");
    s.Real("dt", &Narx::dt_, 1.0).Bounds(1e-9, 1e9).Unit("s").Doc("sample period");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override { DoReset(); }
  void DoReset() override {
    y1_ = y2_ = y0_;
    u1_ = u2_ = u3_ = 0.0;
    y_ = Next();
  }

  // y(k) is already known from the past at the sample hit: no feedthrough.
  void DoOutput(double, const double*, const double*, double* y) override { y[0] = y_; }

  void DoUpdate(double, const double* u) override {
    u3_ = u2_; u2_ = u1_; u1_ = u[0];
    y2_ = y1_; y1_ = y_;
    y_ = Next();
  }

  double a1_, a2_, a3_, a4_;

 private:
  double Next() const { return cicada::numerics::NarxStep({a1_, a2_, a3_, a4_}, y1_, y2_, u1_, u2_, u3_); }
  double y0_, dt_;
  double y_ = 0, y1_ = 0, y2_ = 0, u1_ = 0, u2_ = 0, u3_ = 0;
};

class NarxModel : public cicada::Model {
 public:
  static constexpr const char* kName = "narx_model";

  static void Declare(cicada::Spec<NarxModel>& s) {
    s.Summary("The NARX plant's one-step map as a model service: y(k) from [y(k-1), y(k-2), u(k-1), u(k-2), u(k-3)] "
              "(eq. 178), with its analytic Jacobian");
    DeclareCoefficients(s);
  }
  void DoOutput(double, const double*, const double*, double*) override {}  // no ports: a service only

  void DoModelSizes(int& n_inputs, int& n_outputs) const {
    n_inputs = cicada::numerics::kNarxRegressors;
    n_outputs = 1;
  }
  void DoPredict(int n, const double* x, double* y) const {
    for (int p = 0; p < n; ++p, x += cicada::numerics::kNarxRegressors)
      y[p] = cicada::numerics::NarxStep(c(), x[0], x[1], x[2], x[3], x[4]);
  }
  void DoJacobian(int n, const double* x, double* y, double* dydx) const {
    for (int p = 0; p < n; ++p, x += cicada::numerics::kNarxRegressors, dydx += cicada::numerics::kNarxRegressors) {
      y[p] = cicada::numerics::NarxStep(c(), x[0], x[1], x[2], x[3], x[4]);
      cicada::numerics::NarxGradient(c(), x, dydx);
    }
  }

  double a1_, a2_, a3_, a4_;

 private:
  cicada::numerics::NarxCoefficients c() const { return {a1_, a2_, a3_, a4_}; }
};

CICADA_PLUGIN("narx", Narx, NarxModel)
