// Prediction models for the NMPC tests: the NARX system of eq. (176) with the regressor of
// eq. (178), a chained two-model nonlinear plant (the shape of eqs. 182-183), and wrappers that
// hide a Jacobian or produce NaN.
#pragma once

#include <cmath>
#include <limits>

#include "cicada/numerics/systems/cstr/cstr.hpp"
#include "cicada/numerics/learning/prediction_model.hpp"
#include "cicada/numerics/control/nmpc.hpp"
#include "cicada/numerics/learning/regressor_layout.hpp"

namespace nmpc_test {

namespace cn = cicada::numerics;

// y(k) = 0.72 y(k-1) + 0.025 y(k-2) u(k-1) + 0.01 u(k-2)^2 + 0.2 u(k-3), eq. (176);
// x = [y(k-1), y(k-2), u(k-1), u(k-2), u(k-3)], eq. (178).
class NarxModel : public cn::PredictionModel {
 public:
  int inputs() const override { return 5; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override {
    y[0] = 0.72 * x[0] + 0.025 * x[1] * x[2] + 0.01 * x[3] * x[3] + 0.2 * x[4];
    return true;
  }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override {
    Predict(x, y);
    d[0] = 0.72, d[1] = 0.025 * x[2], d[2] = 0.025 * x[1], d[3] = 0.02 * x[3], d[4] = 0.2;
    return true;
  }
};

inline cn::RegressorLayout NarxLayout() {
  using E = cn::RegressorEntry;
  return cn::RegressorLayout(1, 1, {{{0}, {E{cn::Signal::Output, 0, 1}, E{cn::Signal::Output, 0, 2},
                                            E{cn::Signal::Input, 0, 1}, E{cn::Signal::Input, 0, 2},
                                            E{cn::Signal::Input, 0, 3}}}});
}

// Two inputs, two outputs, two chained models over the same regressor [u0@1, u1@1, y0@1, y1@1]:
//   y0(k) = 0.8 y0 + 0.3 tanh(u0) + 0.1 y0 y1,   y1(k) = 0.6 y1 + 0.2 sin(u1 + y0) + 0.05 u0^2.
class ChainA : public cn::PredictionModel {
 public:
  int inputs() const override { return 4; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override {
    y[0] = 0.8 * x[2] + 0.3 * std::tanh(x[0]) + 0.1 * x[2] * x[3];
    return true;
  }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override {
    Predict(x, y);
    const double t = std::tanh(x[0]);
    d[0] = 0.3 * (1 - t * t), d[1] = 0, d[2] = 0.8 + 0.1 * x[3], d[3] = 0.1 * x[2];
    return true;
  }
};
class ChainB : public cn::PredictionModel {
 public:
  int inputs() const override { return 4; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override {
    y[0] = 0.6 * x[3] + 0.2 * std::sin(x[1] + x[2]) + 0.05 * x[0] * x[0];
    return true;
  }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override {
    Predict(x, y);
    const double c = 0.2 * std::cos(x[1] + x[2]);
    d[0] = 0.1 * x[0], d[1] = c, d[2] = c, d[3] = 0.6;
    return true;
  }
};

inline cn::RegressorLayout ChainLayout() {
  using E = cn::RegressorEntry;
  const std::vector<E> reg{E{cn::Signal::Input, 0, 1}, E{cn::Signal::Input, 1, 1}, E{cn::Signal::Output, 0, 1},
                           E{cn::Signal::Output, 1, 1}};
  return cn::RegressorLayout(2, 2, {{{0}, reg}, {{1}, reg}});
}

// The wrapped model's Predict only: the solver must fall back on finite differences.
class WithoutJacobian : public cn::PredictionModel {
 public:
  explicit WithoutJacobian(cn::PredictionModel& m) : m_(m) {}
  int inputs() const override { return m_.inputs(); }
  int outputs() const override { return m_.outputs(); }
  bool Predict(const double* x, double* y) override { return m_.Predict(x, y); }

 private:
  cn::PredictionModel& m_;
};

// Answers NaN (with "success") for every call.
class NanModel : public cn::PredictionModel {
 public:
  explicit NanModel(int in, int out) : in_(in), out_(out) {}
  int inputs() const override { return in_; }
  int outputs() const override { return out_; }
  bool Predict(const double*, double* y) override {
    for (int o = 0; o < out_; ++o) y[o] = std::numeric_limits<double>::quiet_NaN();
    ++calls;
    return true;
  }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override {
    for (int i = 0; i < in_ * out_; ++i) d[i] = 0;
    return Predict(x, y);
  }
  int calls = 0;

 private:
  int in_, out_;
};

// NARX that answers NaN once any of its inputs u(k-1..k-3) exceeds `limit` (a learned model
// extrapolating into overflow, say).
class NanAbove : public NarxModel {
 public:
  explicit NanAbove(double limit) : limit_(limit) {}
  bool Predict(const double* x, double* y) override {
    NarxModel::Predict(x, y);
    if (x[2] > limit_ || x[3] > limit_ || x[4] > limit_) y[0] = std::numeric_limits<double>::quiet_NaN(), ++nans;
    return true;
  }
  bool Jacobian(const double* x, double* y, double* d) override {
    NarxModel::Jacobian(x, y, d);
    return Predict(x, y);
  }
  int nans = 0;

 private:
  double limit_;
};

// The true CSTR (eqs. 179-180) over one sample period Ts with Tj held, as the model of one output
// (0: cA, eq. 182; 1: T, eq. 183) over x = [Tj(k-1), cA(k-1), T(k-1)]; Jacobian from the
// integrator's variational equations.
class CstrTrueModel : public cn::PredictionModel {
 public:
  CstrTrueModel(int output, double ts) : out_(output), ts_(ts) {}
  int inputs() const override { return 3; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override { return Eval(x, y, nullptr); }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override { return Eval(x, y, d); }
  cn::CstrParameters p;

 private:
  bool Eval(const double* x, double* y, double* d) {
    try {
      cn::CstrJacobian s;
      const cn::CstrState next = cn::CstrStep(p, {x[1], x[2]}, x[0], ts_, d ? &s : nullptr);
      y[0] = next[out_];
      if (d) d[0] = s[out_][2], d[1] = s[out_][0], d[2] = s[out_][1];
      return true;
    } catch (...) {
      return false;  // a non-finite regressor: the solver counts a model failure
    }
  }
  int out_;
  double ts_;
};

inline cn::RegressorLayout CstrLayout() {
  using E = cn::RegressorEntry;
  const std::vector<E> reg{E{cn::Signal::Input, 0, 1}, E{cn::Signal::Output, 0, 1}, E{cn::Signal::Output, 1, 1}};
  return cn::RegressorLayout(1, 2, {{{0}, reg}, {{1}, reg}});
}

// Table 21 (Hp = 14, Hu = 3, mu = 5.5, rho = 0.1, du +-10 K) in scaled variables: cA over
// [0, 1] mol/l, T over [250, 450] K (not tracked), Tj over the excitation box [164, 350] K, which
// is also the input's bound.
inline cn::NmpcSettings CstrTable21() {
  cn::NmpcSettings s;
  s.hp = 14, s.hu = 3, s.mu = {5.5}, s.rho = {0.1}, s.du_min = {-10}, s.du_max = {10};
  s.u_min = {164}, s.u_max = {350};
  s.output_weight = {1.0, 0.0};
  s.output_scale = {{0.0, 1.0}, {250.0, 200.0}};
  s.input_scale = {{164.0, 186.0}};
  return s;
}

}  // namespace nmpc_test
