// Private: classical fixed-step Runge–Kutta 4 (integrator_rk4.cpp), and its variant with events
// (integrator_rk4_events.cpp), which shares its step.
#pragma once
#include <string>
#include <vector>

#include "cicada/runtime/integrator.hpp"

namespace cicada::runtime {

class Rk4Integrator : public Integrator {
 public:
  Rk4Integrator(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o, double major_step);
  void Start(double t0, const double* x0) override;
  int Advance(double t1, double* x) override;
  const std::string& message() const override { return message_; }

 protected:
  // One RK4 step of size h from (t, x0) into x1 (x1 may be x0). 0, or non-zero with message_.
  int Step(double t, double h, const double* x0, double* x1);
  // In the class, so inlined into the plain Advance as before events existed.
  int Eval(double t, const double* x, double* xdot) {
    int r = rhs_(ctx_, t, x, xdot);
    if (r != 0) message_ = r > 0 ? "the model rejected the state (fixed-step RK4 cannot retry smaller)"
                                 : "the right-hand side failed";
    return r;
  }

  int n_;
  RhsFn rhs_;
  void* ctx_;
  long substeps_ = 1;
  double t_ = 0;
  std::vector<double> k1_, k2_, k3_, k4_, tmp_, x_;
  std::string message_;
};

}  // namespace cicada::runtime
